//! Evaluation: metrics on hand-made trajectories, and the policy run as a controller (`PolicyRuntime`) reproduces
//! the environment rollout exactly.

mod common_plants;

use cefas_lti::Plant;
use cefas_rl::evaluate::{metrics, rollout, summarize, Trajectory};
use cefas_rl::{Agent, DdpgParams, EnvParams, Policy, PolicyRuntime, ThesisEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn metrics_of_a_known_trajectory() {
    // 0, 5, 11, 10.5, 10, 10, ... at r = 10, Ts = 1, horizon 20
    let mut y = vec![0.0, 5.0, 11.0, 10.5];
    y.extend(std::iter::repeat_n(10.0, 17));
    let tr = Trajectory {
        sample_time: 1.0,
        reference: 10.0,
        y,
        u: vec![0.0; 20],
        terminated: false,
        horizon: 20,
    };
    let m = metrics(&tr);
    assert!((m.iae - (5.0 + 1.0 + 0.5)).abs() < 1e-12);
    assert!((m.overshoot_pct - 10.0).abs() < 1e-12);
    // |e| > 0.2 last at index 3 (0.5): settled from t = 4
    assert_eq!(m.settling_time, Some(4.0));
    assert_eq!(m.steady_state_error, 0.0);
    let mut t2 = tr.clone();
    t2.terminated = true;
    let m2 = metrics(&t2);
    assert!(m2.terminated && m2.settling_time.is_none() && m2.steady_state_error_pct.is_infinite());
    let s = summarize(&[m, m2]);
    assert_eq!((s.n, s.terminations, s.settled), (2, 1, 1));
}

#[test]
fn policy_runtime_reproduces_the_environment_rollout() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let agent = Agent::new(DdpgParams::default(), 3, 1, &mut rng).unwrap();
    let mut policy = Policy::from_agent(&agent);
    // a gain that keeps the loop in bounds: u ≈ 5 e_obs
    policy.params = vec![
        0.0, 1.0, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0,
    ];
    let ep = EnvParams::default();
    let mut env = ThesisEnv::new(common_plants::tf21(), ep.clone()).unwrap();
    let tr = rollout(&mut env, &policy, 42.0).unwrap();
    assert!(!tr.terminated);
    let mut rt = PolicyRuntime::new(policy.clone(), ep.clone()).unwrap();
    let mut plant = common_plants::tf21();
    plant.reset(None).unwrap();
    let mut y = [0.0];
    plant.output(&mut y);
    for k in 0..tr.u.len() {
        let u = rt.voltage(42.0, y[0] * ep.output_gain);
        assert_eq!(u, tr.u[k], "sample {k}");
        plant.step(&[u], ep.sample_time).unwrap();
        plant.output(&mut y);
        assert_eq!(y[0] * ep.output_gain, tr.y[k + 1]);
    }
    let m = metrics(&tr);
    assert!(m.steady_state_error_pct < 1.0, "{m:?}");
    // the policy file round-trips exactly
    let s = serde_json::to_string(&policy).unwrap();
    let back: Policy = serde_json::from_str(&s).unwrap();
    assert_eq!(back, policy);
    assert!(Policy {
        params: vec![1.0],
        ..policy
    }
    .validate()
    .is_err());
}
