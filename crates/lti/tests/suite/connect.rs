//! Interconnections and minimal realizations.

use crate::common::*;
use cefas_lti::analysis;
use cefas_lti::connect::{self, minreal_ss, minreal_tf};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::{convert, LtiError, Ss, Tf, C64};

fn g_at(sys: &Ss, w: f64) -> faer::Mat<C64> {
    analysis::freq_eval(sys, w).unwrap()
}

fn close(a: &faer::Mat<C64>, b: &faer::Mat<C64>, tol: f64) -> bool {
    let mut num = 0.0f64;
    let mut den = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            num = num.max((a[(i, j)] - b[(i, j)]).norm());
            den = den.max(b[(i, j)].norm());
        }
    }
    num <= tol * den.max(1.0)
}

fn mimo(name: &str) -> Ss {
    ss(&system(name))
}

#[test]
fn series_parallel_feedback_match_frequency_algebra() {
    let g = mimo("rand_ss_4_3x2x2");
    let h = mimo("rand_ss_7_6x2x2");
    let ser = connect::series(&g, &h).unwrap();
    let par = connect::parallel(&g, &h).unwrap();
    for sign in [-1.0, 1.0] {
        let fb = connect::feedback(&g, &h, sign).unwrap();
        for w in [0.0, 0.3, 1.0, 7.0] {
            let gg = g_at(&g, w);
            let hh = g_at(&h, w);
            // y = (I - sign G H)^-1 G
            let m = faer::Mat::<C64>::from_fn(2, 2, |i, j| {
                let gh = (&gg * &hh)[(i, j)];
                C64::new(if i == j { 1.0 } else { 0.0 }, 0.0) - gh * sign
            });
            use faer::linalg::solvers::Solve;
            let expect = m.partial_piv_lu().solve(&gg);
            assert!(close(&g_at(&fb, w), &expect, 1e-10), "feedback sign {sign} at {w}");
        }
    }
    for w in [0.0, 0.3, 1.0, 7.0] {
        assert!(close(&g_at(&ser, w), &(&g_at(&h, w) * &g_at(&g, w)), 1e-12));
        assert!(close(&g_at(&par, w), &(&g_at(&h, w) + &g_at(&g, w)), 1e-12));
    }
    // D != 0 on both sides (rand_ss_5 has D, 3 outputs and 2 inputs; its "controller" is 2x3 with D).
    let g = mimo("rand_ss_5_4x2x3");
    let h = mimo("rand_ss_6_5x3x2");
    let fb = connect::feedback(&g, &h, -1.0).unwrap();
    for w in [0.0, 2.0] {
        let gg = g_at(&g, w);
        let hh = g_at(&h, w);
        let m = faer::Mat::<C64>::from_fn(3, 3, |i, j| {
            C64::new(if i == j { 1.0 } else { 0.0 }, 0.0) + (&gg * &hh)[(i, j)]
        });
        use faer::linalg::solvers::Solve;
        assert!(close(&g_at(&fb, w), &m.partial_piv_lu().solve(&gg), 1e-10));
    }
}

#[test]
fn feedback_algebraic_loop_is_an_error() {
    let d = linalg::from_rows("d", &[vec![1.0]]).unwrap();
    let g = Ss::static_gain(d.clone(), Default::default()).unwrap();
    let e = connect::feedback(&g, &g, 1.0).unwrap_err();
    assert!(matches!(e, LtiError::Singular { .. }), "{e}");
    assert!(connect::feedback(&g, &g, -1.0).is_ok());
    assert!(connect::feedback(&g, &g, 0.5).is_err());
    let two = mimo("rand_ss_4_3x2x2");
    assert!(matches!(
        connect::series(&g, &two),
        Err(LtiError::DimensionMismatch { .. })
    ));
    let disc = ss(&system("disc_lag"));
    assert!(matches!(connect::parallel(&g, &disc), Err(LtiError::Incompatible(_))));
}

