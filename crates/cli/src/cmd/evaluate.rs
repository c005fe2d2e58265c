//! `cefas evaluate`: a trained policy beside PID and LQG on the same plant and references.
//!
//! ```text
//! cefas evaluate --policy DIR --plant tf21_sys|tf71|tf051|line [--references N] [--seed N] [--json]
//! ```
//!
//! Every controller runs through the [`cefas_control::Controller`] trait in the same sampled loop: at each
//! sample of Tₛ the pressure (plant output times the environment's output gain, MPa) is measured, the controller
//! writes a voltage, the voltage is clipped to the environment's `[u_min, u_max]` (reported back through
//! `applied`), and the plant advances one sample with the voltage held. A rollout stops when the pressure leaves
//! the environment's bounds (a termination). The policy is wrapped as a `Controller` here
//! ([`PolicyController`]); PID is `pidtune`'s PIDF design (60° phase margin) on the MPa model, run by
//! `DiscretePid` with clamping anti-windup (for the line: on its reduced linearization, see [`linear_model`]).
//! LQG is `cefas_control::lqg::lqg_tracking` (LQI: Kalman estimate of the plant state plus the integral of
//! `r - y`) designed on the plant's linear model in MPa sampled with a zero-order hold at Tₛ ([`LqgController`];
//! weights in [`lqg_weights`]); for the line the model is the reduced linearization about the 50 MPa trim
//! ([`linear_model`]), run on deviations from the trim. Metrics are those of [`cefas_rl::evaluate`].

use std::path::PathBuf;

use anyhow::Context;
use cefas_control::Controller;
use cefas_lti::{Plant, Tf};
use cefas_rl::evaluate::{metrics, references, summarize, Metrics, Trajectory};
use cefas_rl::{EnvParams, Policy, PolicyRuntime};
use rand::SeedableRng;
use serde_json::json;

use super::train::{build_plant, summary_json, thesis_tf, TrainConfig, EVAL_SEED, PLANTS};
use crate::common::{input_error, jf, print_json, CommonArgs};

/// Arguments of `cefas evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory written by `cefas train` (policy.json, config.json).
    #[arg(long, value_name = "DIR")]
    pub policy: PathBuf,
    /// Plant to evaluate on (default: the one the policy was trained on).
    #[arg(long)]
    pub plant: Option<String>,
    /// Number of random references.
    #[arg(long, default_value_t = 20)]
    pub references: usize,
    /// Seed of the references.
    #[arg(long, default_value_t = EVAL_SEED)]
    pub seed: u64,
    #[command(flatten)]
    common: CommonArgs,
}

/// A trained policy as a sampled controller.
pub struct PolicyController {
    rt: PolicyRuntime,
}

impl PolicyController {
    /// Wraps a policy with the environment parameters it was trained under.
    pub fn new(policy: Policy, env: EnvParams) -> anyhow::Result<Self> {
        Ok(PolicyController {
            rt: PolicyRuntime::new(policy, env)?,
        })
    }
}

impl Controller for PolicyController {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        self.rt.env_params().sample_time
    }
    fn reset(&mut self) {
        self.rt.reset();
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        u[0] = self.rt.voltage(r[0], y[0]);
    }
    fn name(&self) -> String {
        "DDPG policy".into()
    }
}

/// One closed-loop rollout of any controller in the environment's loop.
pub fn rollout_controller(
    plant: &mut dyn Plant,
    ctrl: &mut dyn Controller,
    env: &EnvParams,
    reference: f64,
) -> anyhow::Result<Trajectory> {
    let ts = env.sample_time;
    let horizon = env.max_steps();
    plant.reset(None)?;
    ctrl.reset();
    let mut yb = vec![0.0; plant.n_outputs()];
    plant.output(&mut yb);
    let mut y = vec![yb[env.output_index] * env.output_gain];
    let mut u = Vec::with_capacity(horizon);
    let mut terminated = false;
    let mut ub = [0.0];
    for k in 0..horizon {
        let yk = *y.last().unwrap_or(&0.0);
        ctrl.update(k as f64 * ts, &[reference], &[yk], &mut ub);
        let uk = if ub[0].is_finite() {
            ub[0].clamp(env.u_min, env.u_max)
        } else {
            0.0
        };
        ctrl.applied(&[uk]);
        plant.step(&[uk], ts)?;
        plant.output(&mut yb);
        let yn = yb[env.output_index] * env.output_gain;
        u.push(uk);
        y.push(yn);
        if !yn.is_finite() || yn < env.y_min || yn > env.y_max {
            terminated = true;
            break;
        }
    }
    Ok(Trajectory {
        sample_time: ts,
        reference,
        y,
        u,
        terminated,
        horizon,
    })
}

