//! DARE: scipy's real DAREX test cases with scipy's absolute tolerances, the SLICOT DAREX v2 collection against its
//! exact solutions, and the failure diagnostics. Fixtures: tools/gen_riccati.py.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::dare;
use cefas_lti::LtiError;
use serde_json::Value;

fn load(name: &str) -> Value {
    let p = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

use cefas_testkit::fixture_mat as mat;

/// scipy's residual `A^T X A - X + Q - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T)`, computed independently.
fn residual(a: &Mat, b: &Mat, q: &Mat, r: &Mat, s: &Mat, x: &Mat) -> Mat {
    let xa = x * a;
    let xb = x * b;
    let w = r + linalg::transpose(b) * &xb;
    let rhs = &(linalg::transpose(b) * &xa) + &linalg::transpose(s);
    let k = linalg::solve(&w, &rhs).unwrap();
    &(&(linalg::transpose(a) * &xa) - x) + &(q - &(&(linalg::transpose(a) * &xb) + s) * &k)
}

fn rel1(res: &Mat, x: &Mat) -> f64 {
    linalg::norm1(res) / linalg::norm1(x).max(1.0)
}

#[test]
fn scipy_darex_cases_meet_scipy_tolerances() {
    let d = load("riccati_scipy_dare.json");
    let mut report = String::new();
    let mut failures = vec![];
    for c in d["cases"].as_array().unwrap() {
        let j = c["case"].as_u64().unwrap();
        let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
        let s = Mat::zeros(a.nrows(), b.ncols());
        let tol = c["max_tol"].as_f64().unwrap();
        let scipy_abs = c["scipy_max_abs_residual"].as_f64().unwrap_or(f64::NAN);
        match dare(&a, &b, &q, &r, None) {
            Ok(sol) => {
                let res = residual(&a, &b, &q, &r, &s, &sol.x);
                let abs = linalg::norm_max(&res);
                report.push_str(&format!(
                    "dare case {j:>2} n={:>3}: max|res| {abs:.2e} (scipy {scipy_abs:.2e}, tol {tol:.1e}), cond {:.2e}, newton {}\n",
                    a.nrows(),
                    sol.condition,
                    sol.refinement_steps
                ));
                if !(abs <= tol) {
                    failures.push(format!("case {j}: max|res| {abs:.3e} > {tol:.1e}"));
                }
            }
            Err(e) => {
                report.push_str(&format!("dare case {j}: error {e}\n"));
                failures.push(format!("case {j}: {e}"));
            }
        }
    }
    println!("{report}");
    assert!(failures.is_empty(), "{failures:#?}\n{report}");
}

#[test]
fn slicot_darex_matches_exact_solutions() {
    let d = load("darex.json");
    let mut report = String::new();
    let mut failures = vec![];
    for e in d["examples"].as_array().unwrap() {
        let id = e["id"].as_str().unwrap();
        let (a, b, q, r, s) = (mat(&e["a"]), mat(&e["b"]), mat(&e["q"]), mat(&e["r"]), mat(&e["s"]));
        let scipy = e["scipy_rel_residual"].as_f64().unwrap_or(f64::NAN);
        let sol = match dare(&a, &b, &q, &r, Some(&s)) {
            Ok(sol) => sol,
            Err(err) => {
                report.push_str(&format!("{id}: error {err}\n"));
                failures.push(format!("{id}: {err}"));
                continue;
            }
        };
        let res = residual(&a, &b, &q, &r, &s, &sol.x);
        let ours = rel1(&res, &sol.x);
        let mut line = format!(
            "{id:>5} n={:>3}: rel1 residual {ours:.2e} (scipy {scipy:.2e})",
            a.nrows()
        );
        if e["x_exact"].is_array() {
            let xe = mat(&e["x_exact"]);
            let err = linalg::norm_fro(&(&sol.x - &xe)) / linalg::norm_fro(&xe).max(1e-300);
            let scipy_err = e["scipy_rel_err_vs_exact"].as_f64().unwrap_or(f64::NAN);
            line.push_str(&format!(", |X - Xexact|/|Xexact| {err:.2e} (scipy {scipy_err:.2e})"));
            if !(err <= (10.0 * scipy_err).max(1e-12)) {
                failures.push(format!("{id}: error vs exact {err:.3e}, scipy {scipy_err:.3e}"));
            }
        }
        if !(ours <= (10.0 * scipy).max(1e-13)) {
            failures.push(format!("{id}: residual {ours:.3e} vs scipy {scipy:.3e}"));
        }
        report.push_str(&line);
        report.push('\n');
    }
    println!("{report}");
    assert!(failures.is_empty(), "{failures:#?}\n{report}");
}

#[test]
fn scalar_dare_closed_form() {
    // x = a^2 x - a^2 x^2 b^2 / (r + b^2 x) + q  with a = 1, b = 1, q = 1, r = 1: x^2 - x - 1 = 0
    let one = linalg::eye(1);
    let sol = dare(&one, &one, &one, &one, None).unwrap();
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    assert!(
        (sol.x[(0, 0)] - golden).abs() <= 2.0 * f64::EPSILON * golden,
        "{}",
        sol.x[(0, 0)]
    );
}

#[test]
fn not_stabilizable_is_reported() {
    let a = linalg::diag(&[1.5, 0.5]);
    let b = linalg::from_rows("B", &[vec![0.0], vec![1.0]]).unwrap();
    let e = dare(&a, &b, &linalg::eye(2), &linalg::eye(1), None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, LtiError::NoSolution { .. }), "{msg}");
    assert!(msg.contains("not stabilizable"), "{msg}");
}

#[test]
fn unit_circle_mode_unobservable_is_reported() {
    // rotation by 90 degrees (|lambda| = 1), Q = 0
    let a = linalg::from_rows("A", &[vec![0.0, 1.0], vec![-1.0, 0.0]]).unwrap();
    let b = linalg::from_rows("B", &[vec![0.0], vec![1.0]]).unwrap();
    let e = dare(&a, &b, &linalg::zeros(2, 2), &linalg::eye(1), None).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("not detectable") || msg.contains("unit circle"), "{msg}");
}

#[test]
fn negative_r_is_reported() {
    let a = linalg::diag(&[0.5, 0.2]);
    let b = linalg::eye(2);
    let e = dare(&a, &b, &linalg::eye(2), &linalg::diag(&[1.0, -3.0]), None).unwrap_err();
    assert!(matches!(e, LtiError::Invalid { ref what, .. } if what == "R"), "{e}");
    assert!(e.to_string().contains("-3"), "{e}");
}
