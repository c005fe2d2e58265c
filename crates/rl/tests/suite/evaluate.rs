//! Evaluation: the policy run as a controller (`PolicyRuntime`) in the one closed loop of `cefas-control`
//! reproduces the training environment's episode exactly (same voltages, same pressures, bit for bit).

use crate::common_plants;

use cefas_rl::evaluate::rollout;
use cefas_rl::{Agent, DdpgParams, Env, EnvParams, Policy, PolicyRuntime, ThesisEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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
    // the training environment, stepped with the deterministic actor
    let mut env = ThesisEnv::new(common_plants::tf21(), ep.clone()).unwrap();
    let mut net = policy.network().unwrap();
    let mut obs = [0.0; 3];
    env.reset_to(42.0, &mut obs).unwrap();
    let mut y_env = vec![env.pressure()];
    let mut u_env = vec![];
    for _ in 0..env.max_steps() {
        let a = net.forward(&policy.params, &obs, 1)[0];
        let st = env.step(&[a], &mut obs).unwrap();
        u_env.push(env.voltage());
        y_env.push(env.pressure());
        assert!(!st.terminated);
    }
    // the same policy in the one closed loop
    let mut rt = PolicyRuntime::new(policy.clone(), ep.clone()).unwrap();
    let mut plant = common_plants::tf21();
    let run = rollout(&mut plant, &mut rt, &ep, 42.0, None).unwrap();
    assert!(!run.terminated);
    assert_eq!(run.y[0].len(), y_env.len());
    for k in 0..u_env.len() {
        assert_eq!(run.u[0][k], u_env[k], "voltage at sample {k}");
        assert_eq!(run.y[0][k + 1], y_env[k + 1], "pressure at sample {}", k + 1);
    }
    let m = run.tracking(0).unwrap();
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