/// The comparison PID of a linear model `g`: `pidtune` PIDF (60° phase margin) run at the environment's sample
/// time, with its voltage limits and clamping anti-windup; `Err` when `pidtune` finds no controller.
pub fn tuned_pid(g: &Tf, env: &EnvParams) -> anyhow::Result<(cefas_control::DiscretePid, cefas_control::PidGains)> {
    let tuned = cefas_control::pidtune(g, cefas_control::PidType::PIDF, &cefas_control::TuneOptions::default())?;
    let p = cefas_control::DiscretePidParams::new(tuned.gains, env.sample_time)
        .limits(env.u_min, env.u_max)
        .anti_windup(cefas_control::AntiWindup::Clamping);
    Ok((cefas_control::DiscretePid::new(p)?, tuned.gains))
}

fn pid_for(plant: &str, env: &EnvParams) -> anyhow::Result<(cefas_control::DiscretePid, String)> {
    let (g, _, _, what) = linear_model(plant, env)?;
    match tuned_pid(&g, env) {
        Ok((pid, k)) => Ok((
            pid,
            format!(
                "pidtune PIDF on the {what}: kp {:.4e}, ki {:.4e}, kd {:.4e}, tf {:.4e}",
                k.kp, k.ki, k.kd, k.tf
            ),
        )),
        Err(e) => Ok((dummy_pid(env)?, format!("pidtune failed: {e}"))),
    }
}

/// Weights of the tracking LQG of one plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqgWeights {
    /// LQI state weight `q_y C^T C` (plus 1e-9 of its largest entry on the diagonal): the output error.
    pub q_y: f64,
    /// Weight of the integral of the error.
    pub q_i: f64,
    /// Input weight (per `input_unit`²).
    pub r: f64,
    /// Covariance of the process noise, entering with the input (`G = B`).
    pub qn: f64,
    /// Covariance of the measurement noise (MPa²).
    pub rn: f64,
    /// The design's input unit in volts (1e-3 for the line: its voltages are millivolts, and designing in volts
    /// leaves the Riccati pencil too badly scaled).
    pub input_unit: f64,
}

/// The LQG weights of each plant, chosen so that every loop settles within the 200 s episode without long
/// saturation (docs/validation.md, RL section).
pub fn lqg_weights(plant: &str) -> LqgWeights {
    let w = LqgWeights {
        q_y: 1.0,
        q_i: 1.0,
        r: 1.0,
        qn: 1.0,
        rn: 0.01,
        input_unit: 1.0,
    };
    match plant {
        "tf051" => LqgWeights { q_i: 0.1, r: 10.0, ..w },
        // r = 1e9 per V² (1e3 per mV²) keeps the loop stable over the line's 15x rise of gain from 50 to 20 MPa
        "line" => LqgWeights {
            r: 1e3,
            input_unit: 1e-3,
            ..w
        },
        _ => w,
    }
}

/// Tracking LQG (LQI with a predictor Kalman filter) as a sampled controller, on deviations from a trim
/// `(u0, y0)`: `u = u0 - K_x x̂ - K_i ξ`; after the applied voltage `u_a` is known,
/// `x̂ ← A x̂ + B (u_a - u0) + L (y - y0 - C x̂ - D (u_a - u0))` and `ξ ← ξ + Tₛ (r - y)` unless the voltage is
/// saturated and the integration would push it further (conditional-integration anti-windup).
#[derive(Debug, Clone)]
pub struct LqgController {
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: f64,
    l: Vec<f64>,
    kx: Vec<f64>,
    ki: f64,
    input_unit: f64,
    ts: f64,
    u0: f64,
    y0: f64,
    xh: Vec<f64>,
    tmp: Vec<f64>,
    xi: f64,
    /// (r, y, u computed, u applied) of the last sample, applied to the state at the next update.
    pending: Option<(f64, f64, f64, f64)>,
}

