//! `cefas bench`: built-in benchmarks.
//!
//! `cefas bench rl [--steps N] [--json]`: environment steps with one DDPG update each (thesis networks,
//! minibatch 64) on the thesis environment over tf21_sys, after a warm-up of 1000 steps; the best of three
//! repetitions (`cefas_rl::bench::ddpg_step_rate`; `--steps` at most 1e7). The peer is
//! `tools/peers/sb3_ddpg.py` (Stable-Baselines3 DDPG on the same environment). `--config` is refused: the
//! benchmark's only input is `--steps`.

use cefas_rl::bench::{ddpg_step_rate, MAX_BENCH_STEPS};
use cefas_thesis::study::plants::study_plant;
use serde_json::json;

use crate::common::{at_most, input_error, jf, no_config, print_json, CommonArgs};

/// Arguments of `cefas bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(Debug, clap::Subcommand)]
enum BenchWhat {
    /// DDPG: environment steps with one gradient update each, per second.
    Rl(RlArgs),
}

/// Arguments of `cefas bench rl`.
#[derive(Debug, clap::Args)]
struct RlArgs {
    /// Timed steps per repetition (at most 10000000).
    #[arg(long, default_value_t = 20_000)]
    steps: usize,
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas bench`.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let BenchWhat::Rl(a) = args.what;
    no_config(&a.common, "bench rl", "its only input is --steps")?;
    if a.steps == 0 {
        return Err(input_error("--steps must be positive"));
    }
    at_most(
        "--steps",
        a.steps,
        MAX_BENCH_STEPS,
        "three timed repetitions of that many steps",
    )?;
    let r = ddpg_step_rate(study_plant("tf21_sys")?.build()?, a.steps, 3)?;
    if a.common.json {
        print_json(&json!({
            "benchmark": "rl",
            "what": "environment steps with one DDPG update each (tf21_sys, thesis networks, minibatch 64)",
            "steps_per_second": jf(r.best),
            "microseconds_per_step": jf(1e6 / r.best),
            "repetitions": r.rates.iter().map(|v| jf(*v)).collect::<Vec<_>>(),
            "steps": a.steps,
            "minibatch": r.params.minibatch,
            "updates": r.updates,
            "threads": 1,
        }));
    } else {
        outln!(
            "rl: {:.0} environment steps with one DDPG update each per second ({:.1} µs/step; tf21_sys, thesis \
             networks, minibatch {}; best of 3 x {} steps)",
            r.best,
            1e6 / r.best,
            r.params.minibatch,
            a.steps
        );
    }
    Ok(())
}
