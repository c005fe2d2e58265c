//! lqe / dlqe against python-control (tools/gen_lq.py) and the estimator models.

use cefas_control::kalman::{dlqe, lqe, EstimatorForm, SteadyStateKalman};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::Ss;
use serde_json::Value;

use cefas_testkit::fixture_mat as mat;

use cefas_testkit::rel_fro as rel;

#[test]
fn lqe_and_dlqe_match_python_control() {
    let p = format!("{}/tests/data/lq_fixtures.json", env!("CARGO_MANIFEST_DIR"));
    let f: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let mut checked = 0;
    for s in f["systems"].as_array().unwrap() {
        let name = s["name"].as_str().unwrap();
        let mut cases = vec![(name.to_string(), s, s["ts"].is_number())];
        if s["sampled"].is_object() {
            cases.push((format!("{name} sampled"), &s["sampled"], true));
        }
        for (label, v, discrete) in cases {
            if !v["lqe"].is_object() {
                continue;
            }
            let (a, c) = (mat(&v["a"]), mat(&v["c"]));
            let (n, p) = (a.nrows(), c.nrows());
            let g = linalg::eye(n);
            let d = if discrete {
                dlqe(&a, &g, &c, &linalg::eye(n), &linalg::eye(p), None)
            } else {
                lqe(&a, &g, &c, &linalg::eye(n), &linalg::eye(p), None)
            }
            .unwrap_or_else(|e| panic!("{label}: {e}"));
            let el = rel(&d.l, &mat(&v["lqe"]["l"]));
            let ep = rel(&d.p, &mat(&v["lqe"]["p"]));
            let gold_res = v["lqe"]["rel_residual"].as_f64().unwrap();
            if el < 1e-8 && ep < 1e-8 {
                // agreement to 1e-8
            } else if gold_res < 1e-11 {
                panic!("{label}: L rel {el:.3e}, P rel {ep:.3e}");
            } else {
                // python-control's own P misses its Riccati equation (relative residual gold_res): require ours to
                // be at least ten times more accurate instead, computed here independently of the solver
                let ours = filter_residual(&a, &c, &d.p, discrete);
                println!("{label}: python-control residual {gold_res:.2e}, ours {ours:.2e}, |P - P_pc| rel {ep:.2e}");
                assert!(
                    ours < gold_res / 10.0,
                    "{label}: residual {ours:.3e} vs python-control {gold_res:.3e}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 50, "{checked}");
}

/// Relative residual of the filter Riccati equation with G = QN = I, RN = I (factored quadratic term).
fn filter_residual(a: &Mat, c: &Mat, p: &Mat, discrete: bool) -> f64 {
    let n = a.nrows();
    let i = linalg::eye(n);
    let pct = p * linalg::transpose(c);
    if discrete {
        let apa = a * p * linalg::transpose(a);
        let w = &(c * &pct) + &linalg::eye(c.nrows());
        let apct = a * &pct;
        let quad = &apct * linalg::solve(&w, &linalg::transpose(&apct)).unwrap();
        let res = &(&(&apa - p) - &quad) + &i;
        linalg::norm_fro(&res)
            / (linalg::norm_fro(&i) + linalg::norm_fro(&apa) + linalg::norm_fro(p) + linalg::norm_fro(&quad))
    } else {
        let ap = a * p;
        let quad = &pct * linalg::transpose(&pct);
        let res = &(&(&ap + &linalg::transpose(&ap)) - &quad) + &i;
        linalg::norm_fro(&res) / (linalg::norm_fro(&i) + 2.0 * linalg::norm_fro(&ap) + linalg::norm_fro(&quad))
    }
}

#[test]
fn current_and_predictor_forms_are_consistent() {
    // discrete double integrator
    let ts = 0.1;
    let a = linalg::from_rows("A", &[vec![1.0, ts], vec![0.0, 1.0]]).unwrap();
    let b = linalg::from_rows("B", &[vec![ts * ts / 2.0], vec![ts]]).unwrap();
    let c = linalg::from_rows("C", &[vec![1.0, 0.0]]).unwrap();
    let sys = Ss::discrete(a.clone(), b, c.clone(), Mat::zeros(1, 1), ts).unwrap();
    let kf = SteadyStateKalman::new(&sys, None, &linalg::eye(2), &linalg::diag(&[0.01]), None).unwrap();
    let m = kf.design.m.clone().unwrap();
    // predictor gain = A * innovation gain (no cross-covariance)
    assert!(linalg::norm_max(&(&kf.design.l - &(&a * &m))) < 1e-14);
    // Z = P - M C P and P = A Z A^T + G Q G^T
    let z = kf.design.z.clone().unwrap();
    let p_again = &(&a * &z * linalg::transpose(&a)) + &linalg::eye(2);
    assert!(rel(&p_again, &kf.design.p) < 1e-13);
    let pred = kf.estimator(EstimatorForm::Predictor).unwrap();
    let cur = kf.estimator(EstimatorForm::Current).unwrap();
    assert_eq!(pred.n_inputs(), 2);
    assert_eq!(pred.n_outputs(), 3);
    assert!(linalg::norm_max(&(pred.a() - cur.a())) == 0.0);
    // the current estimate's feedthrough from y is M
    assert!((cur.d()[(1, 1)] - m[(0, 0)]).abs() < 1e-15 && (cur.d()[(2, 1)] - m[(1, 0)]).abs() < 1e-15);
    assert!(pred.is_stable().unwrap());
}

#[test]
fn undetectable_pair_is_reported() {
    // unstable mode not seen by C
    let a = linalg::diag(&[1.0, -1.0]);
    let c = linalg::from_rows("C", &[vec![0.0, 1.0]]).unwrap();
    let e = lqe(&a, &linalg::eye(2), &c, &linalg::eye(2), &linalg::eye(1), None).unwrap_err();
    assert!(e.to_string().contains("not detectable"), "{e}");
    let e = lqe(&a, &linalg::eye(2), &c, &linalg::eye(2), &linalg::diag(&[-1.0]), None).unwrap_err();
    assert!(e.to_string().contains("RN"), "{e}");
}
