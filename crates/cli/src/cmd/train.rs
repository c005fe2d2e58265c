//! `cefas train`: train the thesis' DDPG (or TD3) agent on a plant.
//!
//! ```text
//! cefas train --plant tf21_sys|tf71|tf051|line [--config FILE] [--seed N] [--episodes N] [--out DIR] [--resume]
//! ```
//!
//! Writes into `DIR` (default `runs/<plant>-seed<N>`): `config.json` (the resolved configuration), `log.csv`
//! (one row per episode), `checkpoint.bin` (every `train.checkpoint_every` episodes, atomically), `policy.json`
//! (the delivered policy) and `summary.json` (final average reward, weights' checksum, training time, and the
//! delivered policy's metrics on 20 seeded random references). With `train.eval_every = K > 0` (the plant
//! defaults use 5) the deterministic policy is evaluated every K episodes on those references (`eval.csv`) and the
//! best one is delivered as `policy.json` (the last actor is `policy_final.json`). `--resume` continues from
//! `DIR/checkpoint.bin` with the configuration in `DIR/config.json`; the result is bit-identical to an
//! uninterrupted run, best policy included.
//!
//! The TOML config overrides the plant's defaults key by key:
//! ```toml
//! seed = 1
//! [env]            # cefas_rl::EnvParams (reward coefficients under [env.reward])
//! [agent]          # cefas_rl::DdpgParams (algorithm = "td3" for TD3)
//! [train]          # cefas_rl::TrainParams
//! ```

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use cefas_lti::{convert::tf2ss, Plant, SsPlant, Tf};
use cefas_rl::env::BoxedPlant;
use cefas_rl::evaluate::{summarize, Summary};
use cefas_rl::{DdpgParams, EnvParams, RunOptions, StopReason, ThesisEnv, ThesisEvaluator, TrainParams, Trainer};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::common::{input_error, jf, print_json, CommonArgs};

/// Arguments of `cefas train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Plant: tf21_sys, tf71, tf051 (the identified models, output scaled to MPa) or line (the nonlinear line).
    #[arg(long)]
    pub plant: String,
    /// Seed of the run (overrides the config's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Maximum number of episodes (overrides `train.max_episodes`).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Output directory (default `runs/<plant>-seed<N>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the run in `--out` from its checkpoint.
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    common: CommonArgs,
}

/// The resolved configuration of a run (`config.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Plant name.
    pub plant: String,
    /// Seed.
    pub seed: u64,
    /// Environment.
    pub env: EnvParams,
    /// Agent.
    pub agent: DdpgParams,
    /// Training.
    pub train: TrainParams,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            plant: "tf21_sys".into(),
            seed: 1,
            env: EnvParams::default(),
            agent: DdpgParams::default(),
            train: TrainParams::default(),
        }
    }
}

/// The plant names `train` and `evaluate` accept.
pub const PLANTS: [&str; 4] = ["tf21_sys", "tf71", "tf051", "line"];

/// Numerator and denominator (Pa per V) of an identified thesis model.
pub fn thesis_tf(name: &str) -> Option<(Vec<f64>, Vec<f64>)> {
    match name {
        "tf21_sys" => Some((vec![7.5e6, 4.6e6], vec![1.0, 0.75, 7.4e-8])),
        "tf71" => Some((
            vec![1625.0, -1295.0],
            vec![1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4],
        )),
        "tf051" => Some((vec![7670.0, -1187.0], vec![1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6])),
        _ => None,
    }
}

/// The plant as the environment sees it (output in the plant's units; the env's `output_gain` scales to MPa).
pub fn build_plant(name: &str) -> anyhow::Result<BoxedPlant> {
    if let Some((num, den)) = thesis_tf(name) {
        let ss = tf2ss(&Tf::new(&num, &den)?)?;
        return Ok(BoxedPlant(Box::new(SsPlant::new(ss))));
    }
    if name == "line" {
        let p = cefas_plant::params::PlantParams::default();
        let line = cefas_plant::line::Line::new(&p).map_err(|e| anyhow::anyhow!("line plant: {e}"))?;
        return Ok(BoxedPlant(Box::new(line)));
    }
    Err(input_error(format!(
        "--plant {name:?}: unknown; known plants: {}",
        PLANTS.join(", ")
    )))
}

