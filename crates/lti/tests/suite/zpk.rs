//! Zero-pole-gain models.

use cefas_lti::convert;
use cefas_lti::{LtiError, Zpk, C64};

#[test]
fn validates_conjugate_pairs_and_gain() {
    let p = [C64::new(-1.0, 2.0), C64::new(-1.0, -2.0)];
    assert!(Zpk::new(&[], &p, 3.0).is_ok());
    assert!(matches!(Zpk::new(&[], &p[..1], 3.0), Err(LtiError::Invalid { .. })));
    assert!(Zpk::new(&[], &p, f64::NAN).is_err());
    assert!(Zpk::new(&[C64::new(f64::INFINITY, 0.0)], &p, 1.0).is_err());
}

#[test]
fn evaluation_and_conversion() {
    let z = Zpk::new(
        &[C64::new(-3.0, 0.0)],
        &[C64::new(-1.0, 2.0), C64::new(-1.0, -2.0)],
        2.0,
    )
    .unwrap();
    let s = C64::new(0.5, 0.25);
    let e = (s + C64::new(3.0, 0.0)) * 2.0 / ((s - C64::new(-1.0, 2.0)) * (s - C64::new(-1.0, -2.0)));
    assert!((z.eval(s) - e).norm() < 1e-14);
    let t = convert::zpk2tf(&z).unwrap();
    assert_eq!(t.num(), &[2.0, 6.0]);
    assert_eq!(t.den(), &[1.0, 2.0, 5.0]);
    let back = convert::tf2zpk(&t).unwrap();
    assert_eq!(back.gain(), 2.0);
    let ss = convert::zpk2ss(&z).unwrap();
    assert_eq!(ss.n_states(), 2);
    let j = serde_json::to_string(&z).unwrap();
    assert_eq!(serde_json::from_str::<Zpk>(&j).unwrap(), z);
}
