//! `cefas evaluate`: a trained policy beside PID and LQG on the same plant and references.
//!
//! ```text
//! cefas evaluate --policy DIR --plant tf21_sys|tf71|tf051|line [--references N] [--seed N] [--config FILE] [--json]
//! ```
//!
//! The computation is `cefas_thesis::study::evaluate::evaluate_controllers`, the same that the report's
//! comparison section runs: every controller in the one closed loop of `cefas-control` with the plant's loop
//! settings, over the plant's time scale (stated in the output). The run's `config.json` passes the checks of
//! `cefas train` (`TrainConfig::validate`) before anything runs; `--config` (TOML keys `plant`, `references`,
//! `seed`) gives defaults that the flags override.

use std::path::PathBuf;

use cefas_rl::Policy;
use cefas_thesis::documents::evaluation_json;
use cefas_thesis::study::controllers::PolicyUnderTest;
use cefas_thesis::study::evaluate::evaluate_controllers;
use cefas_thesis::study::plants::{TrainConfig, EVAL_SEED};
use serde::Deserialize;

use crate::common::{at_most, input_error, print_json, read_config, CommonArgs};

/// Most references of one evaluation (each runs every controller over the plant's time scale).
pub const MAX_REFERENCES: usize = 1000;

/// Arguments of `cefas evaluate`.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// Directory written by `cefas train` (policy.json, config.json).
    #[arg(long, value_name = "DIR")]
    pub policy: PathBuf,
    /// Plant to evaluate on (default: the one the policy was trained on).
    #[arg(long)]
    pub plant: Option<String>,
    /// Number of random references (default 20, at most 1000).
    #[arg(long)]
    pub references: Option<usize>,
    /// Seed of the references (default 2024).
    #[arg(long)]
    pub seed: Option<u64>,
    #[command(flatten)]
    common: CommonArgs,
}

/// TOML keys of `cefas evaluate --config`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EvaluateConfig {
    plant: Option<String>,
    references: Option<usize>,
    seed: Option<u64>,
}

fn read_json<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> anyhow::Result<T> {
    let text =
        std::fs::read_to_string(path).map_err(|e| input_error(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| input_error(format!("{}: {e}", path.display())))
}

/// Runs `cefas evaluate`.
pub fn run(args: EvaluateArgs) -> anyhow::Result<()> {
    let over: EvaluateConfig = match &args.common.config {
        Some(p) => read_config(p)?,
        None => EvaluateConfig::default(),
    };
    let n = args.references.or(over.references).unwrap_or(20);
    let seed = args.seed.or(over.seed).unwrap_or(EVAL_SEED);
    if n == 0 {
        return Err(input_error("--references must be at least 1"));
    }
    at_most(
        "--references",
        n,
        MAX_REFERENCES,
        "each runs every controller over the plant's time scale",
    )?;
    let cfg_path = args.policy.join("config.json");
    let cfg: TrainConfig = read_json(&cfg_path)?;
    cfg.validate()
        .map_err(|e| input_error(format!("{}: {e:#}", cfg_path.display())))?;
    let pol_path = args.policy.join("policy.json");
    let policy: Policy = read_json(&pol_path)?;
    policy
        .validate()
        .map_err(|e| input_error(format!("{}: {e}", pol_path.display())))?;
    let plant = args.plant.or(over.plant).unwrap_or_else(|| cfg.plant.clone());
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
    let ev = evaluate_controllers(&plant, n, seed, Some(&under_test))?;
    if args.common.json {
        let mut v = evaluation_json(&ev);
        v["trained_on"] = cfg.plant.clone().into();
        v["seed"] = seed.into();
        print_json(&v);
        return Ok(());
    }
    outln!(
        "plant {} (policy trained on {}), {} references from seed {seed}, {} s per run",
        ev.plant,
        cfg.plant,
        ev.references.len(),
        ev.horizon_s
    );
    outln!(
        "{:<6} {:>6} {:>12} {:>12} {:>10} {:>12} {:>9}",
        "",
        "term.",
        "mean sse %",
        "max sse %",
        "mean IAE",
        "overshoot %",
        "settled"
    );
    for c in &ev.controllers {
        let s = &c.summary;
        outln!(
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
        outln!("{}: {}", c.name, c.note);
    }
    for m in &ev.missing {
        outln!("not compared: {m}");
    }
    Ok(())
}
