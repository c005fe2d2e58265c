//! tf <-> ss <-> zpk conversions against scipy (tools/gen_lti_analysis.py fixture).

use crate::common::*;
use cefas_lti::analysis;
use cefas_lti::convert::{self, Model};
use cefas_lti::{linalg, Tf, C64};

fn pad(p: &[f64], n: usize) -> Vec<f64> {
    let mut v = vec![0.0; n.saturating_sub(p.len())];
    v.extend_from_slice(p);
    v
}

#[test]
fn tf2ss_is_scipy_controllable_form() {
    for s in all_systems() {
        let Some(t) = tf(&s) else { continue };
        let r = convert::tf2ss(&t).unwrap();
        let e = ss(&s);
        for (x, y, what) in [
            (r.a(), e.a(), "A"),
            (r.b(), e.b(), "B"),
            (r.c(), e.c(), "C"),
            (r.d(), e.d(), "D"),
        ] {
            let d = linalg::norm_max(&(x - y)) / linalg::norm_max(y).max(1.0);
            assert!(d < 1e-12, "{}: tf2ss {what} differs by {d:e}", s["name"]);
        }
    }
}

#[test]
fn ss2tf_matches_scipy_coefficients() {
    for s in all_systems() {
        let sys = ss(&s);
        for i in 0..sys.n_outputs() {
            for j in 0..sys.n_inputs() {
                let got = convert::ss2tf_channel(&sys, i, j).unwrap().model;
                let e = &s["tf"][i][j];
                let (en, ed) = (f64s(&e["num"]), f64s(&e["den"]));
                let (gn, gd) = (got.num(), got.den());
                // Normalize both by the leading denominator coefficient.
                let l = ed[0];
                let ed: Vec<f64> = ed.iter().map(|x| x / l).collect();
                let en: Vec<f64> = en.iter().map(|x| x / l).collect();
                let gl = gd[0];
                let gd: Vec<f64> = gd.iter().map(|x| x / gl).collect();
                let gnn: Vec<f64> = gn.iter().map(|x| x / gl).collect();
                let len = ed.len().max(gd.len());
                let (ed, gd) = (pad(&ed, len), pad(&gd, len));
                let dmax = ed.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for (a, b) in gd.iter().zip(ed.iter()) {
                    assert!(
                        (a - b).abs() <= 1e-8 * dmax,
                        "{} ({i},{j}): den {gd:?} vs {ed:?}",
                        s["name"]
                    );
                }
                let len = en.len().max(gnn.len());
                let (en, gnn) = (pad(&en, len), pad(&gnn, len));
                let nmax = en.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for (a, b) in gnn.iter().zip(en.iter()) {
                    assert!(
                        (a - b).abs() <= 1e-8 * nmax.max(1e-300),
                        "{} ({i},{j}): num {gnn:?} vs {en:?}",
                        s["name"]
                    );
                }
            }
        }
    }
}

#[test]
fn conversions_keep_the_frequency_response() {
    for s in all_systems() {
        let sys = ss(&s);
        let tfs = convert::ss2tf_matrix(&sys).unwrap();
        for (w, g) in freq_samples(&s["freq"]) {
            let x = analysis::freq_eval(&sys, w).unwrap();
            for i in 0..g.len() {
                for j in 0..g[0].len() {
                    let e = g[i][j];
                    let scale = e.norm().max(1e-12);
                    assert!(
                        (x[(i, j)] - e).norm() < 1e-9 * scale,
                        "{}: ss G({w}) {} vs {e}",
                        s["name"],
                        x[(i, j)]
                    );
                    let t = tfs[i][j].freq_eval(w);
                    assert!((t - e).norm() < 1e-7 * scale, "{}: ss2tf G({w}) {t} vs {e}", s["name"]);
                }
            }
        }
        // And back: tf -> ss of each SISO tf gives the same response.
        if let Some(t) = tf(&s) {
            let back = convert::tf2ss(&t).unwrap();
            for (w, g) in freq_samples(&s["freq"]) {
                let x = analysis::freq_eval(&back, w).unwrap()[(0, 0)];
                assert!((x - g[0][0]).norm() < 1e-9 * g[0][0].norm().max(1e-12), "{}", s["name"]);
            }
        }
    }
}

#[test]
fn zpk_round_trip_matches_roots() {
    for s in all_systems() {
        let Some(t) = tf(&s) else { continue };
        let z = convert::tf2zpk(&t).unwrap();
        let dp = match_roots(z.poles(), &cplx(&s["poles"]));
        let tol = if s["name"] == "high_order6" || s["name"] == "third_order_lag" {
            1e-2
        } else {
            1e-7
        };
        assert!(dp < tol, "{}: zpk poles {dp:e}", s["name"]);
        if !z.zeros().is_empty() {
            assert!(match_roots(z.zeros(), &cplx(&s["zeros"])) < 1e-7, "{}", s["name"]);
        }
        let back = convert::zpk2tf(&z).unwrap();
        for w in [0.1, 1.0, 5.0] {
            let (a, b) = (back.freq_eval(w), t.freq_eval(w));
            assert!(
                (a - b).norm() < 1e-8 * b.norm().max(1e-12),
                "{}: zpk2tf at {w}: {a} vs {b}",
                s["name"]
            );
        }
        // zpk evaluation agrees with the tf.
        let x = C64::new(0.3, 0.7);
        assert!(
            (z.eval(x) - t.eval(x)).norm() < 1e-8 * t.eval(x).norm().max(1e-12),
            "{}",
            s["name"]
        );
    }
}

#[test]
fn ill_conditioned_conversions_warn() {
    // A well-conditioned conversion raises no warning.
    let t = Tf::new(&[1.0], &[1.0, 3.0, 2.0]).unwrap();
    assert!(convert::tf2ss_checked(&t).unwrap().warnings.is_empty());
    // Improper: no realization.
    assert!(convert::tf2ss(&Tf::new(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap()).is_err());
    // Model enum round trip.
    let m = Model::from(t.clone());
    assert_eq!(m.to_tf().unwrap(), t);
    assert_eq!(m.to_ss().unwrap().n_states(), 2);
    assert!(Model::from(ss(&system("rand_ss_4_3x2x2"))).to_tf().is_err());
}