/// The defaults that learn on each plant ([`cefas_rl::presets`]; docs/validation.md, RL section).
pub fn plant_defaults(name: &str) -> TrainConfig {
    let p = cefas_rl::presets::preset(name).unwrap_or_else(|| cefas_rl::presets::Preset {
        env: EnvParams::default(),
        agent: DdpgParams::default(),
        train: TrainParams::default(),
    });
    TrainConfig {
        plant: name.into(),
        seed: 1,
        env: p.env,
        agent: p.agent,
        train: p.train,
    }
}

fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(bv) if bv.is_table() && v.is_table() => merge(bv, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// The plant defaults overridden by a TOML file (unknown keys are an error naming the key).
pub fn resolve_config(plant: &str, file: Option<&Path>) -> anyhow::Result<TrainConfig> {
    let defaults = plant_defaults(plant);
    let Some(path) = file else { return Ok(defaults) };
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("cannot read config {}: {e}", path.display())))?;
    let over: toml::Value =
        toml::from_str(&text).map_err(|e| input_error(format!("config {}: {e}", path.display())))?;
    let mut base = toml::Value::try_from(&defaults).context("serializing defaults")?;
    merge(&mut base, over);
    let c: TrainConfig = base
        .try_into()
        .map_err(|e| input_error(format!("config {}: {e}", path.display())))?;
    if c.plant != plant {
        return Err(input_error(format!(
            "config {}: plant = {:?} but --plant {plant}",
            path.display(),
            c.plant
        )));
    }
    Ok(c)
}

/// Metrics of a policy on `n` references drawn with `seed` (the acceptance check: 20 references).
pub fn evaluate_policy(
    plant: &str,
    env: &EnvParams,
    policy: &cefas_rl::Policy,
    n: usize,
    seed: u64,
) -> anyhow::Result<(Vec<cefas_rl::Metrics>, Summary)> {
    let ms = ThesisEvaluator::new(build_plant(plant)?, env.clone(), n, seed)?.metrics(policy)?;
    let s = summarize(&ms);
    Ok((ms, s))
}

/// The evaluation callback's evaluator for a configuration (its `train.eval_references` and `train.eval_seed`).
fn evaluator(c: &TrainConfig) -> anyhow::Result<ThesisEvaluator<BoxedPlant>> {
    Ok(ThesisEvaluator::new(
        build_plant(&c.plant)?,
        c.env.clone(),
        c.train.eval_references.max(1),
        c.train.eval_seed,
    )?)
}

/// Seed of the evaluation references in `summary.json` and `cefas evaluate`.
pub const EVAL_SEED: u64 = 2024;

/// JSON of an evaluation summary.
pub fn summary_json(s: &Summary) -> serde_json::Value {
    json!({
        "references": s.n,
        "terminations": s.terminations,
        "mean_steady_state_error_pct": jf(s.mean_steady_state_error_pct),
        "max_steady_state_error_pct": jf(s.max_steady_state_error_pct),
        "mean_iae": jf(s.mean_iae),
        "mean_overshoot_pct": jf(s.mean_overshoot_pct),
        "mean_settling_time_s": jf(s.mean_settling_time),
        "settled": s.settled,
    })
}

