//! MPC runtime speed on a 3-input, 3-output, 7-state model with a 20-step prediction horizon and a control
//! horizon of 5 (and of 20, every move free) (docs/benchmarks.md, "MPC").
//!
//! 1. A closed-loop run (three repetitions of 300 samples, reference steps that drive the input, input-rate and
//!    soft output limits active): the worst and mean wall time of `Mpc::update` per sample (estimator, target,
//!    QP vectors and the Clarabel solve), printed with the iteration counts.
//! 2. Criterion: one closed-loop sample (plant step + `update`) at a time, cycling through the same run.
//!
//! Both QP forms are run ([`MpcQpForm`]). With `CEFAS_MPC_QP_SEQUENCE=prefix` the QP of every sample of one run
//! is written to `prefix.condensed.nc5.json`, `prefix.sparse.nc5.json`, ... (lower case) (constant `P`, `A`,
//! the cones, and each sample's `q`, `b`, the first move and the solve time), which `tools/peers/mpc_bench.py`
//! solves again with the Python packages of Clarabel and OSQP.
//!
//! Run: `cargo bench -p cefas-control --bench mpc -- --warm-up-time 1 --measurement-time 3` (`CEFAS_MPC_TOL=1e-6`
//! sets the QP tolerance, `CEFAS_MPC_REFINE=1` refines every KKT solve; a criterion filter that matches nothing, e.g. `-- none`, prints the closed-loop
//! figures only).

use std::hint::black_box;
use std::time::Instant;

use cefas_control::mpc::{Mpc, MpcParams, MpcQpForm};
use cefas_control::Controller;
use cefas_lti::{Plant, Ss, SsPlant};
use criterion::{criterion_group, Criterion};

const TS: f64 = 0.1;
const SAMPLES: usize = 300;

fn plant_3x3() -> Ss {
    let a = vec![
        vec![-1.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![0.0, -0.5, 0.0, 0.0, 0.2, 0.0, 0.0],
        vec![0.0, 0.0, -2.0, 1.0, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, -1.0, -1.2, 0.0, 0.0, 0.1],
        vec![0.1, 0.0, 0.0, 0.0, -0.8, 0.0, 0.0],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, -3.0, 0.5],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.4],
    ];
    let b = vec![
        vec![1.0, 0.0, 0.0],
        vec![0.0, 0.5, 0.0],
        vec![0.0, 0.0, 0.0],
        vec![0.2, 1.0, 0.0],
        vec![0.0, 0.0, 0.8],
        vec![0.0, 0.0, 1.0],
        vec![0.3, 0.0, 0.4],
    ];
    let c = vec![
        vec![1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5],
        vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0],
    ];
    Ss::from_rows(&a, &b, &c, &vec![vec![0.0; 3]; 3]).expect("valid model")
}

fn params(nc: usize, form: MpcQpForm) -> MpcParams {
    MpcParams {
        qp_form: form,
        ts: Some(TS),
        prediction_horizon: 20,
        control_horizon: nc,
        output_weight: vec![1.0, 1.0, 1.0],
        input_weight: vec![0.01; 3],
        input_rate_weight: vec![0.1; 3],
        u_min: vec![-1.0; 3],
        u_max: vec![1.0; 3],
        du_min: vec![-0.2; 3],
        du_max: vec![0.2; 3],
        y_max: vec![1.2; 3],
        tolerance: tolerance(),
        iterative_refinement: std::env::var("CEFAS_MPC_REFINE").is_ok_and(|v| v == "1"),
        ..MpcParams::default()
    }
}

