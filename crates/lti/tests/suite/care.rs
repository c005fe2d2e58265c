//! CARE: scipy's CAREX test cases with scipy's own accuracy demand, the SLICOT CAREX collection against its exact
//! solutions, and the failure diagnostics. Fixtures: tools/gen_riccati.py.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::{care, care_g};
use cefas_lti::LtiError;
use serde_json::Value;

fn load(name: &str) -> Value {
    let p = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

use cefas_testkit::fixture_mat as mat;

/// scipy's residual `X A + A^T X + Q - X B R^-1 B^T X` (not symmetrized), computed independently of the solver.
fn scipy_residual(a: &Mat, b: &Mat, q: &Mat, r: &Mat, x: &Mat) -> Mat {
    let xb = x * b;
    let t = linalg::solve(r, &linalg::transpose(&xb)).unwrap();
    &(&(x * a) + &(linalg::transpose(a) * x)) + &(q - &xb * &t)
}

fn rel1(res: &Mat, x: &Mat) -> f64 {
    linalg::norm1(res) / linalg::norm1(x).max(1.0)
}

#[test]
fn scipy_carex_cases_meet_scipy_accuracy_demand() {
    let d = load("riccati_scipy_care.json");
    let mut report = String::new();
    let mut failures = vec![];
    for c in d["cases"].as_array().unwrap() {
        let j = c["case"].as_u64().unwrap();
        let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
        let sol = care(&a, &b, &q, &r, None);
        let scipy_abs = c["scipy_max_abs_residual"].as_f64().unwrap_or(f64::NAN);
        match sol {
            Ok(sol) => {
                let res = scipy_residual(&a, &b, &q, &r, &sol.x);
                let abs = linalg::norm_max(&res);
                report.push_str(&format!(
                    "carex #{:>2} n={:>3}: max|res| {abs:.2e} (scipy {scipy_abs:.2e}), rel1 {:.2e}, cond {:.2e}, newton {}\n",
                    j + 1,
                    a.nrows(),
                    rel1(&res, &sol.x),
                    sol.condition,
                    sol.refinement_steps
                ));
                if let Some(dec) = c["min_decimal"].as_i64() {
                    let tol = 1.5 * 10f64.powi(-dec as i32);
                    if abs >= tol {
                        failures.push(format!("case {j}: max|res| {abs:.3e} >= {tol:.1e}"));
                    }
                }
            }
            Err(e) => {
                report.push_str(&format!("carex #{:>2}: error {e}\n", j + 1));
                if c["min_decimal"].as_i64().is_some() {
                    failures.push(format!("case {j}: {e}"));
                }
            }
        }
    }
    println!("{report}");
    assert!(failures.is_empty(), "{failures:#?}\n{report}");
}

#[test]
fn slicot_carex_matches_exact_solutions() {
    let d = load("carex.json");
    let mut report = String::new();
    let mut failures = vec![];
    for e in d["examples"].as_array().unwrap() {
        let id = e["id"].as_str().unwrap();
        let (a, b, q, r) = (mat(&e["a"]), mat(&e["b"]), mat(&e["q"]), mat(&e["r"]));
        let sol = match care(&a, &b, &q, &r, None) {
            Ok(s) => s,
            Err(err) => {
                report.push_str(&format!("{id}: error {err}\n"));
                failures.push(format!("{id}: {err}"));
                continue;
            }
        };
        let res = scipy_residual(&a, &b, &q, &r, &sol.x);
        let ours = rel1(&res, &sol.x);
        let scipy = e["scipy_rel_residual"].as_f64().unwrap_or(f64::NAN);
        let mut line = format!(
            "{id:>4} n={:>3}: rel1 residual {ours:.2e} (scipy {scipy:.2e})",
            a.nrows()
        );
        if e["x_exact"].is_array() {
            let xe = mat(&e["x_exact"]);
            let err = linalg::norm_fro(&(&sol.x - &xe)) / linalg::norm_fro(&xe);
            let scipy_err = e["scipy_rel_err_vs_exact"].as_f64().unwrap_or(f64::NAN);
            line.push_str(&format!(", |X - Xexact|/|Xexact| {err:.2e} (scipy {scipy_err:.2e})"));
            // at least as accurate as scipy (within a factor 10) or to 1e-12
            if !(err <= (10.0 * scipy_err).max(1e-12)) {
                failures.push(format!("{id}: error vs exact {err:.3e}, scipy {scipy_err:.3e}"));
            }
        }
        if e["x_scipy"].is_array() && e["scipy_min_decimal"].as_i64().is_some() {
            let xs = mat(&e["x_scipy"]);
            let diff = linalg::norm_fro(&(&sol.x - &xs)) / linalg::norm_fro(&xs).max(1e-300);
            line.push_str(&format!(", |X - Xscipy|/|Xscipy| {diff:.2e}"));
        }
        // residual no worse than scipy's (10x slack for rounding) where scipy passes
        if e["scipy_min_decimal"].as_i64().is_some() && !(ours <= (10.0 * scipy).max(1e-13)) {
            failures.push(format!("{id}: residual {ours:.3e} vs scipy {scipy:.3e}"));
        }
        report.push_str(&line);
        report.push('\n');
    }
    println!("{report}");
    assert!(failures.is_empty(), "{failures:#?}\n{report}");
}

#[test]
fn g_form_matches_b_form() {
    let a = linalg::from_rows("A", &[vec![0.0, 1.0], vec![-2.0, -0.3]]).unwrap();
    let b = linalg::from_rows("B", &[vec![0.0], vec![1.0]]).unwrap();
    let q = linalg::eye(2);
    let r = linalg::from_rows("R", &[vec![0.5]]).unwrap();
    let s1 = care(&a, &b, &q, &r, None).unwrap();
    let g = linalg::scale(&(&b * linalg::transpose(&b)), 2.0);
    let s2 = care_g(&a, &g, &q).unwrap();
    assert!(linalg::norm_max(&(&s1.x - &s2.x)) < 1e-13);
    assert!(s1.residual < 1e-15 && s2.residual < 1e-15);
    assert!(s1.closed_loop_poles.iter().all(|p| p.re < 0.0));
}

#[test]
fn cross_term_matches_completed_square() {
    // With S, CARE(A, B, Q, R, S) = CARE(A - B R^-1 S^T, B, Q - S R^-1 S^T, R): check the residual of the
    // general form directly.
    let a = linalg::from_rows("A", &[vec![0.2, 1.0, 0.0], vec![0.0, -1.0, 1.0], vec![1.0, 0.0, -2.0]]).unwrap();
    let b = linalg::from_rows("B", &[vec![1.0, 0.0], vec![0.0, 1.0], vec![1.0, 1.0]]).unwrap();
    let q = linalg::diag(&[2.0, 1.0, 3.0]);
    let r = linalg::diag(&[1.0, 2.0]);
    let s = linalg::from_rows("S", &[vec![0.1, 0.0], vec![0.0, 0.2], vec![0.1, 0.1]]).unwrap();
    let sol = care(&a, &b, &q, &r, Some(&s)).unwrap();
    let x = &sol.x;
    let xbs = &(x * &b) + &s;
    let res = &(&(linalg::transpose(&a) * x) + &(x * &a))
        + &(&q - &xbs * linalg::solve(&r, &linalg::transpose(&xbs)).unwrap());
    assert!(linalg::norm_max(&res) < 1e-13, "{}", linalg::norm_max(&res));
    let k = linalg::solve(&r, &linalg::transpose(&xbs)).unwrap();
    assert!(linalg::norm_max(&(&k - &sol.gain)) < 1e-13);
}

#[test]
fn not_stabilizable_is_reported() {
    let a = linalg::diag(&[1.0, -1.0]);
    let b = linalg::from_rows("B", &[vec![0.0], vec![1.0]]).unwrap();
    let e = care(&a, &b, &linalg::eye(2), &linalg::eye(1), None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, LtiError::NoSolution { .. }), "{msg}");
    assert!(msg.contains("not stabilizable"), "{msg}");
}

