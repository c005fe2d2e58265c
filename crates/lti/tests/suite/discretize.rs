//! Matrix exponential, c2d (zoh, foh, tustin with and without prewarp, impulse) and d2c, against
//! scipy.signal.cont2discrete, python-control sample_system and scipy.linalg.logm
//! (fixtures from tools/gen_lti_response.py).

use cefas_lti::discretize::{c2d, c2d_tf, c2d_zoh, d2c, d2c_tf, expm, logm, C2dMethod};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::{Ss, Tf};
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/response_discretize.json"
    ))
    .expect("fixture");
    serde_json::from_str(&s).expect("json")
}

fn mat(v: &Value) -> Mat {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("rows");
    let r = rows.len();
    let c = rows.first().map_or(0, |x| x.len());
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

fn vecf(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("vector")
}

/// Max entry difference relative to the largest entry of the reference (or 1).
fn rel_err(a: &Mat, b: &Mat) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let scale = linalg::norm_max(b).max(1e-300);
    let mut e = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            e = e.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    e / scale
}

#[test]
fn expm_of_rotation_and_diagonal() {
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-1.0, 0.0]][i][j]);
    let e = expm(&a).unwrap();
    assert!((e[(0, 0)] - 1f64.cos()).abs() < 1e-14);
    assert!((e[(0, 1)] - 1f64.sin()).abs() < 1e-14);
    let d = linalg::diag(&[-50.0, 3.0]);
    let e = expm(&d).unwrap();
    assert!((e[(0, 0)] / (-50f64).exp() - 1.0).abs() < 1e-12);
    assert!((e[(1, 1)] / 3f64.exp() - 1.0).abs() < 1e-13);
}

