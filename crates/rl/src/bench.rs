//! The built-in RL benchmark (`cefas bench rl`): environment steps with one DDPG update each, per second.

use std::time::Instant;

use cefas_lti::Plant;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{Result, RlError};
use crate::{Agent, DdpgParams, Env, EnvParams, ThesisEnv};

/// Most timed steps per repetition (about 10 minutes at 20 µs per step over three repetitions).
pub const MAX_BENCH_STEPS: usize = 10_000_000;

/// Steps taken before timing starts (the replay buffer fills past one minibatch).
pub const WARMUP_STEPS: usize = 1000;

/// What [`ddpg_step_rate`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRate {
    /// Steps per second of each repetition.
    pub rates: Vec<f64>,
    /// The best of them.
    pub best: f64,
    /// Gradient updates made (warm-up included).
    pub updates: u64,
    /// The agent's options (the thesis networks, minibatch 64).
    pub params: DdpgParams,
}

/// Times `repetitions` runs of `steps` environment steps on the thesis environment over `plant`, each step with
/// one exploration action, one stored transition and one DDPG update, after [`WARMUP_STEPS`] untimed steps (one
/// thread, seed 1). `steps` must be in `1..=MAX_BENCH_STEPS`.
pub fn ddpg_step_rate<P: Plant>(plant: P, steps: usize, repetitions: usize) -> Result<StepRate> {
    if !(1..=MAX_BENCH_STEPS).contains(&steps) {
        return Err(RlError::invalid(
            "steps",
            steps,
            &format!("must be in 1..={MAX_BENCH_STEPS}"),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut env = ThesisEnv::new(plant, EnvParams::default())?;
    let params = DdpgParams::default();
    let mut agent = Agent::new(params.clone(), 3, 1, &mut rng)?;
    let (mut o, mut o2, mut act) = ([0.0; 3], [0.0; 3], [0.0; 1]);
    env.reset(&mut rng, &mut o)?;
    let mut updates = 0u64;
    let mut step = |env: &mut ThesisEnv<P>, agent: &mut Agent, rng: &mut ChaCha8Rng| -> Result<()> {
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
    for _ in 0..WARMUP_STEPS {
        step(&mut env, &mut agent, &mut rng)?;
    }
    let mut rates = Vec::new();
    for _ in 0..repetitions.max(1) {
        let t0 = Instant::now();
        for _ in 0..steps {
            step(&mut env, &mut agent, &mut rng)?;
        }
        rates.push(steps as f64 / t0.elapsed().as_secs_f64());
    }
    let best = rates.iter().cloned().fold(0.0, f64::max);
    Ok(StepRate {
        rates,
        best,
        updates,
        params,
    })
}
