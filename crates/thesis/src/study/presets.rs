//! Plant-specific defaults: the environment, agent and training options `cefas train --plant NAME` starts from
//! (and the acceptance tests use), one place for both. Why each differs from the generic defaults is in
//! docs/validation.md, section "Reinforcement learning".

use cefas_rl::{Algorithm, DdpgParams, EnvParams, RewardParams, TrainParams};

/// Seed of the validation references on which the evaluation callback selects the policy (the test set of
/// `cefas evaluate` uses seed 2024).
pub const VALIDATION_SEED: u64 = 7;

/// Environment, agent and training options for one plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    /// Environment.
    pub env: EnvParams,
    /// Agent.
    pub agent: DdpgParams,
    /// Training.
    pub train: TrainParams,
}

/// The defaults of `cefas train --plant name` (`None` for an unknown name).
///
/// Common to all: train for a fixed number of episodes (no reward target: the thesis' 8000 is out of reach with
/// these reward coefficients) and evaluate the deterministic policy every 5 episodes on 20 validation references
/// (seed [`VALIDATION_SEED`]), keeping the best (the evaluation callback of [`cefas_rl::train`]). The acceptance
/// figures (`summary.json`, `cefas evaluate`) are measured on the 20 test references of seed 2024, which the
/// selection never sees.
pub fn preset(name: &str) -> Option<Preset> {
    let mut env = EnvParams::default();
    let mut agent = DdpgParams::default();
    let mut train = TrainParams {
        stop_average_reward: None,
        max_episodes: 40,
        eval_every: 5,
        eval_seed: VALIDATION_SEED,
        ..TrainParams::default()
    };
    match name {
        "tf21_sys" => {}
        "tf71" => {
            // DC gain -6.4 MPa/V: 80 MPa needs about -12.5 V; the 7th-order dynamics are slow (pole at -0.0054).
            env.action_scale = 5.0;
            env.u_min = -20.0;
            env.u_max = 20.0;
            env.obs_scale = [0.002, 0.05, 0.01];
            env.reward = RewardParams {
                d: 5.0,
                ..RewardParams::default()
            };
            agent.noise.std_dev = 0.1;
        }
        "tf051" => {
            // DC gain -158 MPa/V and two poles on the imaginary axis: small voltages.
            env.action_scale = 0.5;
            env.u_min = -2.0;
            env.u_max = 2.0;
        }
        "line" => {
            line(&mut env, &mut agent, &mut train);
        }
        "dynamic_line_pressure" => dynamic_line_pressure(&mut env),
        _ => return None,
    }
    Some(Preset { env, agent, train })
}

/// The nonlinear line: its output is already in MPa (`line.output_gain` 1e-6 of the plant parameters), its
/// actuator integrates (about 5800 MPa per volt-second at 50 MPa, 15 times more at 20 MPa, 4 times less at
/// 80 MPa: the rolling map is steep at small drafts) with a lightly damped mode at -2.19 ± 9.11j rad/s, so the
/// voltages are millivolts: action × 1 mV clipped to ±10 mV. TD3 instead of DDPG (DDPG's policy swings between
/// good and oscillating at the low references from one evaluation to the next), 80 episodes.
fn line(env: &mut EnvParams, agent: &mut DdpgParams, train: &mut TrainParams) {
    env.output_gain = 1.0;
    env.action_scale = 1e-3;
    env.u_min = -0.01;
    env.u_max = 0.01;
    agent.algorithm = Algorithm::Td3;
    train.max_episodes = 80;
}

/// The dynamic line's pressure channel (`dynamic_line_pressure`: the temperature PI loop closed, nominal point
/// 5.656 V, 31.166 MPa): the output is in MPa already (gain 1), the voltage is the actuator's own ±10 V
/// (action × 10 V), references drawn from 28-36 MPa (-10 % to +15 % of the nominal pressure: the line-control
/// comparison's +10 % step inside), episodes of 6 s at the thesis' agent sample time 0.1 s (the line-control
/// scenarios step at 1 s; the pressure needs 2.4 s at full voltage to rise by 10 %), termination outside
/// 0-80 MPa, observation scales for errors of a few MPa, and the error weight `a` of eq. 4.1 raised to 1 per
/// MPa (the default 0.1 makes a 3 MPa error cost less than the constant reward).
fn dynamic_line_pressure(env: &mut EnvParams) {
    env.sample_time = 0.1;
    env.final_time = 6.0;
    env.reference_min = 28.0;
    env.reference_max = 36.0;
    env.output_gain = 1.0;
    env.y_min = 0.0;
    env.y_max = 80.0;
    env.action_scale = 10.0;
    env.u_min = -10.0;
    env.u_max = 10.0;
    env.obs_scale = [0.2, 0.3, 0.03];
    env.reward = RewardParams {
        a: 1.0,
        f: 80.0,
        g: 0.0,
        ..RewardParams::default()
    };
}
