//! Gradient checks of every layer, of the actor and of the critic (parameters and action input) against central
//! finite differences; soft update and checksum.

use cefas_rl::mlp::{checksum, soft_update, Activation, Critic, Dense, Mlp};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const H: f64 = 1e-6;

fn rand_vec(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn close(a: f64, b: f64, what: &str) {
    let tol = 1e-6 * (1.0 + a.abs().max(b.abs()));
    assert!((a - b).abs() <= tol, "{what}: analytic {a} vs finite difference {b}");
}

/// L = Σ c·out for an MLP; checks ∂L/∂θ and ∂L/∂x.
fn check_mlp(sizes: &[usize], acts: &[Activation], batch: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut net = Mlp::new(sizes, acts, 0, batch);
    let mut p = vec![0.0; net.n_params()];
    net.init(&mut p, &mut rng);
    // non-zero biases so every parameter matters
    for v in p.iter_mut() {
        *v += rng.random_range(-0.3..0.3);
    }
    let x = rand_vec(&mut rng, sizes[0] * batch);
    let c = rand_vec(&mut rng, sizes[sizes.len() - 1] * batch);
    let loss = |net: &mut Mlp, p: &[f64], x: &[f64]| -> f64 {
        net.forward(p, x, batch).iter().zip(&c).map(|(o, c)| o * c).sum()
    };
    loss(&mut net, &p, &x);
    let mut g = vec![0.0; p.len()];
    let mut dx = vec![0.0; x.len()];
    net.backward(&p, &c, batch, Some(&mut g), Some(&mut dx));
    for i in 0..p.len() {
        let mut pp = p.clone();
        pp[i] += H;
        let lp = loss(&mut net, &pp, &x);
        pp[i] -= 2.0 * H;
        let lm = loss(&mut net, &pp, &x);
        close(g[i], (lp - lm) / (2.0 * H), &format!("dL/dθ[{i}] {sizes:?} {acts:?}"));
    }
    for i in 0..x.len() {
        let mut xx = x.clone();
        xx[i] += H;
        let lp = loss(&mut net, &p, &xx);
        xx[i] -= 2.0 * H;
        let lm = loss(&mut net, &p, &xx);
        close(dx[i], (lp - lm) / (2.0 * H), &format!("dL/dx[{i}] {sizes:?}"));
    }
}

#[test]
fn dense_identity_layer_gradients() {
    check_mlp(&[4, 3], &[Activation::Identity], 5, 1);
}

#[test]
fn dense_tanh_layer_gradients() {
    check_mlp(&[3, 6], &[Activation::Tanh], 4, 2);
}

#[test]
fn dense_relu_layer_gradients() {
    check_mlp(&[3, 8], &[Activation::Relu], 4, 3);
}

#[test]
fn thesis_actor_gradients() {
    check_mlp(&[3, 3, 1], &[Activation::Tanh, Activation::Identity], 7, 4);
}

#[test]
fn deep_mixed_network_gradients() {
    check_mlp(
        &[3, 10, 6, 2],
        &[Activation::Relu, Activation::Tanh, Activation::Tanh],
        3,
        5,
    );
}

#[test]
fn thesis_critic_parameter_and_action_gradients() {
    let batch = 6;
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut net = Critic::new(3, 1, &[50], 25, batch);
    assert_eq!(net.n_params(), (3 + 1) * 50 + (50 + 1) * 25 + (1 + 1) * 25 + (25 + 1));
    let mut p = vec![0.0; net.n_params()];
    net.init(&mut p, &mut rng);
    for v in p.iter_mut() {
        *v += rng.random_range(-0.2..0.2);
    }
    let s = rand_vec(&mut rng, 3 * batch);
    let a = rand_vec(&mut rng, batch);
    let c = rand_vec(&mut rng, batch);
    let loss = |net: &mut Critic, p: &[f64], a: &[f64]| -> f64 {
        net.forward(p, &s, a, batch).iter().zip(&c).map(|(q, c)| q * c).sum()
    };
    loss(&mut net, &p, &a);
    let mut g = vec![0.0; p.len()];
    let mut da = vec![0.0; batch];
    net.backward(&p, &c, batch, Some(&mut g), Some(&mut da));
    let mut checked = 0;
    for i in 0..p.len() {
        let mut pp = p.clone();
        pp[i] += H;
        let lp = loss(&mut net, &pp, &a);
        pp[i] -= 2.0 * H;
        let lm = loss(&mut net, &pp, &a);
        close(g[i], (lp - lm) / (2.0 * H), &format!("critic dL/dθ[{i}]"));
        checked += 1;
    }
    assert_eq!(checked, 200 + 1275 + 50 + 26);
    for i in 0..batch {
        let mut aa = a.clone();
        aa[i] += H;
        let lp = loss(&mut net, &p, &aa);
        aa[i] -= 2.0 * H;
        let lm = loss(&mut net, &p, &aa);
        close(da[i], (lp - lm) / (2.0 * H), &format!("critic dL/da[{i}]"));
    }
    // gradients accumulate across calls
    let g1 = g.clone();
    loss(&mut net, &p, &a);
    net.backward(&p, &c, batch, Some(&mut g), None);
    for (x, y) in g.iter().zip(&g1) {
        assert!((x - 2.0 * y).abs() <= 1e-12 * (1.0 + y.abs()));
    }
}

#[test]
fn glorot_initialization_bounds_and_zero_bias() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let d = Dense {
        n_in: 50,
        n_out: 25,
        offset: 0,
    };
    let mut p = vec![1.0; d.n_params()];
    d.init(&mut p, &mut rng);
    let lim = (6.0f64 / 75.0).sqrt();
    assert!(p[d.weights()].iter().all(|w| w.abs() <= lim));
    assert!(p[d.biases()].iter().all(|&b| b == 0.0));
    let var = p[d.weights()].iter().map(|w| w * w).sum::<f64>() / (50.0 * 25.0);
    assert!((var - lim * lim / 3.0).abs() < 0.1 * lim * lim / 3.0, "variance {var}");
}

#[test]
fn soft_update_is_convex_combination() {
    let mut t = vec![1.0, -2.0, 3.0];
    let s = vec![3.0, 2.0, -1.0];
    soft_update(&mut t, &s, 0.25);
    assert_eq!(t, vec![1.5, -1.0, 2.0]);
    // repeated updates converge geometrically: error (1-τ)^n
    let mut t = vec![0.0];
    for _ in 0..100 {
        soft_update(&mut t, &[1.0], 1e-2);
    }
    assert!((1.0 - t[0] - 0.99f64.powi(100)).abs() < 1e-12);
    let mut t = vec![5.0];
    soft_update(&mut t, &[7.0], 1.0);
    assert_eq!(t, vec![7.0]);
}

#[test]
fn checksum_sees_every_bit() {
    let a = [1.0, 2.0, 3.0];
    let mut b = a;
    b[2] = f64::from_bits(3.0f64.to_bits() ^ 1);
    assert_ne!(checksum(&[&a]), checksum(&[&b]));
    assert_eq!(checksum(&[&a]), checksum(&[&a[..1], &a[1..]]));
}
