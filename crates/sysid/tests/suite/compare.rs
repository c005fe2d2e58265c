//! Fit figures (MATLAB definitions, checked by hand), compare with estimated initial state, residual tests,
//! cross-validation.

use crate::common::{fixture, vecf};
use cefas_lti::Tf;
use cefas_sysid::compare::{compare_tf, cross_validate, residuals, simulate_tf};
use cefas_sysid::fit::{fit_percent, metrics};
use cefas_sysid::tfest::InitialCondition;
use cefas_sysid::IdData;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

#[test]
fn metrics_by_hand() {
    let y = [1.0, 2.0, 3.0, 4.0];
    let h = [1.0, 2.0, 3.0, 3.0];
    // ||e|| = 1, ||y - mean|| = sqrt(5)
    assert!((fit_percent(&[&y], &[&h]) - 100.0 * (1.0 - 1.0 / 5f64.sqrt())).abs() < 1e-12);
    let m = metrics(&[&y], &[&h], 1);
    assert!((m.mse - 0.25).abs() < 1e-15);
    assert!((m.fpe - 0.25 * (1.0 + 0.25) / (1.0 - 0.25)).abs() < 1e-15);
    let base = 4.0 * 0.25f64.ln() + 4.0 * ((2.0 * std::f64::consts::PI).ln() + 1.0);
    assert!((m.aic - (base + 2.0)).abs() < 1e-12);
    assert!((m.bic - (base + 4f64.ln())).abs() < 1e-12);
    assert!((m.naic - (0.25f64.ln() + 0.5)).abs() < 1e-12);
    assert_eq!(fit_percent(&[&y], &[&y]), 100.0);
}

#[test]
fn simulation_matches_scipy_and_initial_state_is_estimated() {
    let f = fixture("roundtrip.json");
    let c = &f["so2"];
    let (u, y, ts) = (vecf(&c["u"]), vecf(&c["y"]), c["ts"].as_f64().unwrap());
    let tf = Tf::new(&vecf(&c["num"]), &vecf(&c["den"])).unwrap();
    let sim = simulate_tf(&tf, 0, &u, ts, None).unwrap();
    for (a, b) in sim.iter().zip(&y) {
        assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{a} vs scipy {b}");
    }
    // a segment starting mid-way: zero initial state is wrong, the estimated one is right
    let d = IdData::siso(y[300..].to_vec(), u[300..].to_vec(), ts).unwrap();
    let zero = compare_tf(&tf, 0, &d, InitialCondition::Zero, 4).unwrap();
    let est = compare_tf(&tf, 0, &d, InitialCondition::Estimate, 4).unwrap();
    println!(
        "fit from zero state {:.3} %, estimated state {:.6} %",
        zero.metrics.fit, est.metrics.fit
    );
    assert!(est.metrics.fit > 99.99);
    assert!(zero.metrics.fit < est.metrics.fit);
    // a discrete model with delay: one sample of delay shifts the output
    let dz = Tf::discrete(&[0.0, 0.5], &[1.0, -0.5], 1.0).unwrap();
    let s = simulate_tf(&dz, 1, &[1.0, 0.0, 0.0, 0.0], 1.0, None).unwrap();
    assert_eq!(s, vec![0.0, 0.0, 0.5, 0.25]);
    // cross-validation table
    let t = cross_validate(&[(&tf, 0)], &[&d, &d], InitialCondition::Estimate).unwrap();
    assert_eq!(t.len(), 1);
    assert!(t[0].iter().all(|f| *f > 99.99));
}

#[test]
fn residual_tests() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let n = 2000;
    let u: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
    let e: Vec<f64> = (0..n).map(|_| StandardNormal.sample(&mut rng)).collect();
    let r = residuals(&e, &u, 20).unwrap();
    assert!((r.auto[0] - 1.0).abs() < 1e-12);
    assert!((r.auto_bound - 2.5758293 / (n as f64).sqrt()).abs() < 1e-6);
    assert!(r.white && r.independent, "white noise passes: {:?}", r.auto);
    // coloured residuals, correlated with the input: both tests fail
    let col: Vec<f64> = (0..n)
        .map(|k| e[k] + if k > 0 { 0.8 * e[k - 1] + 0.5 * u[k - 1] } else { 0.0 })
        .collect();
    let r = residuals(&col, &u, 20).unwrap();
    assert!(!r.white && !r.independent);
    assert_eq!(r.cross.len(), 41);
    assert!(residuals(&e[..10], &u[..10], 20).is_err());
}
