//! `cefas evaluate`: a trained policy beside PID and LQG on the same plant and references.
//!
//! ```text
//! cefas evaluate --policy DIR --plant tf21_sys|tf71|tf051|line [--references N] [--seed N] [--json]
//! ```
//!
//! The computation is `cefas_thesis::study::evaluate::evaluate_controllers`, the same that the report's
//! comparison section runs: every controller in the one closed loop of `cefas-control` with the plant's loop
//! settings, over the plant's time scale (stated in the output).

use std::path::PathBuf;

use cefas_rl::Policy;
use cefas_thesis::study::controllers::PolicyUnderTest;
use cefas_thesis::study::evaluate::evaluate_controllers;
use cefas_thesis::study::plants::{TrainConfig, EVAL_SEED};
use serde_json::json;

use crate::common::{input_error, jf, print_json, summary_json, CommonArgs};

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

fn read_json<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> anyhow::Result<T> {
    let text =
        std::fs::read_to_string(path).map_err(|e| input_error(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| input_error(format!("{}: {e}", path.display())))
}

/// Runs `cefas evaluate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg_path = args.policy.join("config.json");
    let cfg: TrainConfig = read_json(&cfg_path)?;
    cfg.env
        .validate()
        .map_err(|e| input_error(format!("{}: {e}", cfg_path.display())))?;
    let pol_path = args.policy.join("policy.json");
    let policy: Policy = read_json(&pol_path)?;
    policy
        .validate()
        .map_err(|e| input_error(format!("{}: {e}", pol_path.display())))?;
    let plant = args.plant.clone().unwrap_or_else(|| cfg.plant.clone());
    if args.references == 0 {
        return Err(input_error("--references must be at least 1"));
    }
    let algo = match cfg.agent.algorithm {
        cefas_rl::Algorithm::Ddpg => "ddpg",
        cefas_rl::Algorithm::Td3 => "td3",
    };
    let under_test = PolicyUnderTest {
        name: algo.into(),
        note: format!("policy {:016x} from {}", policy.checksum(), args.policy.display()),
        policy,
        env: cfg.env.clone(),
    };
    let ev = evaluate_controllers(&plant, args.references, args.seed, Some(&under_test))?;
    if args.common.json {
        let v = json!({
            "plant": ev.plant,
            "trained_on": cfg.plant,
            "seed": args.seed,
            "horizon_s": jf(ev.horizon_s),
            "references": ev.references,
            "controllers": ev.controllers.iter().map(|c| json!({
                "name": c.name,
                "label": c.label,
                "note": c.note,
                "summary": summary_json(&c.summary),
                "rollouts": c.metrics.iter().map(|m| json!({
                    "reference": jf(m.reference),
                    "iae": jf(m.iae),
                    "overshoot_pct": jf(m.overshoot_pct),
                    "settling_time_s": m.settling_time.map(jf),
                    "steady_state_error": jf(m.steady_state_error),
                    "steady_state_error_pct": jf(m.steady_state_error_pct),
                    "terminated": m.terminated,
                })).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "missing": ev.missing,
        });
        print_json(&v);
    } else {
        println!(
            "plant {} (policy trained on {}), {} references from seed {}, {} s per run",
            ev.plant,
            cfg.plant,
            ev.references.len(),
            args.seed,
            ev.horizon_s
        );
        println!(
            "{:<6} {:>6} {:>12} {:>12} {:>10} {:>12} {:>9}",
            "", "term.", "mean sse %", "max sse %", "mean IAE", "overshoot %", "settled"
        );
        for c in &ev.controllers {
            let s = &c.summary;
            println!(
                "{:<6} {:>6} {:>12.3} {:>12.3} {:>10.1} {:>12.2} {:>9}",
                c.name,
                s.terminations,
                s.mean_steady_state_error_pct,
                s.max_steady_state_error_pct,
                s.mean_iae,
                s.mean_overshoot_pct,
                s.settled
            );
        }
        for c in &ev.controllers {
            println!("{}: {}", c.name, c.note);
        }
        for m in &ev.missing {
            println!("not compared: {m}");
        }
    }
    Ok(())
}
