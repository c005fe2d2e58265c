//! `cefas evaluate`: a trained policy beside PID (and LQG where available) on the same plant and references.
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
//! `DiscretePid` with clamping anti-windup. Metrics are those of [`cefas_rl::evaluate`].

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

fn pid_for(plant: &str, env: &EnvParams) -> anyhow::Result<Option<(cefas_control::DiscretePid, String)>> {
    let Some((num, den)) = thesis_tf(plant) else {
        return Ok(None);
    };
    let g = Tf::new(&num, &den)?.scaled(env.output_gain);
    let tuned = match cefas_control::pidtune(&g, cefas_control::PidType::PIDF, &cefas_control::TuneOptions::default()) {
        Ok(t) => t,
        Err(e) => return Ok(Some((dummy_pid(env)?, format!("pidtune failed: {e}")))),
    };
    let p = cefas_control::DiscretePidParams::new(tuned.gains, env.sample_time)
        .limits(env.u_min, env.u_max)
        .anti_windup(cefas_control::AntiWindup::Clamping);
    let g = &tuned.gains;
    Ok(Some((
        cefas_control::DiscretePid::new(p)?,
        format!(
            "pidtune PIDF: kp {:.4e}, ki {:.4e}, kd {:.4e}, tf {:.4e}",
            g.kp, g.ki, g.kd, g.tf
        ),
    )))
}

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
    controllers.push((
        "ddpg".into(),
        Box::new(PolicyController::new(policy.clone(), env.clone())?),
        format!("policy {:016x} from {}", policy.checksum(), args.policy.display()),
    ));
    let mut missing = Vec::new();
    match pid_for(&plant_name, &env)? {
        Some((pid, note)) => controllers.push(("pid".into(), Box::new(pid), note)),
        None => missing.push(format!("pid: no linear model for plant {plant_name}")),
    }
    missing.push("lqg: cefas_control::lqg is not available in this build yet".into());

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