#[test]
fn append_and_stack() {
    let a = ss(&system("lag1"));
    let b = ss(&system("second_order_z05"));
    let ap = connect::append(&a, &b).unwrap();
    assert_eq!((ap.n_outputs(), ap.n_inputs(), ap.n_states()), (2, 2, 3));
    let g = g_at(&ap, 0.5);
    assert!((g[(0, 0)] - g_at(&a, 0.5)[(0, 0)]).norm() < 1e-14);
    assert!((g[(1, 1)] - g_at(&b, 0.5)[(0, 0)]).norm() < 1e-14);
    assert_eq!(g[(0, 1)].norm(), 0.0);
    let st = connect::stack_outputs(&a, &b).unwrap();
    assert_eq!((st.n_outputs(), st.n_inputs()), (2, 1));
}

#[test]
fn minreal_tf_cancels_common_factors() {
    // (s + 1)(s + 2) / ((s + 1)(s + 3)(s + 4)) -> (s + 2) / ((s + 3)(s + 4))
    let num = cefas_lti::poly::mul(&[1.0, 1.0], &[1.0, 2.0]);
    let den = cefas_lti::poly::mul(&[1.0, 1.0], &cefas_lti::poly::mul(&[1.0, 3.0], &[2.0, 8.0]));
    let t = Tf::new(&num, &den).unwrap();
    let r = minreal_tf(&t, None).unwrap();
    assert_eq!(r.cancelled.len(), 1);
    assert!((r.cancelled[0].0 + C64::new(1.0, 0.0)).norm() < 1e-9);
    assert_eq!(r.tf.order(), 2);
    let back = r.tf;
    for w in [0.1, 1.0, 10.0] {
        assert!((back.freq_eval(w) - t.freq_eval(w)).norm() < 1e-10 * t.freq_eval(w).norm());
    }
    // No cancellation in the thesis' tf71.
    let tf71 = tf(&system("tf71")).unwrap();
    assert!(minreal_tf(&tf71, None).unwrap().cancelled.is_empty());
}

#[test]
fn minreal_ss_matches_the_minimal_order() {
    for s in all_systems() {
        let sys = ss(&s);
        let m = minreal_ss(&sys, None).unwrap();
        let e = s["minimal_order"].as_u64().unwrap() as usize;
        assert_eq!(m.n_states(), e, "{}: minreal order {} vs {e}", s["name"], m.n_states());
        // Same transfer function.
        if sys.is_stable().unwrap() || s["ts"].is_null() {
            for w in [0.05, 0.5, 2.0] {
                let (g0, g1) = (analysis::freq_eval(&sys, w), analysis::freq_eval(&m, w));
                if let (Ok(g0), Ok(g1)) = (g0, g1) {
                    assert!(close(&g1, &g0, 1e-7), "{}: minreal changes G({w})", s["name"]);
                }
            }
        }
    }
    for name in ["nonmin_diag", "nonmin_rot", "nonmin_mimo"] {
        let s = system(name);
        let m = minreal_ss(&ss(&s), None).unwrap();
        let d = match_roots(
            &m.poles().unwrap(),
            &f64s(&s["minimal_poles"])
                .iter()
                .map(|x| C64::new(*x, 0.0))
                .collect::<Vec<_>>(),
        );
        assert!(d < 1e-8, "{name}: minimal poles {:?}", m.poles().unwrap());
        assert!(analysis::is_minimal(&m).unwrap());
    }
}

#[test]
fn tf_feedback_matches_ss_feedback() {
    let g = tf(&system("nmp_cl")).unwrap();
    let h = tf(&system("lead")).unwrap();
    let tfb = g.feedback(&h, -1.0).unwrap();
    let sfb = connect::feedback(&convert::tf2ss(&g).unwrap(), &convert::tf2ss(&h).unwrap(), -1.0).unwrap();
    for w in [0.0, 0.2, 1.0, 5.0] {
        let a = tfb.freq_eval(w);
        let b = g_at(&sfb, w)[(0, 0)];
        assert!((a - b).norm() < 1e-10 * a.norm().max(1.0), "{a} vs {b}");
    }
    let _ = Mat::zeros(0, 0);
}