#[test]
fn zoh_of_first_order_lag() {
    let sys = Ss::from_rows(&[vec![-2.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let d = c2d_zoh(&sys, 0.1).unwrap();
    assert!((d.a()[(0, 0)] - (-0.2f64).exp()).abs() < 1e-15);
    assert!((d.b()[(0, 0)] - (1.0 - (-0.2f64).exp()) / 2.0).abs() < 1e-15);
}

#[test]
fn c2d_all_methods_match_scipy_and_python_control() {
    let fx = fixture();
    let mut worst = 0.0f64;
    let mut count = 0;
    for case in fx["cases"]["ss"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let sys = Ss::new(mat(&case["a"]), mat(&case["b"]), mat(&case["c"]), mat(&case["d"])).unwrap();
        let ts = case["ts"].as_f64().unwrap();
        for (meth, r) in case["methods"].as_object().unwrap() {
            let method = match meth.as_str() {
                "zoh" => C2dMethod::Zoh,
                "foh" => C2dMethod::Foh,
                "bilinear" => C2dMethod::Tustin { prewarp: None },
                "impulse" => C2dMethod::Impulse,
                "tustin_prewarp" => C2dMethod::Tustin {
                    prewarp: Some(r["w"].as_f64().unwrap()),
                },
                other => panic!("unknown method {other}"),
            };
            let d = c2d(&sys, ts, method).unwrap();
            assert_eq!(d.ts(), Some(ts));
            for (got, key) in [(d.a(), "a"), (d.b(), "b"), (d.c(), "c"), (d.d(), "d")] {
                let reference = mat(&r[key]);
                let mut e = rel_err(got, &reference);
                if key == "d" {
                    // Dd = D + C G: measured against the size of the terms forming it, ||C|| ||Bd|| (for the
                    // actuator Dd ~ 1e-17 while Bd ~ 3e-2).
                    let term = linalg::norm_max(&mat(&r["c"])) * linalg::norm_max(&mat(&r["b"]));
                    e *= linalg::norm_max(&reference).max(1e-300) / linalg::norm_max(&reference).max(term);
                }
                worst = worst.max(e);
                assert!(e < 1e-10, "{name} {meth} {key}: relative error {e:.2e}");
            }
            count += 1;
        }
    }
    assert!(count >= 40, "only {count} cases");
    eprintln!("c2d: {count} cases, worst relative error {worst:.2e}");
}

fn normalize(p: &[f64], lead: f64) -> Vec<f64> {
    p.iter().map(|x| x / lead).collect()
}

#[test]
fn c2d_of_transfer_functions_matches_sample_system() {
    let fx = fixture();
    for case in fx["cases"]["tf"].as_array().unwrap() {
        let g = Tf::new(&vecf(&case["num_c"]), &vecf(&case["den_c"])).unwrap();
        let method = C2dMethod::parse(case["method"].as_str().unwrap()).unwrap();
        let gd = c2d_tf(&g, case["ts"].as_f64().unwrap(), method).unwrap();
        let den = normalize(gd.den(), gd.den()[0]);
        let num = normalize(gd.num(), gd.den()[0]);
        let (rnum, rden) = (vecf(&case["num"]), vecf(&case["den"]));
        // Compare with equal lengths (pad our numerator with leading zeros).
        let pad = |v: &[f64], n: usize| {
            let mut out = vec![0.0; n.saturating_sub(v.len())];
            out.extend_from_slice(v);
            out
        };
        let n = rnum.len().max(num.len());
        let (num, rnum) = (pad(&num, n), pad(&rnum, n));
        let scale = rnum.iter().chain(rden.iter()).fold(1.0f64, |m, x| m.max(x.abs()));
        for (a, b) in num.iter().zip(&rnum).chain(den.iter().zip(&rden)) {
            assert!(
                (a - b).abs() <= 1e-10 * scale,
                "{} {}: {num:?}/{den:?} vs {rnum:?}/{rden:?}",
                case["name"],
                case["method"]
            );
        }
    }
}

#[test]
fn d2c_inverts_zoh_and_matches_scipy_logm() {
    let fx = fixture();
    let mut worst = 0.0f64;
    for case in fx["cases"]["ss"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let z = &case["methods"]["zoh"];
        let ts = case["ts"].as_f64().unwrap();
        let sd = Ss::discrete(mat(&z["a"]), mat(&z["b"]), mat(&z["c"]), mat(&z["d"]), ts).unwrap();
        let sc = match d2c(&sd) {
            Ok(s) => s,
            Err(e) => panic!("{name}: {e}"),
        };
        let ea = rel_err(sc.a(), &mat(&case["d2c"]["a"]));
        let eb = rel_err(sc.b(), &mat(&case["d2c"]["b"]));
        // Against the original continuous model too.
        let ea0 = rel_err(sc.a(), &mat(&case["a"]));
        worst = worst.max(ea).max(eb);
        assert!(
            ea < 1e-8 && eb < 1e-8 && ea0 < 1e-8,
            "{name}: d2c errors A {ea:.2e} B {eb:.2e} (vs original {ea0:.2e})"
        );
    }
    eprintln!("d2c: worst relative error vs scipy logm {worst:.2e}");
}

#[test]
fn d2c_rejects_negative_real_eigenvalues() {
    let sd = Ss::discrete(
        linalg::diag(&[-0.5, 0.3]),
        Mat::from_fn(2, 1, |_, _| 1.0),
        Mat::from_fn(1, 2, |_, _| 1.0),
        Mat::zeros(1, 1),
        0.1,
    )
    .unwrap();
    let e = d2c(&sd).unwrap_err().to_string();
    assert!(e.contains("negative real axis"), "{e}");
    assert!(logm(&linalg::diag(&[0.0, 1.0])).is_err());
}

#[test]
fn logm_of_rotation_and_expm_roundtrip() {
    let th: f64 = 0.7;
    let r = Mat::from_fn(2, 2, |i, j| [[th.cos(), -th.sin()], [th.sin(), th.cos()]][i][j]);
    let l = logm(&r).unwrap();
    assert!((l[(0, 1)] + th).abs() < 1e-14 && (l[(1, 0)] - th).abs() < 1e-14 && l[(0, 0)].abs() < 1e-14);
    let a = Mat::from_fn(3, 3, |i, j| {
        [[-1.0, 2.0, 0.1], [0.0, -3.0, 1.0], [0.5, 0.0, -0.2]][i][j]
    });
    let back = logm(&expm(&a).unwrap()).unwrap();
    assert!(rel_err(&back, &a) < 1e-12);
}

#[test]
fn c2d_errors_name_the_problem() {
    let sys = Ss::from_rows(&[vec![-2.0]], &[vec![1.0]], &[vec![1.0]], &[vec![1.0]]).unwrap();
    assert!(c2d(&sys, -1.0, C2dMethod::Zoh).unwrap_err().to_string().contains("ts"));
    assert!(c2d(&sys, 0.1, C2dMethod::Impulse)
        .unwrap_err()
        .to_string()
        .contains("D = 0"));
    let e = c2d(&sys, 0.1, C2dMethod::Tustin { prewarp: Some(100.0) })
        .unwrap_err()
        .to_string();
    assert!(e.contains("prewarp"), "{e}");
    let d = c2d(&sys, 0.1, C2dMethod::Zoh).unwrap();
    assert!(c2d(&d, 0.1, C2dMethod::Zoh).is_err());
    assert!(C2dMethod::parse("matched").is_err());
    // Transfer-function d2c round trip.
    let g = Tf::new(&[1.0, 2.0], &[1.0, 3.0, 2.5]).unwrap();
    let gd = c2d_tf(&g, 0.05, C2dMethod::Zoh).unwrap();
    let gc = d2c_tf(&gd).unwrap();
    for w in [0.1, 1.0, 10.0] {
        assert!((gc.freq_eval(w) - g.freq_eval(w)).norm() < 1e-9 * g.freq_eval(w).norm());
    }
}
