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
//! uninterrupted run, best policy included. `--resume` refuses `--config` (the run's configuration is its
//! `config.json`, checked as `cefas evaluate` checks it) and an `--episodes` below the episodes already done.
//! Sizes are bounded (`cefas_rl::limits`: steps per episode, widths, minibatch, buffer, episodes): beyond a
//! limit the configuration is refused naming the field; training shows its progress, and Ctrl-C ends it after the
//! episode in progress with a checkpoint written there (exit code 1, the message names it).
//!
//! The TOML config overrides the plant's defaults key by key:
//! ```toml
//! seed = 1
//! [env]            # cefas_rl::EnvParams (reward coefficients under [env.reward])
//! [agent]          # cefas_rl::DdpgParams (algorithm = "td3" for TD3)
//! [train]          # cefas_rl::TrainParams
//! ```

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use cefas_control::metrics::summarize;
use cefas_lti::Plant;
use cefas_rl::{RunOptions, StopReason, ThesisEnv, ThesisEvaluator, Trainer};
use cefas_thesis::study::plants::{resolve_config, study_plant, TrainConfig, EVAL_SEED};
use serde_json::json;

use cefas_thesis::documents::summary_json;

use crate::common::{input_error, jf, no_config, print_json, CommonArgs};

/// Arguments of `cefas train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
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

fn evaluator(c: &TrainConfig) -> anyhow::Result<ThesisEvaluator<Box<dyn Plant>>> {
    Ok(ThesisEvaluator::new(
        study_plant(&c.plant)?.build()?,
        c.env.clone(),
        c.train.eval_references.max(1),
        c.train.eval_seed,
    )?)
}

/// Runs `cefas train`.
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    study_plant(&args.plant)?;
    let out_given = args.out.clone();
    let (config, trainer_start) = if args.resume {
        no_config(&args.common, "train --resume", "the run continues with DIR/config.json")?;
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
        c.validate()
            .map_err(|e| input_error(format!("{}: {e:#}", cfg_path.display())))?;
        let env = ThesisEnv::new(study_plant(&c.plant)?.build()?, c.env.clone())?;
        let ckpt = dir.join("checkpoint.bin");
        let mut t = Trainer::resume(env, &ckpt, Some(c.train.clone())).map_err(|e| input_error(e.to_string()))?;
        if t.log.len() > c.train.max_episodes {
            return Err(input_error(format!(
                "--episodes {}: the run in {} has {} episodes done; give at least that many",
                c.train.max_episodes,
                dir.display(),
                t.log.len()
            )));
        }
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
        let env =
            ThesisEnv::new(study_plant(&c.plant)?.build()?, c.env.clone()).map_err(|e| input_error(e.to_string()))?;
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
    let opts = RunOptions {
        out_dir: Some(dir.clone()),
        progress: !args.common.json,
        episode_budget: None,
    };
    let reason = trainer.train_until(&opts, &crate::common::interrupt_flag())?;
    if reason == StopReason::Interrupted {
        return Err(anyhow::anyhow!(
            "interrupted after {} episodes: checkpoint written to {}; continue with `cefas train --plant {} \
             --resume --out {}`",
            trainer.log.len(),
            dir.join("checkpoint.bin").display(),
            config.plant,
            dir.display()
        ));
    }
    let wall = t0.elapsed().as_secs_f64();
    let policy = trainer.selected_policy();
    let eval = summarize(
        &ThesisEvaluator::new(study_plant(&config.plant)?.build()?, config.env.clone(), 20, EVAL_SEED)?
            .metrics(&policy)?,
    );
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
            StopReason::Budget | StopReason::Interrupted => "budget",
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
        outln!(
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