impl LqgController {
    /// Designs the tracking LQG on the continuous single-input single-output model `sys` (MPa per V, deviations
    /// from `(u0, y0)`), sampled at `ts`, with `weights`.
    pub fn design(sys: &cefas_lti::Ss, ts: f64, weights: &LqgWeights, u0: f64, y0: f64) -> anyhow::Result<Self> {
        use cefas_lti::linalg;
        if sys.n_inputs() != 1 || sys.n_outputs() != 1 {
            anyhow::bail!("LQG: the model must have one input and one output");
        }
        let LqgWeights {
            q_y: qy,
            q_i: qi,
            r,
            qn,
            rn,
            input_unit,
        } = *weights;
        if !(input_unit > 0.0 && input_unit.is_finite()) {
            anyhow::bail!("LqgWeights.input_unit must be positive, got {input_unit}");
        }
        // the model with its input in `input_unit`
        let scaled = cefas_lti::Ss::new(
            sys.a().clone(),
            linalg::scale(sys.b(), input_unit),
            sys.c().clone(),
            linalg::scale(sys.d(), input_unit),
        )?;
        // balanced state coordinates (the line's canonical realization spans many orders of magnitude)
        let scaled = cefas_lti::balance::ssbal(&scaled)?.sys;
        let sd = cefas_lti::discretize::c2d_zoh(&scaled, ts)?;
        let n = sd.n_states();
        let c = sd.c();
        // q_y C^T C plus 1e-9 of its largest entry on the diagonal (every state detectable, the pencil scaled)
        let cmax = (0..n).map(|j| c[(0, j)] * c[(0, j)]).fold(0.0, f64::max).max(1e-300);
        let mut qa = cefas_lti::Mat::zeros(n + 1, n + 1);
        for i in 0..n {
            for j in 0..n {
                qa[(i, j)] = qy * c[(0, i)] * c[(0, j)] + if i == j { 1e-9 * qy * cmax } else { 0.0 };
            }
        }
        qa[(n, n)] = qi;
        let g = sd.b().clone();
        let t = cefas_control::lqg::lqg_tracking(
            &sd,
            &qa,
            &linalg::diag(&[r]),
            Some(&g),
            &linalg::diag(&[qn]),
            &linalg::diag(&[rn]),
        )?;
        let k = &t.regulator.k;
        let l = &t.filter.l;
        let (a, b) = (sd.a(), sd.b());
        Ok(LqgController {
            n,
            a: (0..n * n).map(|ij| a[(ij / n, ij % n)]).collect(),
            b: (0..n).map(|i| b[(i, 0)]).collect(),
            c: (0..n).map(|j| c[(0, j)]).collect(),
            d: sd.d()[(0, 0)],
            l: (0..n).map(|i| l[(i, 0)]).collect(),
            kx: (0..n).map(|j| k[(0, j)] * input_unit).collect(),
            ki: k[(0, n)] * input_unit,
            input_unit,
            ts,
            u0,
            y0,
            xh: vec![0.0; n],
            tmp: vec![0.0; n],
            xi: 0.0,
            pending: None,
        })
    }

    fn propagate(&mut self, r: f64, y: f64, u: f64, ua: f64) {
        let n = self.n;
        let du = (ua - self.u0) / self.input_unit;
        let innov = y - self.y0 - self.c.iter().zip(&self.xh).map(|(c, x)| c * x).sum::<f64>() - self.d * du;
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| self.a[i * n + j] * self.xh[j]).sum();
            self.tmp[i] = ax + self.b[i] * du + self.l[i] * innov;
        }
        std::mem::swap(&mut self.xh, &mut self.tmp);
        let e = r - y;
        let push = -self.ki * self.ts * e;
        if !((ua < u && push > 0.0) || (ua > u && push < 0.0)) {
            self.xi += self.ts * e;
        }
    }
}

impl Controller for LqgController {
    fn n_measurements(&self) -> usize {
        1
    }
    fn n_controls(&self) -> usize {
        1
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.xh.iter_mut().for_each(|x| *x = 0.0);
        self.xi = 0.0;
        self.pending = None;
    }
    fn update(&mut self, _t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        if let Some((rp, yp, up, ua)) = self.pending.take() {
            self.propagate(rp, yp, up, ua);
        }
        let v = self.u0 - self.kx.iter().zip(&self.xh).map(|(k, x)| k * x).sum::<f64>() - self.ki * self.xi;
        u[0] = v;
        self.pending = Some((r[0], y[0], v, v));
    }
    fn applied(&mut self, u_applied: &[f64]) {
        if let (Some(p), Some(&ua)) = (self.pending.as_mut(), u_applied.first()) {
            p.3 = ua;
        }
    }
    fn name(&self) -> String {
        "tracking LQG".into()
    }
}

