//! `cefas bench`: built-in benchmarks.
//!
//! `cefas bench rl [--steps N] [--json]`: environment steps with one DDPG update each (thesis networks,
//! minibatch 64) on the thesis environment over tf21_sys, after a warm-up of 1000 steps; the best of three
//! repetitions. The peer is `tools/peers/sb3_ddpg.py` (Stable-Baselines3 DDPG on the same environment).

use std::time::Instant;

use cefas_rl::{Agent, DdpgParams, Env, EnvParams, ThesisEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::json;

use crate::common::{input_error, jf, print_json, CommonArgs};
use cefas_thesis::study::plants::study_plant;

/// Arguments of `cefas bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Debug, clap::Subcommand)]
enum What {
    /// DDPG: environment steps with one gradient update each, per second.
    Rl(RlArgs),
}

/// Arguments of `cefas bench rl`.
#[derive(Debug, clap::Args)]
struct RlArgs {
    /// Timed steps per repetition.
    #[arg(long, default_value_t = 20_000)]
    steps: usize,
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Rl(a) => bench_rl(a),
    }
}

fn bench_rl(a: RlArgs) -> anyhow::Result<()> {
    if a.steps == 0 {
        return Err(input_error("--steps must be positive"));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut env = ThesisEnv::new(study_plant("tf21_sys")?.build()?, EnvParams::default())?;
    let params = DdpgParams::default();
    let mut agent = Agent::new(params.clone(), 3, 1, &mut rng)?;
    let (mut o, mut o2, mut act) = ([0.0; 3], [0.0; 3], [0.0; 1]);
    env.reset(&mut rng, &mut o)?;
    let mut updates = 0u64;
    let mut step = |env: &mut ThesisEnv<_>, agent: &mut Agent, rng: &mut ChaCha8Rng| -> anyhow::Result<()> {
        agent.explore(&o, rng, &mut act);
        let st = env.step(&act, &mut o2)?;
        agent.remember(&o, &act, st.reward, &o2, st.terminated);
        if agent.update(rng).is_some() {
            updates += 1;
        }
        o = o2;
        if st.terminated || st.truncated {
            env.reset(rng, &mut o)?;
        }
        Ok(())
    };
    for _ in 0..1000 {
        step(&mut env, &mut agent, &mut rng)?;
    }
    let mut rates = Vec::new();
    for _ in 0..3 {
        let t0 = Instant::now();
        for _ in 0..a.steps {
            step(&mut env, &mut agent, &mut rng)?;
        }
        rates.push(a.steps as f64 / t0.elapsed().as_secs_f64());
    }
    let best = rates.iter().cloned().fold(0.0, f64::max);
    if a.common.json {
        print_json(&json!({
            "benchmark": "rl",
            "what": "environment steps with one DDPG update each (tf21_sys, thesis networks, minibatch 64)",
            "steps_per_second": jf(best),
            "microseconds_per_step": jf(1e6 / best),
            "repetitions": rates.iter().map(|r| jf(*r)).collect::<Vec<_>>(),
            "steps": a.steps,
            "minibatch": params.minibatch,
            "updates": updates,
            "threads": 1,
        }));
    } else {
        println!(
            "rl: {best:.0} environment steps with one DDPG update each per second ({:.1} µs/step; tf21_sys, thesis \
             networks, minibatch {}; best of 3 x {} steps)",
            1e6 / best,
            params.minibatch,
            a.steps
        );
    }
    Ok(())
}
