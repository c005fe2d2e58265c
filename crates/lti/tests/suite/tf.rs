//! Transfer functions: construction, validation, evaluation, interconnection, DC gain.

use cefas_lti::{Domain, LtiError, Tf, C64};

#[test]
fn construction_validates_and_trims() {
    let t = Tf::new(&[0.0, 0.0, 2.0, 4.0], &[0.0, 1.0, 3.0, 2.0]).unwrap();
    assert_eq!(t.num(), &[2.0, 4.0]);
    assert_eq!(t.den(), &[1.0, 3.0, 2.0]);
    assert_eq!(t.order(), 2);
    assert!(t.is_strictly_proper());
    assert!(matches!(Tf::new(&[1.0], &[0.0, 0.0]), Err(LtiError::Invalid { .. })));
    assert!(matches!(Tf::new(&[f64::NAN], &[1.0]), Err(LtiError::NonFinite { .. })));
    assert!(Tf::new(&[], &[1.0]).is_err());
    assert!(Tf::discrete(&[1.0], &[1.0, -0.5], 0.0).is_err());
    let improper = Tf::new(&[1.0, 0.0, 1.0], &[1.0, 1.0]).unwrap();
    assert!(!improper.is_proper());
}

#[test]
fn evaluation_dc_gain_and_stability() {
    let t = Tf::new(&[4.0], &[1.0, 2.0, 4.0]).unwrap();
    assert!((t.dc_gain() - 1.0).abs() < 1e-15);
    let g = t.freq_eval(2.0);
    // 4 / (4 j - 4 + 4 j... ) = 4 / (-4 + 4 + 4j) at s = 2j: s^2 + 2 s + 4 = -4 + 4j + 4 = 4j.
    assert!((g - C64::new(0.0, -1.0)).norm() < 1e-15);
    assert!(t.is_stable().unwrap());
    let integ = Tf::new(&[1.0], &[1.0, 2.0, 0.0]).unwrap();
    assert!(integ.dc_gain().is_infinite());
    assert!(!integ.is_stable().unwrap());
    let d = Tf::discrete(&[0.1813], &[1.0, -0.8187], 0.1).unwrap();
    assert!((d.dc_gain() - 0.1813 / 0.1813).abs() < 1e-12);
    assert_eq!(d.domain(), Domain::Discrete { ts: 0.1 });
    let z = d.freq_eval(1.0);
    let e = C64::from_polar(1.0, 0.1);
    assert!((z - C64::new(0.1813, 0.0) / (e - C64::new(0.8187, 0.0))).norm() < 1e-14);
}

#[test]
fn interconnections() {
    let g = Tf::new(&[1.0], &[1.0, 1.0]).unwrap();
    let h = Tf::new(&[2.0], &[1.0, 3.0]).unwrap();
    let s = C64::new(0.2, 1.3);
    let ser = g.series(&h).unwrap();
    assert!((ser.eval(s) - g.eval(s) * h.eval(s)).norm() < 1e-14);
    let par = g.parallel(&h).unwrap();
    assert!((par.eval(s) - (g.eval(s) + h.eval(s))).norm() < 1e-14);
    for sign in [-1.0, 1.0] {
        let fb = g.feedback(&h, sign).unwrap();
        let e = g.eval(s) / (C64::new(1.0, 0.0) - g.eval(s) * h.eval(s) * sign);
        assert!((fb.eval(s) - e).norm() < 1e-14);
    }
    assert!(g.feedback(&h, 0.0).is_err());
    let one = Tf::gain(1.0).unwrap();
    assert!(one.feedback(&one, 1.0).is_err(), "1/(1-1) is an algebraic loop");
    let dz = Tf::discrete(&[1.0], &[1.0, 0.5], 0.1).unwrap();
    assert!(matches!(g.series(&dz), Err(LtiError::Incompatible(_))));
    assert!((g.neg().eval(s) + g.eval(s)).norm() < 1e-15);
    assert!((g.scaled(3.0).eval(s) - g.eval(s) * 3.0).norm() < 1e-15);
    let n = Tf::new(&[2.0, 2.0], &[2.0, 4.0]).unwrap().normalized();
    assert_eq!(n.den()[0], 1.0);
}

#[test]
fn display_and_serde() {
    let t = Tf::new(&[7670.0, -1187.0], &[1.0, 0.12, 0.15]).unwrap();
    let s = t.to_string();
    assert!(s.contains("7670 s - 1187"), "{s}");
    let j = serde_json::to_string(&t).unwrap();
    let back: Tf = serde_json::from_str(&j).unwrap();
    assert_eq!(back, t);
    assert!(serde_json::from_str::<Tf>(r#"{"num": [1], "den": [0]}"#).is_err());
}
