//! Adam against the update written out by hand (Kingma & Ba, algorithm 1) and gradient clipping.

use cefas_rl::adam::{clip_gradients, Adam, AdamParams, ClipMode};
use cefas_rl::mlp::Dense;

#[test]
fn adam_matches_the_paper_recursion() {
    let hp = AdamParams {
        learning_rate: 0.01,
        beta1: 0.9,
        beta2: 0.999,
        epsilon: 1e-8,
    };
    let mut adam = Adam::new(hp, 2);
    let mut p = vec![1.0, -0.5];
    let grads = [[0.3, -0.1], [0.2, 0.4], [-0.5, 0.0]];
    let (mut m, mut v, mut q) = ([0.0f64; 2], [0.0f64; 2], [1.0f64, -0.5]);
    for (t, g) in grads.iter().enumerate() {
        adam.step(&mut p, g);
        for i in 0..2 {
            m[i] = 0.9 * m[i] + 0.1 * g[i];
            v[i] = 0.999 * v[i] + 0.001 * g[i] * g[i];
            let mh = m[i] / (1.0 - 0.9f64.powi(t as i32 + 1));
            let vh = v[i] / (1.0 - 0.999f64.powi(t as i32 + 1));
            q[i] -= 0.01 * mh / (vh.sqrt() + 1e-8);
        }
    }
    for i in 0..2 {
        assert!((p[i] - q[i]).abs() < 1e-15, "{} vs {}", p[i], q[i]);
    }
    // first step moves by the learning rate in the gradient's sign
    let mut a = Adam::new(hp, 1);
    let mut x = vec![0.0];
    a.step(&mut x, &[123.0]);
    assert!((x[0] + 0.01).abs() < 1e-9);
}

#[test]
fn adam_minimizes_a_quadratic() {
    let mut adam = Adam::new(
        AdamParams {
            learning_rate: 0.05,
            ..AdamParams::default()
        },
        2,
    );
    let mut p = vec![3.0, -2.0];
    for _ in 0..2000 {
        let g = [2.0 * (p[0] - 1.0), 20.0 * (p[1] + 0.5)];
        adam.step(&mut p, &g);
    }
    assert!((p[0] - 1.0).abs() < 1e-3 && (p[1] + 0.5).abs() < 1e-3, "{p:?}");
}

#[test]
fn clipping_per_tensor_and_global() {
    let layers = [Dense {
        n_in: 2,
        n_out: 1,
        offset: 0,
    }];
    // weights [3, 4] (norm 5), bias [0.5]
    let mut g = vec![3.0, 4.0, 0.5];
    let total = clip_gradients(&mut g, &layers, 1.0, ClipMode::PerTensor);
    assert!((total - (25.25f64).sqrt()).abs() < 1e-12);
    assert!((g[0] - 0.6).abs() < 1e-12 && (g[1] - 0.8).abs() < 1e-12 && g[2] == 0.5);
    let mut g = vec![3.0, 4.0, 0.0];
    clip_gradients(&mut g, &layers, 1.0, ClipMode::Global);
    assert!((g[0] - 0.6).abs() < 1e-12 && (g[1] - 0.8).abs() < 1e-12);
    let mut g = vec![0.1, 0.1, 0.1];
    clip_gradients(&mut g, &layers, 1.0, ClipMode::Global);
    assert_eq!(g, vec![0.1, 0.1, 0.1]);
    let mut g = vec![30.0, 40.0, 1.0];
    clip_gradients(&mut g, &layers, f64::INFINITY, ClipMode::Global);
    assert_eq!(g, vec![30.0, 40.0, 1.0]);
}

#[test]
fn invalid_learning_rate_is_named() {
    let e = AdamParams {
        learning_rate: -1.0,
        ..AdamParams::default()
    }
    .validate("DdpgParams.actor_optimizer")
    .unwrap_err();
    assert!(
        e.to_string().contains("DdpgParams.actor_optimizer.learning_rate"),
        "{e}"
    );
}
