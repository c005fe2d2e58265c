//! Linear MPC: first moves against an independent QP (tools/gen_mpc.py, cvxpy + Clarabel/OSQP), offset-free
//! tracking under model mismatch and an unmeasured disturbance, hard limits in closed loop, soft output limits
//! (held when feasible, relaxed and reported when not), parameter validation, and no allocation per sample.

use cefas_control::mpc::{Mpc, MpcDesign, MpcDisturbanceModel, MpcParams, MpcQpForm, MpcStatus};
use cefas_control::reference::Reference;
use cefas_control::{simulate, ControlError, Controller, SimOptions};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::{Plant, Ss, SsPlant};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn mat(v: &Value) -> Mat {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect();
    linalg::from_rows("m", &rows).unwrap()
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn model_of(v: &Value) -> Ss {
    let (a, b, c, d) = (mat(&v["a"]), mat(&v["b"]), mat(&v["c"]), mat(&v["d"]));
    match v["ts"].as_f64() {
        Some(ts) => Ss::discrete(a, b, c, d, ts).unwrap(),
        None => Ss::new(a, b, c, d).unwrap(),
    }
}

fn fixtures() -> Value {
    let p = format!("{}/tests/data/mpc_fixtures.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The 2x2, 4-state continuous plant of the fixtures.
fn plant_2x2() -> Ss {
    Ss::from_rows(
        &[
            vec![-1.0, 0.5, 0.0, 0.0],
            vec![0.0, -2.0, 0.0, 0.3],
            vec![0.2, 0.0, -0.5, 1.0],
            vec![0.0, 0.0, -1.0, -1.5],
        ],
        &[vec![0.0, 0.2], vec![1.0, 0.0], vec![0.0, 0.0], vec![0.3, 1.0]],
        &[vec![1.0, 0.0, 0.0, 0.0], vec![0.0, 0.0, 1.0, 0.0]],
        &[vec![0.0, 0.0], vec![0.0, 0.0]],
    )
    .unwrap()
}

fn first_order(gain: f64, tau: f64) -> Ss {
    Ss::from_rows(&[vec![-1.0 / tau]], &[vec![gain / tau]], &[vec![1.0]], &[vec![0.0]]).unwrap()
}

#[test]
fn first_move_matches_independent_qp() {
    let f = fixtures();
    let mut report = vec![];
    let mut worst = 0.0f64;
    for (case, form, refine) in f["cases"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|c| [(c, MpcQpForm::Sparse), (c, MpcQpForm::Condensed)])
        .flat_map(|(c, form)| [(c, form, false), (c, form, true)])
    {
        let name = format!("{} ({form:?}, refinement {refine})", case["name"].as_str().unwrap());
        let name = name.as_str();
        let sys = model_of(&case["model"]);
        let mut params: MpcParams = serde_json::from_value(case["params"].clone()).unwrap();
        params.qp_form = form;
        params.iterative_refinement = refine;
        let mut mpc = Mpc::new(&sys, &params).unwrap();
        let exp = &case["expected"];
        let nu = sys.n_inputs();
        let mut u = vec![0.0; nu];
        let info = *mpc
            .solve_move(
                &vecf(&case["x"]),
                &vecf(&case["d"]),
                &vecf(&case["u_prev"]),
                &vecf(&case["r"]),
                &mut u,
            )
            .unwrap();
        assert_eq!(info.status, MpcStatus::Solved, "{name}");
        assert!(!info.refined, "{name}: solved again with refinement");
        let u_ref = vecf(&exp["u0"]);
        let du = u.iter().zip(&u_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let us_ref = vecf(&exp["us"]);
        let dus = mpc
            .input_target()
            .iter()
            .zip(&us_ref)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let j_ref = exp["objective"].as_f64().unwrap();
        let dj = (info.objective - j_ref).abs() / j_ref.abs().max(1.0);
        let ds = (info.slack_max - exp["slack_max"].as_f64().unwrap()).abs();
        report.push(format!(
            "{name}: |du0| = {du:.2e}, |dus| = {dus:.2e}, rel dJ = {dj:.2e}, dslack = {ds:.2e}, {} iterations, {:.0} us",
            info.iterations,
            1e6 * info.solve_time_s
        ));
        worst = worst.max(du);
        assert!(du < 1e-6, "{name}: u0 {u:?} vs {u_ref:?}");
        assert!(dus < 1e-8, "{name}: us {:?} vs {us_ref:?}", mpc.input_target());
        assert!(dj < 1e-6, "{name}: J {} vs {j_ref}", info.objective);
        assert!(ds < 1e-6, "{name}: slack {} vs {}", info.slack_max, exp["slack_max"]);
        let relaxed = exp["slack_max"].as_f64().unwrap() > 1e-6;
        assert_eq!(info.output_limits_relaxed, relaxed, "{name}");
    }
    assert_eq!(report.len(), 20);
    println!("{}\nworst |u0 - u0_ref| = {worst:.2e}", report.join("\n"));
}

/// The fallback of `MpcParams::iterative_refinement = false`: a QP the solver without refinement does not
/// solve (here: an iteration limit of 3) is solved again by the solver with refinement, which is reported, and
/// the last input is held when that fails too; with `iterative_refinement = true` there is one solve.
#[test]
fn a_sample_not_solved_without_refinement_is_solved_again_with_it() {
    let f = fixtures();
    let case = &f["cases"].as_array().unwrap()[0];
    let sys = model_of(&case["model"]);
    for refine in [false, true] {
        let mut params: MpcParams = serde_json::from_value(case["params"].clone()).unwrap();
        params.max_iter = 3;
        params.iterative_refinement = refine;
        let mut mpc = Mpc::new(&sys, &params).unwrap();
        let u_prev = vecf(&case["u_prev"]);
        let mut u = vec![0.0; sys.n_inputs()];
        let info = *mpc
            .solve_move(&vecf(&case["x"]), &vecf(&case["d"]), &u_prev, &vecf(&case["r"]), &mut u)
            .unwrap();
        assert_eq!(info.status, MpcStatus::MaxIterations, "refinement {refine}");
        assert_eq!(info.refined, !refine);
        assert_eq!(info.iterations, if refine { 3 } else { 6 });
        assert!(info.input_held);
        // the held input is the last one, projected onto this sample's limits
        for (a, b) in u.iter().zip(&u_prev) {
            assert!((a - b).abs() <= 1e-12 || params.u_max.iter().chain(&params.u_min).any(|l| (a - l).abs() < 1e-12));
        }
    }
    // and a sample the first solver does solve is not solved twice
    let params: MpcParams = serde_json::from_value(case["params"].clone()).unwrap();
    let mut mpc = Mpc::new(&sys, &params).unwrap();
    let mut u = vec![0.0; sys.n_inputs()];
    let info = *mpc
        .solve_move(
            &vecf(&case["x"]),
            &vecf(&case["d"]),
            &vecf(&case["u_prev"]),
            &vecf(&case["r"]),
            &mut u,
        )
        .unwrap();
    assert_eq!(info.status, MpcStatus::Solved);
    assert!(!info.refined);
}

fn final_rel_error(y: &[Vec<f64>], r: &[f64]) -> f64 {
    y.iter()
        .zip(r)
        .map(|(yi, ri)| (yi.last().unwrap() - ri).abs() / ri.abs())
        .fold(0.0, f64::max)
}

#[test]
fn offset_free_under_model_mismatch() {
    // the controller's model: the plant with B 25 % low and one time constant 30 % off
    let truth = plant_2x2();
    let mut a = truth.a().clone();
    a[(2, 2)] = -0.65;
    let model = Ss::new(a, linalg::scale(truth.b(), 0.75), truth.c().clone(), truth.d().clone()).unwrap();
    let params = MpcParams {
        ts: Some(0.2),
        prediction_horizon: 20,
        control_horizon: 5,
        input_weight: vec![0.01, 0.01],
        input_rate_weight: vec![0.2, 0.2],
        // wide enough for the steady input (about [7.3, -3.5]): an active limit would leave an offset
        u_min: vec![-20.0, -20.0],
        u_max: vec![20.0, 20.0],
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&model, &params).unwrap();
    let mut plant = SsPlant::new(truth);
    let r = [1.0, -0.5];
    let refs = [Reference::step(0.4, r[0]), Reference::step(1.0, r[1])];
    let res = simulate(
        &mut plant,
        &mut mpc,
        &refs,
        &SimOptions::new(60.0),
        &mut ChaCha8Rng::seed_from_u64(1),
    )
    .unwrap();
    let e = final_rel_error(&res.y, &r);
    println!(
        "model mismatch: final relative error {e:.2e}, y = {:?}",
        [res.y[0].last(), res.y[1].last()]
    );
    assert!(e < 1e-3, "offset {e}");
    assert!(mpc.last_solve().status.is_solved());
}

#[test]
fn offset_free_under_unmeasured_input_disturbance() {
    let truth = first_order(2.0, 3.0);
    let params = MpcParams {
        ts: Some(0.5),
        prediction_horizon: 20,
        control_horizon: 3,
        input_rate_weight: vec![0.5],
        u_min: vec![-3.0],
        u_max: vec![3.0],
        du_min: vec![-0.5],
        du_max: vec![0.5],
        disturbance_model: MpcDisturbanceModel::Input,
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&truth, &params).unwrap();
    let mut plant = SsPlant::new(truth);
    let mut opts = SimOptions::new(80.0);
    opts.input_disturbance = vec![Reference::step(30.0, -0.8)];
    let res = simulate(
        &mut plant,
        &mut mpc,
        &[Reference::step(0.0, 1.5)],
        &opts,
        &mut ChaCha8Rng::seed_from_u64(2),
    )
    .unwrap();
    let e = final_rel_error(&res.y, &[1.5]);
    println!(
        "input disturbance: final relative error {e:.2e}, d_hat = {:?}",
        mpc.disturbance_estimate()
    );
    assert!(e < 1e-3, "offset {e}");
    assert!((mpc.disturbance_estimate()[0] + 0.8).abs() < 1e-3);
    // the output disturbance model rejects the same load without offset too
    let params = MpcParams {
        disturbance_model: MpcDisturbanceModel::Output,
        ..params
    };
    let truth = first_order(2.0, 3.0);
    let mut mpc = Mpc::new(&truth, &params).unwrap();
    let mut plant = SsPlant::new(truth);
    let res = simulate(
        &mut plant,
        &mut mpc,
        &[Reference::step(0.0, 1.5)],
        &opts,
        &mut ChaCha8Rng::seed_from_u64(2),
    )
    .unwrap();
    let e = final_rel_error(&res.y, &[1.5]);
    println!("input disturbance, output disturbance model: final relative error {e:.2e}");
    assert!(e < 1e-3, "offset {e}");
}

#[test]
fn hard_limits_hold_in_closed_loop() {
    let u_min = [-1.5, -1.0];
    let u_max = [1.5, 1.0];
    let du = [0.3, 0.2];
    let params = MpcParams {
        ts: Some(0.2),
        prediction_horizon: 20,
        control_horizon: 5,
        input_rate_weight: vec![0.01, 0.01],
        u_min: u_min.to_vec(),
        u_max: u_max.to_vec(),
        du_min: du.iter().map(|v| -v).collect(),
        du_max: du.to_vec(),
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&plant_2x2(), &params).unwrap();
    let mut plant = SsPlant::new(plant_2x2());
    let refs = [
        Reference::Sequence {
            points: vec![(0.0, 3.0), (10.0, -3.0), (20.0, 0.5)],
        },
        Reference::Sequence {
            points: vec![(0.0, -2.0), (15.0, 2.0)],
        },
    ];
    let mut opts = SimOptions::new(30.0);
    opts.noise_std = vec![0.01, 0.01];
    let res = simulate(&mut plant, &mut mpc, &refs, &opts, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
    let mut at_limit = 0;
    let mut at_rate = 0;
    for j in 0..2 {
        let u = &res.u_cmd[j];
        for k in 0..u.len() {
            assert!(
                u[k] >= u_min[j] && u[k] <= u_max[j],
                "u[{j}][{k}] = {} outside limits",
                u[k]
            );
            let prev = if k == 0 { 0.0 } else { u[k - 1] };
            assert!(
                (u[k] - prev).abs() <= du[j] + 1e-12,
                "rate of u[{j}] at {k}: {}",
                u[k] - prev
            );
            if u[k] == u_min[j] || u[k] == u_max[j] {
                at_limit += 1;
            }
            if ((u[k] - prev).abs() - du[j]).abs() < 1e-9 {
                at_rate += 1;
            }
        }
    }
    println!(
        "{at_limit} samples at an input limit, {at_rate} at a rate limit, over {} samples",
        res.t.len()
    );
    assert!(
        at_limit > 10 && at_rate > 10,
        "the limits should be active: {at_limit}, {at_rate}"
    );
    // deterministic: the same run again gives the same trajectory bit for bit
    let res2 = simulate(&mut plant, &mut mpc, &refs, &opts, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
    assert_eq!(res.u_cmd, res2.u_cmd);
}

/// Runs the loop by hand (to read the solve information at every sample); returns the outputs and the infos.
fn run_by_hand(
    mpc: &mut Mpc,
    plant: &mut SsPlant,
    r: f64,
    load: f64,
    n: usize,
) -> (Vec<f64>, Vec<cefas_control::MpcSolveInfo>, Vec<f64>) {
    let ts = mpc.sample_time();
    let (mut ys, mut infos, mut us) = (vec![], vec![], vec![]);
    let mut y = [0.0];
    let mut u = [0.0];
    for k in 0..n {
        plant.output(&mut y);
        mpc.update(k as f64 * ts, &[r], &y, &mut u);
        ys.push(y[0]);
        us.push(u[0]);
        infos.push(*mpc.last_solve());
        plant.step(&[u[0] + load], ts).unwrap();
    }
    (ys, infos, us)
}

#[test]
fn soft_output_limit_holds_when_feasible() {
    let sys = first_order(1.0, 1.0);
    let params = MpcParams {
        ts: Some(0.1),
        prediction_horizon: 15,
        control_horizon: 3,
        input_rate_weight: vec![0.01],
        u_min: vec![-2.0],
        u_max: vec![2.0],
        y_max: vec![0.8],
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&sys, &params).unwrap();
    let mut plant = SsPlant::new(sys);
    let (ys, infos, _) = run_by_hand(&mut mpc, &mut plant, 1.0, 0.0, 100);
    let ymax = ys.iter().cloned().fold(f64::MIN, f64::max);
    let smax = infos.iter().map(|i| i.slack_max).fold(0.0, f64::max);
    println!(
        "feasible soft limit: max y = {ymax:.9}, max slack = {smax:.2e}, final y = {:.9}",
        ys.last().unwrap()
    );
    assert!(ymax <= 0.8 + 1e-6, "y exceeded the feasible soft limit: {ymax}");
    assert!(infos
        .iter()
        .all(|i| i.status == MpcStatus::Solved && !i.output_limits_relaxed));
    assert!((ys.last().unwrap() - 0.8).abs() < 1e-4);
}

#[test]
fn infeasible_output_limit_is_relaxed_and_reported() {
    // a load of +2 on the input: even at u_min = -1 the output settles at 1 > y_max = 0.5
    let sys = first_order(1.0, 1.0);
    let params = MpcParams {
        ts: Some(0.1),
        prediction_horizon: 15,
        control_horizon: 3,
        u_min: vec![-1.0],
        u_max: vec![1.0],
        y_max: vec![0.5],
        disturbance_model: MpcDisturbanceModel::Input,
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&sys, &params).unwrap();
    let mut plant = SsPlant::new(sys);
    let (ys, infos, us) = run_by_hand(&mut mpc, &mut plant, 0.2, 2.0, 150);
    let last = infos.last().unwrap();
    println!(
        "infeasible soft limit: final y = {:.6}, u = {}, slack = {:.6}, status {:?}, relaxed {}",
        ys.last().unwrap(),
        us.last().unwrap(),
        last.slack_max,
        last.status,
        last.output_limits_relaxed
    );
    assert!(last.status.is_solved());
    assert!(last.output_limits_relaxed);
    assert!((last.slack_max - 0.5).abs() < 1e-3, "slack {}", last.slack_max);
    assert!((us.last().unwrap() + 1.0).abs() < 1e-6);
    assert!(us.iter().all(|u| (-1.0..=1.0).contains(u)));
    assert!(infos.iter().all(|i| i.status.is_solved()));
    let almost = infos.iter().filter(|i| i.status == MpcStatus::AlmostSolved).count();
    println!(
        "infeasible soft limit: {almost} of {} samples solved to Clarabel's reduced accuracy",
        infos.len()
    );
}

#[test]
fn bad_measurements_hold_the_input() {
    let sys = first_order(1.0, 1.0);
    let params = MpcParams {
        ts: Some(0.1),
        ..MpcParams::default()
    };
    let mut mpc = Mpc::new(&sys, &params).unwrap();
    let mut u = [0.0];
    mpc.update(0.0, &[1.0], &[0.0], &mut u);
    let u1 = u[0];
    assert!(u1 > 0.0);
    mpc.update(0.1, &[1.0], &[f64::NAN], &mut u);
    assert_eq!(mpc.last_solve().status, MpcStatus::InvalidInput);
    assert_eq!(u[0], u1);
    mpc.update(0.2, &[1.0, 2.0], &[0.0], &mut u);
    assert_eq!(mpc.last_solve().status, MpcStatus::InvalidInput);
    mpc.update(0.3, &[1.0], &[0.1], &mut u);
    assert_eq!(mpc.last_solve().status, MpcStatus::Solved);
    assert!(u.iter().all(|v| v.is_finite()));
    // the by-estimate entry point reports errors instead
    let e = mpc.solve_move(&[0.0, 1.0], &[0.0], &[0.0], &[1.0], &mut u).unwrap_err();
    assert!(
        matches!(e, ControlError::DimensionMismatch { ref what, .. } if what == "x"),
        "{e}"
    );
}

fn field_of(e: ControlError) -> String {
    match e {
        ControlError::InvalidParameter { field, .. } => field,
        ControlError::DimensionMismatch { what, .. } => what,
        other => panic!("unexpected error {other}"),
    }
}

#[test]
fn invalid_parameters_name_the_field() {
    let sys = plant_2x2();
    let base = MpcParams {
        ts: Some(0.2),
        ..MpcParams::default()
    };
    let cases: Vec<(MpcParams, &str)> = vec![
        (
            MpcParams {
                prediction_horizon: 0,
                ..base.clone()
            },
            "prediction_horizon",
        ),
        (
            MpcParams {
                control_horizon: 11,
                ..base.clone()
            },
            "control_horizon",
        ),
        (
            MpcParams {
                ts: Some(-1.0),
                ..base.clone()
            },
            "ts",
        ),
        (
            MpcParams {
                ts: None,
                ..base.clone()
            },
            "ts",
        ),
        (
            MpcParams {
                output_weight: vec![1.0, -1.0],
                ..base.clone()
            },
            "output_weight[1]",
        ),
        (
            MpcParams {
                input_rate_weight: vec![f64::NAN, 1.0],
                ..base.clone()
            },
            "input_rate_weight[0]",
        ),
        (
            MpcParams {
                u_min: vec![1.0, 0.0],
                u_max: vec![0.0, 1.0],
                ..base.clone()
            },
            "u_min[0]",
        ),
        (
            MpcParams {
                u_max: vec![1.0],
                ..base.clone()
            },
            "u_max",
        ),
        (
            MpcParams {
                du_min: vec![0.1, -0.1],
                ..base.clone()
            },
            "du_min[0]",
        ),
        (
            MpcParams {
                du_max: vec![0.1, -0.1],
                ..base.clone()
            },
            "du_max[1]",
        ),
        (
            MpcParams {
                y_min: vec![f64::INFINITY, 0.0],
                ..base.clone()
            },
            "y_min[0]",
        ),
        (
            MpcParams {
                y_max: vec![1.0, 1.0],
                slack_l1_weight: 0.0,
                ..base.clone()
            },
            "slack_l1_weight",
        ),
        (
            MpcParams {
                slack_l2_weight: -1.0,
                ..base.clone()
            },
            "slack_l2_weight",
        ),
        (
            MpcParams {
                estimator_measurement_variance: 0.0,
                ..base.clone()
            },
            "estimator_measurement_variance",
        ),
        (
            MpcParams {
                estimator_disturbance_variance: f64::NAN,
                ..base.clone()
            },
            "estimator_disturbance_variance",
        ),
        (
            MpcParams {
                estimator_state_variance: -1.0,
                ..base.clone()
            },
            "estimator_state_variance",
        ),
        (
            MpcParams {
                u_initial: vec![f64::INFINITY, 0.0],
                ..base.clone()
            },
            "u_initial[0]",
        ),
        (
            MpcParams {
                max_iter: 0,
                ..base.clone()
            },
            "max_iter",
        ),
        (
            MpcParams {
                tolerance: 0.0,
                ..base.clone()
            },
            "tolerance",
        ),
        (
            MpcParams {
                disturbance_model: MpcDisturbanceModel::Custom {
                    bd: vec![vec![0.0]; 3],
                    cd: vec![vec![1.0]; 2],
                },
                ..base.clone()
            },
            "disturbance_model.bd rows",
        ),
    ];
    for (p, field) in cases {
        let e = Mpc::new(&sys, &p).unwrap_err();
        assert_eq!(field_of(e), field);
    }
    // model checks
    let disc = cefas_lti::discretize::c2d_zoh(&sys, 0.1).unwrap();
    assert!(matches!(
        Mpc::new(&disc, &base).unwrap_err(),
        ControlError::SampleTimeMismatch { model, requested } if model == 0.1 && requested == 0.2
    ));
    let with_d = Ss::new(sys.a().clone(), sys.b().clone(), sys.c().clone(), linalg::eye(2)).unwrap();
    assert_eq!(field_of(Mpc::new(&with_d, &base).unwrap_err()), "model.d");
    // an output disturbance on an integrating plant is not detectable
    let integ = Ss::from_rows(&[vec![0.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let p1 = MpcParams {
        ts: Some(0.1),
        ..MpcParams::default()
    };
    assert!(matches!(
        Mpc::new(&integ, &p1).unwrap_err(),
        ControlError::DisturbanceNotDetectable { rank: 1, required: 2 }
    ));
    let p2 = MpcParams {
        disturbance_model: MpcDisturbanceModel::Input,
        ..p1
    };
    assert!(Mpc::new(&integ, &p2).is_ok());
}

/// The 3x3, 7-state model of the benchmark (crates/control/benches/mpc.rs).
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
    Ss::from_rows(&a, &b, &c, &vec![vec![0.0; 3]; 3]).unwrap()
}

#[test]
fn update_allocates_only_clarabels_one_per_sample() {
    let params = MpcParams {
        ts: Some(0.1),
        prediction_horizon: 20,
        control_horizon: 20,
        u_min: vec![-1.0; 3],
        u_max: vec![1.0; 3],
        du_min: vec![-0.2; 3],
        du_max: vec![0.2; 3],
        y_max: vec![1.2; 3],
        ..MpcParams::default()
    };
    for form in [MpcQpForm::Sparse, MpcQpForm::Condensed] {
        let params = MpcParams {
            qp_form: form,
            ..params.clone()
        };
        allocations_of(&params, form);
    }
}

fn allocations_of(params: &MpcParams, form: MpcQpForm) {
    let design = MpcDesign::new(&plant_3x3(), params).unwrap();
    let mut mpc = Mpc::from_design(design).unwrap();
    let mut plant = SsPlant::new(plant_3x3());
    let mut y = [0.0; 3];
    let mut u = [0.0; 3];
    let mut count = |mpc: &mut Mpc, k0: usize, n: usize| {
        let mut inner = 0;
        for k in k0..k0 + n {
            plant.output(&mut y);
            let r = if (k / 40) % 2 == 0 {
                [1.0, -0.5, 0.8]
            } else {
                [-0.5, 0.7, 0.0]
            };
            // allocation_counter counts this thread's allocations only (tests run in parallel threads)
            inner += allocation_counter::measure(|| mpc.update(k as f64 * 0.1, &r, &y, &mut u)).count_total;
            assert!(mpc.last_solve().status.is_solved());
            plant.step(&u, 0.1).unwrap();
        }
        inner
    };
    let first = count(&mut mpc, 0, 5);
    let steady = count(&mut mpc, 5, 200);
    println!("{form:?}: allocations in update: {first} in the first 5 samples, {steady} in the next 200");
    // The MPC code allocates nothing; Clarabel's solve allocates once per call: `Timers::reset_timer("solve")`
    // clears the solve timer's sub-timer map, dropping the nested map of "IP iteration", which is rebuilt.
    assert!(steady <= 200, "update allocated {steady} times in 200 samples");
}