/// The linear model controllers are designed on, in MPa per V, with the trim `(u0, y0)` it is valid about.
/// Identified models: the transfer function times the environment's output gain, trim `(0, 0)`. The line:
/// `cefas_plant::linearize` about [`LINE_TRIM_MPA`] has, besides the actuator's fast electrical and hydraulic
/// modes (above 100 rad/s, gone within one 0.1 s sample), an integrator and a lightly damped pair; it is reduced
/// to those: `K ωₙ² / (s (s² + 2ζωₙ s + ωₙ²))` with the velocity gain `K = lim s→0 s G(s)` and the pair the
/// slowest complex eigenvalues of the Jacobian (the full 7-state model is too stiff for the discrete Riccati
/// solvers at Tₛ = 0.1 s).
pub fn linear_model(plant: &str, env: &EnvParams) -> anyhow::Result<(Tf, f64, f64, String)> {
    if let Some((num, den)) = thesis_tf(plant) {
        let g = Tf::new(&num, &den)?.scaled(env.output_gain);
        return Ok((g, 0.0, 0.0, "identified model in MPa".into()));
    }
    if plant != "line" {
        anyhow::bail!("no linear model for plant {plant}");
    }
    use cefas_lti::linalg;
    let p = cefas_plant::params::PlantParams::default();
    let line = cefas_plant::line::Line::new(&p).map_err(|e| anyhow::anyhow!("line plant: {e}"))?;
    let trim = cefas_plant::linearize::trim(&line, LINE_TRIM_MPA).map_err(|e| anyhow::anyhow!("line trim: {e}"))?;
    let ss = cefas_plant::linearize::linearize(&line, &trim).map_err(|e| anyhow::anyhow!("line linearization: {e}"))?;
    let n = ss.n_states();
    let s0 = 1e-3;
    let m = &linalg::scale(&linalg::eye(n), s0) - ss.a();
    let x = linalg::solve(&m, ss.b())?;
    let k = s0 * (ss.c() * &x)[(0, 0)] * env.output_gain;
    let pair = linalg::eigenvalues(ss.a())?
        .into_iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| a.norm().total_cmp(&b.norm()))
        .ok_or_else(|| anyhow::anyhow!("line linearization: no oscillatory mode"))?;
    let wn2 = pair.norm() * pair.norm();
    let g = Tf::new(&[k * wn2], &[1.0, -2.0 * pair.re, wn2, 0.0])?;
    Ok((
        g,
        trim.voltage,
        trim.output * env.output_gain,
        format!(
            "line linearized about {LINE_TRIM_MPA} MPa, reduced to {k:.1} MPa/(V s) x mode {:.2}±{:.2}j rad/s",
            pair.re, pair.im
        ),
    ))
}

fn lqg_for(plant: &str, env: &EnvParams) -> anyhow::Result<(LqgController, String)> {
    let w = lqg_weights(plant);
    let (g, u0, y0, what) = linear_model(plant, env)?;
    let sys = cefas_lti::convert::tf2ss(&g)?;
    let c = LqgController::design(&sys, env.sample_time, &w, u0, y0)?;
    Ok((
        c,
        format!(
            "tracking LQG (LQI + Kalman; {what}; Ts {} s): q_y {:e}, q_i {:e}, r {:e} per ({:e} V)², qn {:e}, rn {:e}",
            env.sample_time, w.q_y, w.q_i, w.r, w.input_unit, w.qn, w.rn
        ),
    ))
}

/// The operating point the line's LQG is designed at (MPa).
pub const LINE_TRIM_MPA: f64 = 50.0;

fn dummy_pid(env: &EnvParams) -> anyhow::Result<cefas_control::DiscretePid> {
    let g = cefas_control::PidGains::new(0.0, 0.0, 0.0, 0.0)?;
    Ok(cefas_control::DiscretePid::new(cefas_control::DiscretePidParams::new(
        g,
        env.sample_time,
    ))?)
}

