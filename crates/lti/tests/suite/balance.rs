//! State scaling (ssbal-like) of badly scaled models.

use crate::common::*;
use cefas_lti::analysis;
use cefas_lti::balance::{apply_scaling, ssbal};
use cefas_lti::linalg;

#[test]
fn actuator_scaling_is_powers_of_two_and_improves_conditioning() {
    let sys = ss(&system("actuator7"));
    let r = ssbal(&sys).unwrap();
    for t in &r.scaling {
        let l = t.log2();
        assert!((l - l.round()).abs() == 0.0, "scale {t} is not a power of two");
    }
    assert!(r.norm_after < r.norm_before, "{} -> {}", r.norm_before, r.norm_after);
    assert!(r.cond_after < r.cond_before, "{} -> {}", r.cond_before, r.cond_after);
    // The spread of the scaled model is far smaller than 1e-5..1e7 = 12 decades.
    let spread = |m: &linalg::Mat| {
        let mut lo = f64::INFINITY;
        let mut hi = 0.0f64;
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                let v = m[(i, j)].abs();
                if v > 0.0 {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        hi / lo
    };
    assert!(spread(r.sys.a()) < spread(sys.a()));
    // Same transfer function and poles.
    for w in [0.0, 1.0, 100.0, 2000.0] {
        if w == 0.0 {
            continue;
        }
        let (a, b) = (
            analysis::freq_eval(&sys, w).unwrap(),
            analysis::freq_eval(&r.sys, w).unwrap(),
        );
        assert!((a[(0, 0)] - b[(0, 0)]).norm() < 1e-10 * a[(0, 0)].norm());
    }
    let d = match_roots(&r.sys.poles().unwrap(), &cplx(&system("actuator7")["poles"]));
    assert!(d < 1e-7, "{d:e}");
}

#[test]
fn scaling_is_exact_and_validated() {
    let sys = ss(&system("rand_ss_4_3x2x2"));
    let t = vec![2.0, 0.5, 4.0];
    let s = apply_scaling(&sys, &t).unwrap();
    // A pure power-of-two scaling is exact in floating point and invertible.
    let back = apply_scaling(&s, &[0.5, 2.0, 0.25]).unwrap();
    assert_eq!(back.a(), sys.a());
    assert!(apply_scaling(&sys, &[1.0, 0.0, 1.0]).is_err());
    assert!(apply_scaling(&sys, &[1.0]).is_err());
    // A well scaled model is (nearly) left alone.
    let r = ssbal(&ss(&system("rand_ss_0_3x1x1"))).unwrap();
    assert!(r.norm_after <= r.norm_before * (1.0 + 1e-12));
}