#[test]
fn unobservable_imaginary_axis_mode_is_reported() {
    // undamped oscillator, Q = 0: the Hamiltonian has eigenvalues +-i
    let a = linalg::from_rows("A", &[vec![0.0, 1.0], vec![-1.0, 0.0]]).unwrap();
    let b = linalg::from_rows("B", &[vec![0.0], vec![1.0]]).unwrap();
    let e = care(&a, &b, &linalg::zeros(2, 2), &linalg::eye(1), None).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("not detectable") || msg.contains("imaginary axis"),
        "{msg}"
    );
}

#[test]
fn imaginary_axis_eigenvalues_give_distance() {
    // G = 0 and A with imaginary eigenvalues: Hamiltonian eigenvalues = eig(A) and -eig(A) on the axis
    let a = linalg::from_rows("A", &[vec![0.0, 2.0], vec![-2.0, 0.0]]).unwrap();
    let e = care_g(&a, &linalg::zeros(2, 2), &linalg::eye(2)).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("stabilizable") || msg.contains("imaginary axis"), "{msg}");
}

#[test]
fn r_not_positive_definite_is_reported() {
    let a = linalg::diag(&[-1.0, -2.0]);
    let b = linalg::eye(2);
    let r = linalg::diag(&[1.0, -0.25]);
    let e = care(&a, &b, &linalg::eye(2), &r, None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, LtiError::Invalid { ref what, .. } if what == "R"), "{msg}");
    assert!(msg.contains("-2.5"), "{msg}");
}

