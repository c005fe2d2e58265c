//! lqr / dlqr / lqrd / lqi against python-control and scipy (tools/gen_lq.py) on the shared fixture systems, and
//! scalar closed forms.

use cefas_control::lqr::{dlqr, dlqr_ab, lqi, lqr, lqr_ab, lqrd};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::{LtiError, Ss};
use serde_json::Value;

use cefas_testkit::fixture_mat as mat;

fn fixtures() -> Value {
    let p = format!("{}/tests/data/lq_fixtures.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

use cefas_testkit::rel_fro as rel;

fn model(v: &Value, ts: Option<f64>) -> Ss {
    let (a, b, c, d) = (mat(&v["a"]), mat(&v["b"]), mat(&v["c"]), mat(&v["d"]));
    match ts {
        Some(ts) => Ss::discrete(a, b, c, d, ts).unwrap(),
        None => Ss::new(a, b, c, d).unwrap(),
    }
}

const TOL: f64 = 1e-8;

fn s1(v: f64) -> Mat {
    linalg::diag(&[v])
}

#[test]
fn lqr_and_dlqr_match_python_control() {
    let f = fixtures();
    let mut checked = 0;
    let mut report = vec![];
    for s in f["systems"].as_array().unwrap() {
        let name = s["name"].as_str().unwrap();
        let ts = s["ts"].as_f64();
        let sys = model(s, ts);
        let n = sys.n_states();
        let m = sys.n_inputs();
        let (q, r) = (linalg::eye(n), linalg::eye(m));
        let mut cases = vec![(name.to_string(), sys.clone(), &s["lqr"])];
        if s["sampled"].is_object() {
            let sd = model(&s["sampled"], s["sampled"]["ts"].as_f64());
            cases.push((format!("{name} sampled"), sd, &s["sampled"]["lqr"]));
        }
        for (label, sys, gold) in cases {
            if !gold.is_object() {
                continue;
            }
            let d = if sys.ts().is_some() {
                dlqr(&sys, &q, &r, None)
            } else {
                lqr(&sys, &q, &r, None)
            }
            .unwrap_or_else(|e| panic!("{label}: {e}"));
            let ek = rel(&d.k, &mat(&gold["k"]));
            let es = rel(&d.s, &mat(&gold["s"]));
            report.push(format!("{label}: K {ek:.1e} S {es:.1e} cond {:.1e}", d.condition));
            assert!(ek < TOL && es < TOL, "{label}: K rel {ek:.3e}, S rel {es:.3e}");
            // closed-loop poles
            let mut ours: Vec<(f64, f64)> = d.poles.iter().map(|p| (p.re, p.im)).collect();
            let mut theirs: Vec<(f64, f64)> = gold["poles"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
                .collect();
            ours.sort_by(|a, b| a.partial_cmp(b).unwrap());
            theirs.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let scale = theirs.iter().map(|p| p.0.hypot(p.1)).fold(1.0, f64::max);
            for (x, y) in ours.iter().zip(&theirs) {
                assert!(
                    (x.0 - y.0).abs() + (x.1 - y.1).abs() < 1e-7 * scale,
                    "{label}: pole {x:?} vs {y:?}"
                );
            }
            // python-control's care/dare: same X
            let ex = rel(&d.s, &mat(&gold["riccati_x"]));
            assert!(ex < TOL, "{label}: care/dare X rel {ex:.3e}");
            checked += 1;
        }
    }
    println!("{}", report.join("\n"));
    assert!(checked >= 50, "only {checked} designs checked");
}

#[test]
fn lqrd_matches_scipy_van_loan() {
    let f = fixtures();
    let mut checked = 0;
    for s in f["systems"].as_array().unwrap() {
        if !s["lqrd"].is_object() {
            continue;
        }
        let name = s["name"].as_str().unwrap();
        let sys = model(s, None);
        let (n, m) = (sys.n_states(), sys.n_inputs());
        let ts = s["lqrd"]["ts"].as_f64().unwrap();
        let d = lqrd(&sys, &linalg::eye(n), &linalg::eye(m), None, ts).unwrap_or_else(|e| panic!("{name}: {e}"));
        let ek = rel(&d.k, &mat(&s["lqrd"]["k"]));
        let es = rel(&d.s, &mat(&s["lqrd"]["s"]));
        // the reference integrates the cost by adaptive quadrature (relative 1e-13) on stiff plants: 5e-8
        assert!(ek < 5e-8 && es < 5e-8, "{name}: lqrd K rel {ek:.3e}, S rel {es:.3e}");
        checked += 1;
    }
    assert!(checked >= 20);
}

#[test]
fn lqi_matches_python_control_integral_action() {
    let f = fixtures();
    let mut checked = 0;
    for s in f["systems"].as_array().unwrap() {
        if !s["lqi"].is_object() {
            continue;
        }
        let name = s["name"].as_str().unwrap();
        let sys = model(s, None);
        if linalg::norm_max(sys.d()) != 0.0 {
            // python-control integrates C x only; MATLAB's lqi (and cefas) integrate r - y = -(C x + D u)
            continue;
        }
        let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
        let gold_unstable = s["lqi"]["poles"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p[0].as_f64().unwrap() > -1e-9);
        let res = lqi(&sys, &linalg::eye(n + p), &linalg::eye(m), None);
        if gold_unstable {
            // python-control returns a non-stabilizing "solution" (the augmented plant has an uncontrollable
            // integrator mode); cefas says why instead
            let e = res.expect_err(name).to_string();
            assert!(e.contains("not stabilizable"), "{name}: {e}");
            continue;
        }
        let d = res.unwrap_or_else(|e| panic!("{name}: {e}"));
        // python-control integrates +C x, cefas r - y = -C x: flip the sign of the integrator states
        let t = Mat::from_fn(n + p, n + p, |i, j| {
            if i != j {
                0.0
            } else if i < n {
                1.0
            } else {
                -1.0
            }
        });
        let k_pc = &mat(&s["lqi"]["k"]) * &t;
        let s_pc = &t * &mat(&s["lqi"]["s"]) * &t;
        let ek = rel(&d.k, &k_pc);
        let es = rel(&d.s, &s_pc);
        assert!(ek < TOL && es < TOL, "{name}: lqi K rel {ek:.3e}, S rel {es:.3e}");
        checked += 1;
    }
    assert!(checked >= 20);
}

#[test]
fn integrator_closed_form_to_machine_precision() {
    // x' = u, cost q x^2 + r u^2: S = sqrt(q r), K = sqrt(q / r)
    for (q, r) in [(1.0, 1.0), (4.0, 0.25), (1e-6, 3.0), (1e6, 1e-3), (2.0, 50.0)] {
        let d = lqr_ab(&s1(0.0), &linalg::eye(1), &s1(q), &s1(r), None).unwrap();
        let s = (q * r).sqrt();
        let k = (q / r).sqrt();
        assert!(
            (d.s[(0, 0)] - s).abs() <= 2.0 * f64::EPSILON * s,
            "q={q} r={r}: S {} vs {s}",
            d.s[(0, 0)]
        );
        assert!(
            (d.k[(0, 0)] - k).abs() <= 2.0 * f64::EPSILON * k,
            "q={q} r={r}: K {} vs {k}",
            d.k[(0, 0)]
        );
        assert!((d.poles[0].re + k).abs() <= 2.0 * f64::EPSILON * k);
    }
    // scalar x' = a x + b u: S = r (a + sqrt(a^2 + b^2 q / r)) / b^2
    for (a, b, q, r) in [(1.0, 1.0, 1.0, 1.0), (-2.0, 0.5, 3.0, 0.1), (0.3, 2.0, 1e-3, 10.0)] {
        let d = lqr_ab(&s1(a), &s1(b), &s1(q), &s1(r), None).unwrap();
        let s = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (d.s[(0, 0)] - s).abs() <= 4.0 * f64::EPSILON * s,
            "{} vs {s}",
            d.s[(0, 0)]
        );
    }
    // discrete scalar x+ = a x + b u: S = q + a^2 S r / (r + b^2 S)
    for (a, b, q, r) in [(1.0, 1.0, 1.0, 1.0), (1.2, 0.5, 2.0, 0.3), (0.5, 1.0, 1.0, 4.0)] {
        let d = dlqr_ab(&s1(a), &s1(b), &s1(q), &s1(r), None).unwrap();
        // b^2 S^2 + (r - a^2 r - q b^2) S - q r = 0
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let s = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!(
            (d.s[(0, 0)] - s).abs() <= 4.0 * f64::EPSILON * s,
            "{} vs {s}",
            d.s[(0, 0)]
        );
    }
}

#[test]
fn bad_weights_name_the_field() {
    let sys = Ss::new(linalg::eye(2), linalg::eye(2), linalg::eye(2), Mat::zeros(2, 2)).unwrap();
    let e = lqr(&sys, &linalg::diag(&[1.0, -1.0]), &linalg::eye(2), None).unwrap_err();
    assert!(matches!(e, LtiError::Invalid { ref what, .. } if what == "Q"), "{e}");
    let e = lqr(&sys, &linalg::eye(3), &linalg::eye(2), None).unwrap_err();
    assert!(
        matches!(e, LtiError::DimensionMismatch { ref what, .. } if what == "Q"),
        "{e}"
    );
    let e = lqr(&sys, &linalg::eye(2), &linalg::diag(&[1.0, 0.0]), None).unwrap_err();
    assert!(matches!(e, LtiError::Invalid { ref what, .. } if what == "R"), "{e}");
    let sd = Ss::discrete(linalg::eye(2), linalg::eye(2), linalg::eye(2), Mat::zeros(2, 2), 0.1).unwrap();
    assert!(lqr(&sd, &linalg::eye(2), &linalg::eye(2), None).is_err());
    assert!(dlqr(&sys, &linalg::eye(2), &linalg::eye(2), None).is_err());
}
