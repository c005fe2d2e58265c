//! Three training episodes of the thesis' DDPG agent on tf21_sys, then the deterministic policy's rollout in
//! the one closed loop at 50 MPa (an untrained agent: this shows the mechanics, not a result).
//!
//! `cargo run -p cefas-rl --example three_episodes`

use cefas_lti::{convert::tf2ss, SsPlant, Tf};
use cefas_rl::evaluate::rollout;
use cefas_rl::{DdpgParams, EnvParams, PolicyRuntime, ThesisEnv, TrainParams, Trainer};

fn main() -> cefas_rl::Result<()> {
    let tf21 = Tf::new(&[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8])?;
    let plant = || tf2ss(&tf21).map(SsPlant::new);
    let env = ThesisEnv::new(plant()?, EnvParams::default())?;
    let train = TrainParams {
        max_episodes: 3,
        stop_average_reward: None,
        ..TrainParams::default()
    };
    let mut t = Trainer::new(env, DdpgParams::default(), train, 1)?;
    for _ in 0..3 {
        let r = t.run_episode()?;
        println!("episode {}: {} steps, reward {:.1}", r.episode, r.steps, r.reward);
    }
    let mut rt = PolicyRuntime::new(t.policy(), EnvParams::default())?;
    let run = rollout(&mut plant()?, &mut rt, &EnvParams::default(), 50.0, None)?;
    let m = run.tracking(0)?;
    println!(
        "policy at 50 MPa: terminated {}, steady-state error {:.1} %",
        m.terminated, m.steady_state_error_pct
    );
    Ok(())
}
