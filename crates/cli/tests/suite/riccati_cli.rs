//! `cefas riccati care|dare` and `cefas design lqr|lqe|lqg|lqi`: JSON output with the solution and its quality
//! figures; bad fields and unsolvable problems exit with code 2 and name the field or the cause.

use serde_json::Value;

use crate::cefas_command as cefas;

fn write(dir: &tempfile::TempDir, name: &str, body: &str) -> std::path::PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn run_json(args: &[&str]) -> Value {
    let out = cefas().args(args).arg("--json").output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn fails(args: &[&str]) -> String {
    let out = cefas().args(args).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn care_dare_print_solution_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    // double integrator, Q = I, R = 1: X = [[sqrt(3), 1], [1, sqrt(3)]]
    let p = write(
        &dir,
        "p.json",
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": 1}"#,
    );
    let v = run_json(&["riccati", "care", p.to_str().unwrap()]);
    let x = v["x"].as_array().unwrap();
    let s3 = 3f64.sqrt();
    assert!((x[0][0].as_f64().unwrap() - s3).abs() < 1e-14);
    assert!((x[0][1].as_f64().unwrap() - 1.0).abs() < 1e-14);
    assert!(v["residual"].as_f64().unwrap() < 1e-15);
    assert!(v["condition"].as_f64().unwrap() >= 1.0);
    assert_eq!(v["closed_loop_poles"].as_array().unwrap().len(), 2);
    // G form gives the same X
    let g = write(
        &dir,
        "g.json",
        r#"{"a": [[0, 1], [0, 0]], "g": [[0, 0], [0, 1]], "q": [[1, 0], [0, 1]]}"#,
    );
    let vg = run_json(&["riccati", "care", g.to_str().unwrap()]);
    assert!((vg["x"][1][1].as_f64().unwrap() - s3).abs() < 1e-14);
    // DARE: scalar x = x - x^2/(1 + x) + 1 -> golden ratio
    let d = write(&dir, "d.json", r#"{"a": 1, "b": 1, "q": 1, "r": 1}"#);
    let vd = run_json(&["riccati", "dare", d.to_str().unwrap()]);
    assert!((vd["x"][0][0].as_f64().unwrap() - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
    // text output works too
    let out = cefas().args(["riccati", "care", p.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("relative residual"));
}

#[test]
fn riccati_errors_name_the_field_or_cause() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "nob.json",
        r#"{"a": [[0, 1], [0, 0]], "q": [[1, 0], [0, 1]], "r": 1}"#,
    );
    assert!(fails(&["riccati", "care", p.to_str().unwrap()]).contains("\"b\""));
    let p = write(
        &dir,
        "bad.json",
        r#"{"a": [[0, 1], [0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": 1}"#,
    );
    assert!(fails(&["riccati", "care", p.to_str().unwrap()]).contains("\"a\""));
    let p = write(
        &dir,
        "str.json",
        r#"{"a": [[0, 1], [0, "x"]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": 1}"#,
    );
    assert!(fails(&["riccati", "care", p.to_str().unwrap()]).contains("[1][1]"));
    let p = write(
        &dir,
        "r.json",
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": -2}"#,
    );
    let e = fails(&["riccati", "care", p.to_str().unwrap()]);
    assert!(e.contains("R") && e.contains("-2"), "{e}");
    let p = write(
        &dir,
        "ns.json",
        r#"{"a": [[1, 0], [0, -1]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": 1}"#,
    );
    assert!(fails(&["riccati", "care", p.to_str().unwrap()]).contains("not stabilizable"));
    assert!(fails(&["riccati", "dare", p.to_str().unwrap()]).contains("stabilizable"));
    let p = write(&dir, "unk.json", r#"{"a": 1, "b": 1, "q": 1, "r": 1, "w": 3}"#);
    assert!(fails(&["riccati", "care", p.to_str().unwrap()]).contains("\"w\""));
    assert!(fails(&["riccati", "care", "/nonexistent/problem.json"]).contains("cannot read"));
}

#[test]
fn design_subcommands() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "lqr.json", r#"{"a": 0, "b": 1, "q": 4, "r": 0.25}"#);
    let v = run_json(&["design", "lqr", p.to_str().unwrap()]);
    assert!((v["k"][0][0].as_f64().unwrap() - 4.0).abs() < 1e-14);
    assert!((v["closed_loop_poles"][0][0].as_f64().unwrap() + 4.0).abs() < 1e-13);
    let p = write(
        &dir,
        "lqe.json",
        r#"{"a": [[0, 1], [0, 0]], "c": [[1, 0]], "qn": [[1, 0], [0, 1]], "rn": 1, "ts": null}"#,
    );
    let v = run_json(&["design", "lqe", p.to_str().unwrap()]);
    assert_eq!(v["l"].as_array().unwrap().len(), 2);
    let p = write(
        &dir,
        "lqg.json",
        r#"{"a": [[0, 1], [-2, -0.5]], "b": [[0], [1]], "c": [[1, 0]], "q": [[1, 0], [0, 1]], "r": 1,
            "qn": [[1, 0], [0, 1]], "rn": 0.01}"#,
    );
    let v = run_json(&["design", "lqg", p.to_str().unwrap()]);
    assert_eq!(v["closed_loop_poles"].as_array().unwrap().len(), 4);
    assert!(v["closed_loop_poles"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p[0].as_f64().unwrap() < 0.0));
    assert!(v["controller"]["a"].is_array());
    let p = write(
        &dir,
        "lqi.json",
        r#"{"a": [[0, 1], [-2, -0.5]], "b": [[0], [1]], "c": [[1, 0]], "q": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "r": 1}"#,
    );
    let v = run_json(&["design", "lqi", p.to_str().unwrap()]);
    assert_eq!(v["k"][0].as_array().unwrap().len(), 3);
    let p = write(
        &dir,
        "bad.json",
        r#"{"a": [[0, 1], [-2, -0.5]], "b": [[0], [1]], "c": [[1, 0]], "q": [[1, 0], [0, 1]], "r": 1}"#,
    );
    let e = fails(&["design", "lqi", p.to_str().unwrap()]);
    assert!(e.contains("Q"), "{e}");
    let p = write(
        &dir,
        "form.json",
        r#"{"a": 0.5, "b": 1, "c": 1, "q": 1, "r": 1, "qn": 1, "rn": 1, "ts": 0.1, "form": "x"}"#,
    );
    assert!(fails(&["design", "lqg", p.to_str().unwrap()]).contains("\"form\""));
}
