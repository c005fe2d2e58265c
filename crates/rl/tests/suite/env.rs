//! The thesis environment: eq. 4.1 term by term, termination, truncation, reset range, observation order.

use crate::common_plants;

use cefas_rl::env::{Env, EnvParams, RewardParams, ThesisEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn reward_terms_of_eq_4_1() {
    let r = RewardParams {
        a: 0.5,
        b: 3.0,
        c: 2.0,
        d: 1.0,
        e_bonus: 0.25,
        f: 150.0,
        g: -50.0,
        h: 0.01,
        k: 4.0,
        penalty: 100.0,
    };
    // slow, inside, small integral: -0.5*2 + 3 + 0.25 - 0.01*10
    assert!((r.reward(-2.0, 0.5, 40.0, 10.0) - (-1.0 + 3.0 + 0.25 - 0.1)).abs() < 1e-12);
    // fast: the rate penalty -c instead of the bonus
    assert!((r.reward(2.0, -1.5, 40.0, 10.0) - (-1.0 + 3.0 - 2.0 - 0.1)).abs() < 1e-12);
    // the integral penalty is capped at -k
    assert!((r.reward(0.0, 0.0, 40.0, 1e6) - (3.0 + 0.25 - 4.0)).abs() < 1e-12);
    // out of bounds: P >= f or P < g
    assert!((r.reward(0.0, 0.0, 150.0, 0.0) - (3.25 - 100.0)).abs() < 1e-12);
    assert!((r.reward(0.0, 0.0, -50.1, 0.0) - (3.25 - 100.0)).abs() < 1e-12);
    assert!((r.reward(0.0, 0.0, -50.0, 0.0) - 3.25).abs() < 1e-12);
}

#[test]
fn episode_truncates_after_tf_over_ts_steps() {
    let mut env = ThesisEnv::new(common_plants::tf21(), EnvParams::default()).unwrap();
    assert_eq!(env.max_steps(), 2000);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut obs = [0.0; 3];
    env.reset(&mut rng, &mut obs).unwrap();
    let r = env.reference();
    assert!((20.0..80.0).contains(&r));
    let s = EnvParams::default().obs_scale;
    assert_eq!(obs, [0.0, s[1] * r, 0.0]);
    // zero voltage: tf21 stays at rest; never terminates, truncates at 2000
    let mut n = 0;
    loop {
        let st = env.step(&[0.0], &mut obs).unwrap();
        n += 1;
        assert!(!st.terminated);
        if st.truncated {
            break;
        }
    }
    assert_eq!(n, 2000);
    // observation order: integrated error, error, pressure
    assert!((obs[0] - s[0] * r * 200.0).abs() < 1e-9 * r * 200.0);
    assert!((obs[1] - s[1] * r).abs() < 1e-12);
    assert_eq!(obs[2], 0.0);
}

#[test]
fn termination_when_pressure_leaves_bounds() {
    let mut env = ThesisEnv::new(common_plants::tf21(), EnvParams::default()).unwrap();
    let mut obs = [0.0; 3];
    env.reset_to(50.0, &mut obs).unwrap();
    let mut steps = 0;
    let last = loop {
        let st = env.step(&[10.0], &mut obs).unwrap();
        steps += 1;
        if st.terminated || st.truncated {
            break st;
        }
    };
    assert!(last.terminated && !last.truncated);
    assert!(env.pressure() > 150.0);
    assert!(last.reward < -90.0);
    // 10 V into ≈ 7.5/s + 6.1/s² MPa: about 2 s to cross 150 MPa
    assert!((10..40).contains(&steps), "{steps} steps");
    // the voltage is clipped
    assert_eq!(env.voltage(), 10.0);
    env.step(&[1e3], &mut obs).unwrap();
    assert_eq!(env.voltage(), 10.0);
}

#[test]
fn bad_parameters_are_named() {
    let p = EnvParams {
        sample_time: -0.1,
        ..EnvParams::default()
    };
    let e = ThesisEnv::new(common_plants::tf21(), p).unwrap_err();
    assert!(e.to_string().contains("EnvParams.sample_time"), "{e}");
    let p = EnvParams {
        reward: RewardParams {
            a: f64::NAN,
            ..RewardParams::default()
        },
        ..EnvParams::default()
    };
    assert!(ThesisEnv::new(common_plants::tf21(), p)
        .unwrap_err()
        .to_string()
        .contains("RewardParams.a"));
    let mut env = ThesisEnv::new(common_plants::tf21(), EnvParams::default()).unwrap();
    let mut obs = [0.0; 3];
    env.reset_to(30.0, &mut obs).unwrap();
    assert!(env.step(&[f64::NAN], &mut obs).is_err());
    assert!(env.step(&[1.0, 2.0], &mut obs).is_err());
}