#[test]
fn tiny_negative_q_eigenvalues_are_accepted() {
    let a = linalg::from_rows("A", &[vec![0.0, 1.0], vec![0.0, 0.0]]).unwrap();
    let b = linalg::from_rows("B", &[vec![0.0], vec![1.0]]).unwrap();
    // rank-one Q with rounding: eigenvalues about -1e-17 and 2, slightly asymmetric
    let q = linalg::from_rows("Q", &[vec![1.0, 1.0 + 1e-16], vec![1.0, 1.0 - 2e-16]]).unwrap();
    let sol = care(&a, &b, &q, &linalg::eye(1), None).unwrap();
    assert!(sol.residual < 1e-14);
}

#[test]
fn asymmetric_q_and_bad_dimensions_name_the_field() {
    let a = linalg::diag(&[-1.0, -2.0]);
    let b = linalg::eye(2);
    let q = linalg::from_rows("Q", &[vec![1.0, 0.5], vec![0.0, 1.0]]).unwrap();
    let e = care(&a, &b, &q, &linalg::eye(2), None).unwrap_err();
    assert!(matches!(e, LtiError::Invalid { ref what, .. } if what == "Q"), "{e}");
    let e = care(&a, &linalg::eye(3), &linalg::eye(2), &linalg::eye(3), None).unwrap_err();
    assert!(
        matches!(e, LtiError::DimensionMismatch { ref what, .. } if what == "B"),
        "{e}"
    );
}

/// CAREX 4.4 (n = 421): slow in debug builds and its data (8 MB) stays in the shared reference folder.
/// Run with `cargo test -p cefas-lti --release --test care -- --ignored`.
#[test]
#[ignore]
fn carex_4_4_large() {
    let p = format!(
        "{}/../../../shared/reference/carex_slicot_4_4_large.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let Ok(s) = std::fs::read_to_string(&p) else {
        eprintln!("{p} not found; skipped");
        return;
    };
    let v: Value = serde_json::from_str(&s).unwrap();
    let e = if v["examples"].is_array() {
        v["examples"][0].clone()
    } else {
        v.clone()
    };
    let (a, b, q, r) = (mat(&e["A"]), mat(&e["B"]), mat(&e["Q"]), mat(&e["R"]));
    let t = std::time::Instant::now();
    let sol = care(&a, &b, &q, &r, None).unwrap();
    let res = scipy_residual(&a, &b, &q, &r, &sol.x);
    println!(
        "CAREX 4.4 n={}: max|res| {:.3e}, rel1 {:.3e} (scipy {:?}), {:.2}s",
        a.nrows(),
        linalg::norm_max(&res),
        rel1(&res, &sol.x),
        e.get("X_scipy_residual"),
        t.elapsed().as_secs_f64()
    );
    // scipy's demand for carex #20 is None (a known failure: its relative residual is 1.5e-2); require a
    // stable closed loop and a relative residual far below scipy's (measured 1.2e-9).
    assert!(sol.closed_loop_poles.iter().all(|p| p.re < 0.0));
    assert!(
        rel1(&res, &sol.x) < 1e-7,
        "relative residual {:.3e}",
        rel1(&res, &sol.x)
    );
}
