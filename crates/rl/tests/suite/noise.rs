//! Ornstein-Uhlenbeck noise: stationary mean, variance σ²Tₛ/(1-(1-θTₛ)²) and lag-one autocorrelation 1-θTₛ;
//! Gaussian noise clipping.

use cefas_rl::noise::{GaussianNoise, OuNoise, OuParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn ou_stationary_statistics_match_the_recursion() {
    let p = OuParams::default();
    assert_eq!((p.mean_attraction, p.std_dev, p.sample_time), (0.15, 0.3, 0.1));
    let mut n = OuNoise::new(p, 1).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..5000 {
        n.sample(&mut rng);
    }
    let m = 400_000;
    let xs: Vec<f64> = (0..m).map(|_| n.sample(&mut rng)[0]).collect();
    let mean = xs.iter().sum::<f64>() / m as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / m as f64;
    let cov1 = xs.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum::<f64>() / (m - 1) as f64;
    let v_theory = p.stationary_variance();
    assert!((v_theory - 0.3f64.powi(2) * 0.1 / (1.0 - 0.985f64.powi(2))).abs() < 1e-15);
    // strongly correlated samples: effective sample size ≈ m (1-ρ)/(1+ρ) ≈ 3000; 4 standard errors
    let se_mean = (v_theory / (m as f64 * 0.015 / 1.985)).sqrt();
    assert!(mean.abs() < 4.0 * se_mean, "mean {mean} (se {se_mean})");
    assert!((var / v_theory - 1.0).abs() < 0.08, "variance {var} vs {v_theory}");
    assert!(
        (cov1 / var - 0.985).abs() < 2e-3,
        "lag-1 autocorrelation {}",
        cov1 / var
    );
}

#[test]
fn ou_decay_and_reset() {
    let p = OuParams {
        std_dev_decay: 0.5,
        std_dev_min: 0.01,
        ..OuParams::default()
    };
    let mut n = OuNoise::new(p, 2).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..20 {
        n.sample(&mut rng);
    }
    assert_eq!(n.std_dev, 0.01);
    n.reset();
    assert_eq!(n.x, vec![0.0, 0.0]);
    assert!(OuNoise::new(
        OuParams {
            std_dev: -1.0,
            ..OuParams::default()
        },
        1
    )
    .is_err());
}

#[test]
fn gaussian_noise_std_and_clip() {
    let g = GaussianNoise {
        std_dev: 0.2,
        clip: 0.5,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let xs: Vec<f64> = (0..200_000).map(|_| g.sample(&mut rng)).collect();
    assert!(xs.iter().all(|x| x.abs() <= 0.5));
    let var = xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64;
    // clipping at 2.5σ removes 1.2 % of the mass; the variance drops by ~5 %
    assert!((var.sqrt() - 0.2).abs() < 0.012, "std {}", var.sqrt());
}
