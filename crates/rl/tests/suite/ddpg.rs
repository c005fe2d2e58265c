//! The agent: thesis network sizes, soft update of the targets, TD3's delayed actor, parameter validation, and a
//! short seeded learning test (deterministic: fixed seed, asserts improvement).

use crate::common_plants;

use cefas_rl::evaluate::rollout;
use cefas_rl::train::{RunOptions, TrainParams, Trainer};
use cefas_rl::PolicyRuntime;
use cefas_rl::{Agent, Algorithm, DdpgParams, EnvParams, ThesisEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn filled_agent(p: DdpgParams, seed: u64) -> (Agent, ChaCha8Rng) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut agent = Agent::new(p, 3, 1, &mut rng).unwrap();
    for i in 0..200 {
        let x = i as f64 * 0.01;
        agent.remember(
            &[x, -x, 0.5 * x],
            &[x.sin()],
            x.cos(),
            &[x + 0.01, -x, 0.5 * x],
            i % 50 == 49,
        );
    }
    (agent, rng)
}

#[test]
fn thesis_network_sizes() {
    let (agent, _) = filled_agent(DdpgParams::default(), 1);
    // actor 3 -> FC 3 -> tanh -> FC 1
    assert_eq!(agent.actor.params.len(), 3 * 3 + 3 + 3 + 1);
    // critic: FC 50 (3 in), FC 25 (50 in), action FC 25 (1 in), FC 1 (25 in)
    assert_eq!(agent.critic.params.len(), 4 * 50 + 51 * 25 + 2 * 25 + 26);
    assert!(agent.critic2.is_none());
    let t = DdpgParams::thesis();
    assert_eq!(
        (t.discount, t.target_smooth, t.minibatch, t.buffer_length),
        (1.0, 1e-3, 64, 1_000_000)
    );
    assert_eq!(
        (
            t.actor_optimizer.learning_rate,
            t.critic_optimizer.learning_rate,
            t.gradient_threshold
        ),
        (0.1, 0.1, 1.0)
    );
}

#[test]
fn targets_follow_by_soft_update() {
    let p = DdpgParams {
        target_smooth: 0.1,
        ..DdpgParams::default()
    };
    let (mut agent, mut rng) = filled_agent(p, 2);
    let before_actor = agent.actor.target.clone();
    let before_critic = agent.critic.target.clone();
    let params_before = agent.actor.params.clone();
    let stats = agent.update(&mut rng).unwrap();
    assert!(stats.critic_loss.is_finite() && stats.actor_loss.is_some());
    assert_ne!(agent.actor.params, params_before);
    for ((t, b), p) in agent.actor.target.iter().zip(&before_actor).zip(&agent.actor.params) {
        assert!((t - (0.1 * p + 0.9 * b)).abs() < 1e-15);
    }
    for ((t, b), p) in agent.critic.target.iter().zip(&before_critic).zip(&agent.critic.params) {
        assert!((t - (0.1 * p + 0.9 * b)).abs() < 1e-15);
    }
}

#[test]
fn td3_updates_actor_every_second_step() {
    let p = DdpgParams {
        algorithm: Algorithm::Td3,
        ..DdpgParams::default()
    };
    let (mut agent, mut rng) = filled_agent(p, 3);
    assert!(agent.critic2.is_some());
    let a0 = agent.actor.params.clone();
    let s1 = agent.update(&mut rng).unwrap();
    assert!(s1.actor_loss.is_none());
    assert_eq!(agent.actor.params, a0);
    let s2 = agent.update(&mut rng).unwrap();
    assert!(s2.actor_loss.is_some());
    assert_ne!(agent.actor.params, a0);
}

#[test]
fn no_update_before_a_minibatch_is_stored() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut agent = Agent::new(DdpgParams::default(), 3, 1, &mut rng).unwrap();
    for _ in 0..63 {
        agent.remember(&[0.0; 3], &[0.0], 0.0, &[0.0; 3], false);
        assert!(agent.update(&mut rng).is_none());
    }
    agent.remember(&[0.0; 3], &[0.0], 0.0, &[0.0; 3], false);
    assert!(agent.update(&mut rng).is_some());
}

#[test]
fn invalid_parameters_name_the_field() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (p, field) in [
        (
            DdpgParams {
                minibatch: 0,
                ..DdpgParams::default()
            },
            "DdpgParams.minibatch",
        ),
        (
            DdpgParams {
                discount: 1.5,
                ..DdpgParams::default()
            },
            "DdpgParams.discount",
        ),
        (
            DdpgParams {
                target_smooth: 0.0,
                ..DdpgParams::default()
            },
            "DdpgParams.target_smooth",
        ),
        (
            DdpgParams {
                buffer_length: 10,
                ..DdpgParams::default()
            },
            "DdpgParams.buffer_length",
        ),
        (
            DdpgParams {
                critic_state_hidden: vec![0],
                ..DdpgParams::default()
            },
            "DdpgParams.critic_state_hidden",
        ),
    ] {
        let e = Agent::new(p, 3, 1, &mut rng).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
}

/// Mean |e| over the last 10 % of short rollouts at fixed references.
fn tracking_error(ep: &EnvParams, t: &Trainer<ThesisEnv<cefas_lti::SsPlant>>) -> f64 {
    let mut rt = PolicyRuntime::new(t.policy(), ep.clone()).unwrap();
    let mut plant = common_plants::tf21();
    let refs = [25.0, 40.0, 55.0, 70.0];
    refs.iter()
        .map(|&r| {
            rollout(&mut plant, &mut rt, ep, r, None)
                .unwrap()
                .tracking(0)
                .unwrap()
                .steady_state_error_pct
        })
        .sum::<f64>()
        / 4.0
}

#[test]
fn short_seeded_training_improves_tracking() {
    let ep = EnvParams {
        final_time: 30.0,
        ..EnvParams::default()
    };
    let env = ThesisEnv::new(common_plants::tf21(), ep.clone()).unwrap();
    let tp = TrainParams {
        max_episodes: 40,
        window: 5,
        stop_average_reward: None,
        checkpoint_every: 100,
        ..TrainParams::default()
    };
    let mut t = Trainer::new(env, DdpgParams::default(), tp, 3).unwrap();
    let before = tracking_error(&ep, &t);
    let first: f64 = t.log.iter().map(|r| r.reward).sum();
    assert_eq!(first, 0.0);
    t.train(&RunOptions::default()).unwrap();
    let after = tracking_error(&ep, &t);
    let early = t.log[..5].iter().map(|r| r.reward).sum::<f64>() / 5.0;
    let late = t.log[35..].iter().map(|r| r.reward).sum::<f64>() / 5.0;
    eprintln!("steady-state error {before:.2} % -> {after:.2} %, episode reward {early:.1} -> {late:.1}");
    assert!(late > early + 50.0, "reward {early} -> {late}");
    assert!(after < 0.5 * before, "steady-state error {before} % -> {after} %");
}
