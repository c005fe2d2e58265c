//! Property tests: ss -> tf -> ss keeps poles and frequency response; feedback algebra; series associativity.

use cefas_lti::analysis;
use cefas_lti::connect;
use cefas_lti::convert;
use cefas_lti::linalg::Mat;
use cefas_lti::{Ss, C64};
use proptest::prelude::*;

/// A random stable SISO model: `A = Q diag-ish Q^T` built from a stable block-triangular core.
fn stable_ss(n: usize, vals: &[f64]) -> Ss {
    // Core: upper triangular with diagonal in [-3, -0.2] and small couplings; 2x2 blocks give complex pairs.
    let mut a = Mat::zeros(n, n);
    let mut k = 0;
    let mut next = || {
        let v = vals[k % vals.len()];
        k += 1;
        v
    };
    for i in 0..n {
        a[(i, i)] = -0.2 - 2.8 * next().abs().fract();
        for j in (i + 1)..n {
            a[(i, j)] = next() * 0.5;
        }
    }
    if n >= 2 {
        // One oscillatory pair.
        let w = 0.5 + next().abs().fract() * 3.0;
        a[(1, 0)] = -w;
        a[(0, 1)] = w;
        a[(1, 1)] = a[(0, 0)];
    }
    let b = Mat::from_fn(n, 1, |_, _| next());
    let c = Mat::from_fn(1, n, |_, _| next());
    let d = Mat::from_fn(1, 1, |_, _| if next() > 0.5 { next() } else { 0.0 });
    Ss::new(a, b, c, d).unwrap()
}

fn g(sys: &Ss, w: f64) -> C64 {
    analysis::freq_eval(sys, w).unwrap()[(0, 0)]
}

fn sorted(mut p: Vec<C64>) -> Vec<C64> {
    p.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    p
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn ss_tf_ss_keeps_poles_and_response(n in 1usize..6, vals in prop::collection::vec(-1.5f64..1.5, 40)) {
        let sys = stable_ss(n, &vals);
        let tf = convert::ss2tf(&sys).unwrap();
        let back = convert::tf2ss(&tf).unwrap();
        let p0 = sorted(sys.poles().unwrap());
        let p1 = sorted(back.poles().unwrap());
        prop_assert_eq!(p0.len(), p1.len());
        for (x, y) in p0.iter().zip(p1.iter()) {
            prop_assert!((x - y).norm() < 1e-6 * x.norm().max(1.0), "poles {:?} vs {:?}", p0, p1);
        }
        for w in [0.0, 0.3, 1.0, 4.0, 30.0] {
            let (a, b) = (g(&sys, w), g(&back, w));
            prop_assert!((a - b).norm() < 1e-8 * a.norm().max(1e-3), "G({}) {} vs {}", w, a, b);
        }
    }

    #[test]
    fn feedback_is_g_over_one_plus_gh(n in 1usize..5, m in 1usize..4,
                                      v1 in prop::collection::vec(-1.5f64..1.5, 30),
                                      v2 in prop::collection::vec(-1.5f64..1.5, 30)) {
        let gs = stable_ss(n, &v1);
        let hs = stable_ss(m, &v2);
        let one = C64::new(1.0, 0.0);
        for sign in [-1.0, 1.0] {
            let Ok(fb) = connect::feedback(&gs, &hs, sign) else { continue };
            for w in [0.0, 0.5, 2.0, 9.0] {
                let (gg, hh) = (g(&gs, w), g(&hs, w));
                let den = one - gg * hh * sign;
                if den.norm() < 1e-6 {
                    continue;
                }
                let e = gg / den;
                let Ok(x) = analysis::freq_eval(&fb, w) else { continue };
                prop_assert!((x[(0, 0)] - e).norm() < 1e-8 * e.norm().max(1.0), "sign {} w {}: {} vs {}", sign, w, x[(0, 0)], e);
            }
        }
    }

    #[test]
    fn series_is_associative(v1 in prop::collection::vec(-1.5f64..1.5, 30),
                             v2 in prop::collection::vec(-1.5f64..1.5, 30),
                             v3 in prop::collection::vec(-1.5f64..1.5, 30)) {
        let (a, b, c) = (stable_ss(2, &v1), stable_ss(3, &v2), stable_ss(1, &v3));
        let left = connect::series(&connect::series(&a, &b).unwrap(), &c).unwrap();
        let right = connect::series(&a, &connect::series(&b, &c).unwrap()).unwrap();
        for w in [0.0, 0.7, 3.0] {
            let (x, y) = (g(&left, w), g(&right, w));
            prop_assert!((x - y).norm() < 1e-10 * x.norm().max(1.0));
            let e = g(&a, w) * g(&b, w) * g(&c, w);
            prop_assert!((x - e).norm() < 1e-10 * e.norm().max(1.0));
        }
        // Parallel with the negation is zero.
        let z = connect::parallel(&a, &a.neg()).unwrap();
        prop_assert!(g(&z, 1.3).norm() < 1e-12);
        // minreal of a parallel connection with itself halves nothing but keeps the response.
        let m = connect::minreal_ss(&connect::parallel(&a, &a).unwrap(), None).unwrap();
        prop_assert!(m.n_states() <= 2);
        prop_assert!((g(&m, 0.9) - g(&a, 0.9) * 2.0).norm() < 1e-8 * g(&a, 0.9).norm().max(1.0));
    }
}