/// Runs `cefas train`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !PLANTS.contains(&args.plant.as_str()) {
        return Err(input_error(format!(
            "--plant {:?}: unknown; known plants: {}",
            args.plant,
            PLANTS.join(", ")
        )));
    }
    let out_given = args.out.clone();
    let (config, trainer_start) = if args.resume {
        let dir = out_given
            .clone()
            .ok_or_else(|| input_error("--resume needs --out DIR"))?;
        let cfg_path = dir.join("config.json");
        let text = std::fs::read_to_string(&cfg_path)
            .map_err(|e| input_error(format!("--resume: cannot read {}: {e}", cfg_path.display())))?;
        let mut c: TrainConfig =
            serde_json::from_str(&text).map_err(|e| input_error(format!("{}: {e}", cfg_path.display())))?;
        if c.plant != args.plant {
            return Err(input_error(format!(
                "--resume: {} was trained on {}, not {}",
                dir.display(),
                c.plant,
                args.plant
            )));
        }
        if let Some(n) = args.episodes {
            c.train.max_episodes = n;
        }
        let env = ThesisEnv::new(build_plant(&c.plant)?, c.env.clone())?;
        let mut t = Trainer::resume(env, &dir.join("checkpoint.bin"), Some(c.train.clone()))?;
        t.set_evaluator(Box::new(evaluator(&c)?));
        (c, t)
    } else {
        let mut c = resolve_config(&args.plant, args.common.config.as_deref())?;
        if let Some(s) = args.seed {
            c.seed = s;
        }
        if let Some(n) = args.episodes {
            c.train.max_episodes = n;
        }
        let env = ThesisEnv::new(build_plant(&c.plant)?, c.env.clone()).map_err(|e| input_error(e.to_string()))?;
        let mut t =
            Trainer::new(env, c.agent.clone(), c.train.clone(), c.seed).map_err(|e| input_error(e.to_string()))?;
        t.set_evaluator(Box::new(evaluator(&c)?));
        (c, t)
    };
    let dir = out_given.unwrap_or_else(|| PathBuf::from(format!("runs/{}-seed{}", config.plant, config.seed)));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    std::fs::write(dir.join("config.json"), serde_json::to_string_pretty(&config)?)
        .with_context(|| format!("writing {}/config.json", dir.display()))?;
    let mut trainer = trainer_start;
    let episodes_before = trainer.log.len();
    let steps_before = trainer.total_steps;
    let t0 = Instant::now();
    let reason = trainer.train(&RunOptions {
        out_dir: Some(dir.clone()),
        progress: !args.common.json,
        episode_budget: None,
    })?;
    let wall = t0.elapsed().as_secs_f64();
    let policy = trainer.selected_policy();
    let (_, eval) = evaluate_policy(&config.plant, &config.env, &policy, 20, EVAL_SEED)?;
    let last = trainer.log.last();
    let steps_here = trainer.total_steps - steps_before;
    let summary = json!({
        "plant": config.plant,
        "seed": config.seed,
        "algorithm": config.agent.algorithm,
        "episodes": trainer.log.len(),
        "episodes_this_run": trainer.log.len() - episodes_before,
        "total_steps": trainer.total_steps,
        "stop_reason": match reason {
            StopReason::AverageReward(_) => "average_reward",
            StopReason::MaxEpisodes => "max_episodes",
            StopReason::Budget => "budget",
        },
        "final_reward": last.map(|r| jf(r.reward)),
        "final_average_reward": last.map(|r| jf(r.average_reward)),
        "best_average_reward": jf(trainer.log.iter().map(|r| r.average_reward).fold(f64::NEG_INFINITY, f64::max)),
        "policy_checksum": format!("{:016x}", policy.checksum()),
        "weights_checksum": format!("{:016x}", trainer.agent.checksum()),
        "best_episode": trainer.best.as_ref().map(|b| b.episode),
        "evaluations": trainer.evaluations.len(),
        "wall_s_this_run": jf(wall),
        "steps_per_second": jf(steps_here as f64 / wall.max(1e-9)),
        "evaluation": summary_json(&eval),
        "out": dir.display().to_string(),
    });
    std::fs::write(dir.join("summary.json"), serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("writing {}/summary.json", dir.display()))?;
    if args.common.json {
        print_json(&summary);
    } else {
        println!(
            "{}: {} episodes ({} steps) in {:.1} s, final average reward {:.1}; 20 references: {} terminations, \
             mean steady-state error {:.2} %; weights {:016x}; written to {}",
            config.plant,
            trainer.log.len(),
            trainer.total_steps,
            wall,
            last.map_or(f64::NAN, |r| r.average_reward),
            eval.terminations,
            eval.mean_steady_state_error_pct,
            trainer.agent.checksum(),
            dir.display()
        );
    }
    let _ = trainer.env.plant().n_states();
    Ok(())
}