fn metrics_json(m: &Metrics) -> serde_json::Value {
    json!({
        "reference": jf(m.reference),
        "iae": jf(m.iae),
        "overshoot_pct": jf(m.overshoot_pct),
        "settling_time_s": m.settling_time.map(jf),
        "steady_state_error": jf(m.steady_state_error),
        "steady_state_error_pct": jf(m.steady_state_error_pct),
        "terminated": m.terminated,
    })
}

/// Runs `cefas evaluate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg_path = args.policy.join("config.json");
    let cfg: TrainConfig = serde_json::from_str(
        &std::fs::read_to_string(&cfg_path)
            .map_err(|e| input_error(format!("cannot read {}: {e}", cfg_path.display())))?,
    )
    .map_err(|e| input_error(format!("{}: {e}", cfg_path.display())))?;
    let pol_path = args.policy.join("policy.json");
    let policy: Policy = serde_json::from_str(
        &std::fs::read_to_string(&pol_path)
            .map_err(|e| input_error(format!("cannot read {}: {e}", pol_path.display())))?,
    )
    .map_err(|e| input_error(format!("{}: {e}", pol_path.display())))?;
    policy
        .validate()
        .map_err(|e| input_error(format!("{}: {e}", pol_path.display())))?;
    let plant_name = args.plant.clone().unwrap_or_else(|| cfg.plant.clone());
    if !PLANTS.contains(&plant_name.as_str()) {
        return Err(input_error(format!(
            "--plant {plant_name:?}: unknown; known plants: {}",
            PLANTS.join(", ")
        )));
    }
    if args.references == 0 {
        return Err(input_error("--references must be at least 1"));
    }
    let env = cfg.env.clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(args.seed);
    let refs = references(&env, args.references, &mut rng);

    let mut controllers: Vec<(String, Box<dyn Controller>, String)> = Vec::new();
    let algo = match cfg.agent.algorithm {
        cefas_rl::Algorithm::Ddpg => "ddpg",
        cefas_rl::Algorithm::Td3 => "td3",
    };
    controllers.push((
        algo.into(),
        Box::new(PolicyController::new(policy.clone(), env.clone())?),
        format!("policy {:016x} from {}", policy.checksum(), args.policy.display()),
    ));
    let mut missing = Vec::new();
    match pid_for(&plant_name, &env) {
        Ok((pid, note)) => controllers.push(("pid".into(), Box::new(pid), note)),
        Err(e) => missing.push(format!("pid: {e}")),
    }
    match lqg_for(&plant_name, &env) {
        Ok((c, note)) => controllers.push(("lqg".into(), Box::new(c), note)),
        Err(e) => missing.push(format!("lqg: {e}")),
    }

    let mut results = Vec::new();
    for (name, ctrl, note) in controllers.iter_mut() {
        let mut plant = build_plant(&plant_name)?;
        let mut ms = Vec::with_capacity(refs.len());
        for &r in &refs {
            let tr = rollout_controller(&mut plant, ctrl.as_mut(), &env, r)
                .with_context(|| format!("{name} at reference {r:.2} MPa"))?;
            ms.push(metrics(&tr));
        }
        let s = summarize(&ms);
        results.push((name.clone(), note.clone(), ms, s));
    }
    if args.common.json {
        let v = json!({
            "plant": plant_name,
            "trained_on": cfg.plant,
            "seed": args.seed,
            "references": refs,
            "controllers": results.iter().map(|(n, note, ms, s)| json!({
                "name": n,
                "note": note,
                "summary": summary_json(s),
                "rollouts": ms.iter().map(metrics_json).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "missing": missing,
        });
        print_json(&v);
    } else {
        println!(
            "plant {plant_name} (policy trained on {}), {} references from seed {}",
            cfg.plant,
            refs.len(),
            args.seed
        );
        println!(
            "{:<6} {:>6} {:>12} {:>12} {:>10} {:>12} {:>9}",
            "", "term.", "mean sse %", "max sse %", "mean IAE", "overshoot %", "settled"
        );
        for (n, _, _, s) in &results {
            println!(
                "{:<6} {:>6} {:>12.3} {:>12.3} {:>10.1} {:>12.2} {:>9}",
                n,
                s.terminations,
                s.mean_steady_state_error_pct,
                s.max_steady_state_error_pct,
                s.mean_iae,
                s.mean_overshoot_pct,
                s.settled
            );
        }
        for (n, note, _, _) in &results {
            println!("{n}: {note}");
        }
        for m in &missing {
            println!("not compared: {m}");
        }
    }
    Ok(())
}
