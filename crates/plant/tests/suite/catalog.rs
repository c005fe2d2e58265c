//! The identified models: as printed, scaled Pa -> MPa, and what they really are.

use cefas_lti::Plant;
use cefas_plant::catalog::{self, PA_TO_MPA};

#[test]
fn four_named_models_as_printed() {
    assert_eq!(catalog::names(), vec!["tf051", "tf71", "tf21_sys", "tf71_LA"]);
    let m = catalog::get("tf21_sys").unwrap();
    let tf = m.tf_pa().unwrap();
    assert_eq!(tf.num(), &[7.5e6, 4.6e6]);
    assert_eq!(tf.den(), &[1.0, 0.75, 7.4e-8]);
    let mpa = m.tf().unwrap();
    assert!((mpa.num()[0] - 7.5e6 * PA_TO_MPA).abs() < 1e-12);
    assert!(catalog::get("tf99").is_err());
    assert!(catalog::get("tf99").unwrap_err().to_string().contains("tf051"));
}

#[test]
fn printed_coefficients_are_not_all_stable() {
    let tf051 = catalog::get("tf051").unwrap().tf_pa().unwrap();
    let rhp: Vec<_> = tf051.poles().unwrap().into_iter().filter(|p| p.re > 0.0).collect();
    assert_eq!(rhp.len(), 2, "tf051 has an unstable pair as printed");
    assert!(
        (rhp[0].re - 6.5e-6).abs() < 1e-6 && (rhp[0].im.abs() - 0.0754).abs() < 1e-3,
        "{rhp:?}"
    );
    assert!(!catalog::get("tf71_LA").unwrap().tf_pa().unwrap().is_stable().unwrap());
    assert!(catalog::get("tf71").unwrap().tf_pa().unwrap().is_stable().unwrap());
    assert!(catalog::get("tf21_sys").unwrap().tf_pa().unwrap().is_stable().unwrap());
    for name in ["tf051", "tf71"] {
        let z = catalog::get(name).unwrap().tf_pa().unwrap().zeros().unwrap();
        assert!(z[0].re > 0.0, "{name}: non-minimum phase zero {z:?}");
    }
}

#[test]
fn plants_step_like_their_transfer_functions() {
    // tf21_sys in MPa: after 2 s of 1 V the zoh plant agrees with the convolution of its tf (a lag + integrator).
    let m = catalog::get("tf21_sys").unwrap();
    let mut p = m.plant().unwrap();
    let mut y = [0.0];
    for _ in 0..20 {
        p.step(&[1.0], 0.1).unwrap();
    }
    p.output(&mut y);
    // Partial fractions of (7.5 s + 4.6)/(s^2 + 0.75 s + 7.4e-8) (MPa): poles ~0 and -0.75.
    let tf = m.tf().unwrap();
    let poles = tf.poles().unwrap();
    let (p1, p2) = (poles[0].re, poles[1].re);
    let n = |s: f64| 7.5 * s + 4.6;
    let r1 = n(p1) / (p1 - p2);
    let r2 = n(p2) / (p2 - p1);
    let t = 2.0;
    let expect = r1 * ((p1 * t).exp() - 1.0) / p1 + r2 * ((p2 * t).exp() - 1.0) / p2;
    assert!((y[0] - expect).abs() < 1e-6 * expect.abs(), "{} vs {expect}", y[0]);
}