/// The QP tolerance: `CEFAS_MPC_TOL` (e.g. 1e-6, for the tolerance comparison in docs/benchmarks.md), else
/// the default 1e-8.
fn tolerance() -> f64 {
    std::env::var("CEFAS_MPC_TOL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(MpcParams::default().tolerance)
}

fn reference(k: usize) -> [f64; 3] {
    match (k / 50) % 3 {
        0 => [1.0, -0.5, 0.8],
        1 => [-0.5, 0.7, 1.5],
        _ => [0.2, 0.0, -0.6],
    }
}

struct Loop {
    mpc: Mpc,
    plant: SsPlant,
    k: usize,
    y: [f64; 3],
    u: [f64; 3],
}

impl Loop {
    fn new(nc: usize, form: MpcQpForm) -> Loop {
        Loop {
            mpc: Mpc::new(&plant_3x3(), &params(nc, form)).expect("valid MPC"),
            plant: SsPlant::new(plant_3x3()),
            k: 0,
            y: [0.0; 3],
            u: [0.0; 3],
        }
    }
    fn reset(&mut self) {
        self.mpc.reset();
        self.plant.reset(None).expect("reset");
        self.k = 0;
    }
    /// One closed-loop sample; returns the wall time of `update`.
    fn sample(&mut self) -> f64 {
        if self.k == SAMPLES {
            self.reset();
        }
        self.plant.output(&mut self.y);
        let r = reference(self.k);
        let t0 = Instant::now();
        self.mpc.update(self.k as f64 * TS, &r, &self.y, &mut self.u);
        let dt = t0.elapsed().as_secs_f64();
        self.plant.step(&self.u, TS).expect("plant step");
        self.k += 1;
        dt
    }
}

fn csc_json(m: &cefas_control::mpc::MpcCsc) -> serde_json::Value {
    serde_json::json!({"nrows": m.nrows, "ncols": m.ncols, "colptr": m.colptr, "rowval": m.rowval, "nzval": m.nzval})
}

fn closed_loop_report(nc: usize, form: MpcQpForm) {
    let mut lp = Loop::new(nc, form);
    let qp = lp.mpc.design().qp().clone();
    println!(
        "mpc closed loop: 3x3 model, 7 states + 3 disturbances, Np = 20, Nc = {nc}, {form:?}: QP {} variables, {} equalities, \
         {} inequalities, nnz(P) = {}, nnz(A) = {}",
        qp.n_variables,
        qp.n_equalities,
        qp.n_inequalities,
        qp.p.nnz(),
        qp.a.nnz()
    );
    let dump = std::env::var("CEFAS_MPC_QP_SEQUENCE")
        .ok()
        .map(|p| format!("{p}.{form:?}.nc{nc}.json").to_lowercase());
    let mut seq = vec![];
    let mut times = vec![];
    let (mut iters, mut iters_max, mut relaxed, mut not_solved, mut refined) = (0u64, 0u32, 0usize, 0usize, 0usize);
    let mut solve_max = 0.0f64;
    for rep in 0..3 {
        lp.reset();
        for _ in 0..SAMPLES {
            let dt = lp.sample();
            times.push(dt);
            let info = *lp.mpc.last_solve();
            iters += info.iterations as u64;
            iters_max = iters_max.max(info.iterations);
            solve_max = solve_max.max(info.solve_time_s);
            relaxed += info.output_limits_relaxed as usize;
            not_solved += !info.status.is_solved() as usize;
            refined += info.refined as usize;
            if rep == 0 && dump.is_some() {
                let (q, b) = lp.mpc.qp_vectors();
                seq.push(serde_json::json!({
                    "q": q, "b": b, "u0": lp.u, "update_time_s": dt, "solve_time_s": info.solve_time_s,
                    "iterations": info.iterations,
                }));
            }
        }
    }
    let n = times.len() as f64;
    let mean = times.iter().sum::<f64>() / n;
    let worst = times.iter().cloned().fold(0.0, f64::max);
    let mut sorted = times.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).expect("finite times"));
    let p99 = sorted[(0.99 * n) as usize];
    println!(
        "mpc closed loop, Nc = {nc}, {form:?}: {} samples: update mean {:.1} us, p99 {:.1} us, worst {:.1} us (QP solve worst {:.1} us); \
         iterations mean {:.1}, max {iters_max}; {relaxed} samples with a relaxed output limit, {not_solved} not solved, \
         {refined} solved again with refinement",
        times.len(),
        1e6 * mean,
        1e6 * p99,
        1e6 * worst,
        1e6 * solve_max,
        iters as f64 / n,
    );
    if let Some(path) = dump {
        let p = lp.mpc.design().params();
        let doc = serde_json::json!({
            "about": "QP sequence of one closed-loop run of crates/control/benches/mpc.rs",
            "n_equalities": qp.n_equalities, "n_inequalities": qp.n_inequalities,
            "tolerance": p.tolerance, "max_iter": p.max_iter, "iterative_refinement": p.iterative_refinement,
            "p": csc_json(&qp.p), "a": csc_json(&qp.a), "samples": seq,
            "rust_update_mean_s": mean, "rust_update_worst_s": worst,
        });
        std::fs::write(&path, doc.to_string()).expect("write the QP sequence");
        println!("mpc closed loop: QP sequence written to {path}");
    }
}

fn bench(c: &mut Criterion) {
    for (nc, form) in [
        (5, MpcQpForm::Condensed),
        (5, MpcQpForm::Sparse),
        (20, MpcQpForm::Condensed),
    ] {
        let mut lp = Loop::new(nc, form);
        let name = format!("mpc/closed_loop_sample_3x3_np20_nc{nc}_{form:?}").to_lowercase();
        c.bench_function(&name, |b| b.iter(|| black_box(lp.sample())));
    }
}

criterion_group!(benches, bench);

fn main() {
    for (nc, form) in [
        (5, MpcQpForm::Condensed),
        (5, MpcQpForm::Sparse),
        (20, MpcQpForm::Condensed),
        (20, MpcQpForm::Sparse),
    ] {
        closed_loop_report(nc, form);
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
