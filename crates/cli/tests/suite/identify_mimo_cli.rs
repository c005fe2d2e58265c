//! `cefas identify` with several inputs and outputs, N4SID, `--config`, and refused degenerate data (issues 15
//! and 18), on the scipy-simulated data of tools/gen_mimo.py (crates/sysid/tests/data/mimo_sysid.json).

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

use crate::cefas_command as cefas;

fn fixture() -> Value {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sysid/tests/data/mimo_sysid.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn col(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// Writes columns with a header as CSV.
fn write_csv(path: &Path, names: &[&str], cols: &[Vec<f64>]) {
    let mut s = names.join(",") + "\n";
    for k in 0..cols[0].len() {
        let row: Vec<String> = cols.iter().map(|c| format!("{:e}", c[k])).collect();
        s += &(row.join(",") + "\n");
    }
    std::fs::write(path, s).unwrap();
}

fn json(out: &Output) -> Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn two_inputs_two_outputs_tfest_and_n4sid() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let t = &f["tfest"];
    let csv = dir.path().join("sep.csv");
    let (u, y) = (&t["u"], &t["separate"]["y"]);
    write_csv(
        &csv,
        &["u1", "u2", "y1", "y2"],
        &[col(&u[0]), col(&u[1]), col(&y[0]), col(&y[1])],
    );
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .args([
            "--input", "u1", "--input", "u2", "--output", "y1", "--output", "y2", "--ts", "0.1",
        ])
        .args(["--np", "2", "--nz", "1", "--delay", "auto", "--max-delay", "4"])
        .args(["--estimation", "0..900", "--validation", "900..", "--json"])
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["method"], "tfest");
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 4);
    // G21 (output y2, input u1) has the 3-sample delay
    let g21 = pairs
        .iter()
        .find(|p| p["output"] == "y2" && p["input"] == "u1")
        .unwrap();
    assert_eq!(g21["delay"], 3, "{g21}");
    let den = col(&g21["model"]["tf"]["den"]);
    let want = [1.0, 0.8, 4.0];
    for (a, b) in den.iter().zip(want) {
        assert!((a / den[0] - b).abs() < 1e-3, "{den:?}");
    }
    for o in v["outputs"].as_array().unwrap() {
        assert!(o["fit_estimation"].as_f64().unwrap() > 99.9, "{o}");
        assert!(o["fit_validation"].as_f64().unwrap() > 99.5, "{o}");
    }

    let n = &f["n4sid"];
    let csv = dir.path().join("n4.csv");
    let (u, y) = (&n["u"], &n["y"]);
    write_csv(
        &csv,
        &["u1", "u2", "y1", "y2"],
        &[col(&u[0]), col(&u[1]), col(&y[0]), col(&y[1])],
    );
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .args([
            "--input", "0", "--input", "1", "--output", "2", "--output", "3", "--ts", "1",
        ])
        .args(["--method", "n4sid", "--order", "gap", "--block-rows", "8", "--json"])
        .output()
        .unwrap();
    let v = json(&out);
    assert_eq!(v["order"], 3, "{v}");
    assert_eq!(v["model"]["ss"]["a"].as_array().unwrap().len(), 3);
    assert_eq!(v["outputs"].as_array().unwrap().len(), 2);
    for o in v["outputs"].as_array().unwrap() {
        assert!(o["fit_estimation"].as_f64().unwrap() > 99.99, "{o}");
    }
}

#[test]
fn config_is_read_and_checked() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let t = &f["tfest"];
    let csv = dir.path().join("c.csv");
    write_csv(
        &csv,
        &["u1", "u2", "y"],
        &[col(&t["u"][0]), col(&t["u"][1]), col(&t["common"]["y"])],
    );
    let cfg = dir.path().join("id.toml");
    std::fs::write(
        &cfg,
        "inputs = [\"u1\", \"u2\"]\noutputs = [\"y\"]\nts = 0.1\nnp = 2\nnz = 1\ndenominator = \"common\"\n",
    )
    .unwrap();
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .arg("--config")
        .arg(&cfg)
        .arg("--json")
        .output()
        .unwrap();
    let v = json(&out);
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 2);
    assert_eq!(
        pairs[0]["model"]["tf"]["den"], pairs[1]["model"]["tf"]["den"],
        "common denominator"
    );
    assert!(v["outputs"][0]["fit_estimation"].as_f64().unwrap() > 99.99);
    // a flag wins over the file: one input only, a SISO estimate
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .args(["--config"])
        .arg(&cfg)
        .args(["--input", "u1", "--json"])
        .output()
        .unwrap();
    let v = json(&out);
    assert!(v["model"]["tf"].is_object() && v["fit_estimation"].is_number(), "{v}");
    // a missing file and an unknown key are errors (exit code 2) that say so
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .args(["--config", "/nonexistent/id.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("cannot read config"), "{}", stderr(&out));
    std::fs::write(&cfg, "np = 2\nnumber_of_poles = 3\n").unwrap();
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("number_of_poles"), "{}", stderr(&out));
}

#[test]
fn constant_data_is_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("k.csv");
    let u: Vec<f64> = (0..300).map(|k| ((k / 9) % 2) as f64).collect();
    write_csv(&csv, &["u", "y", "z"], &[u.clone(), vec![2.5; 300], vec![0.0; 300]]);
    for (input, output, what) in [
        ("u", "y", "output y is constant (2.5)"),
        ("z", "u", "input z is constant (0)"),
    ] {
        let out = cefas()
            .arg("identify")
            .arg(&csv)
            .args(["--input", input, "--output", output, "--ts", "0.1", "--np", "1"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(stderr(&out).contains(what), "{}", stderr(&out));
        assert!(stderr(&out).contains("no information"), "{}", stderr(&out));
    }
    // a bad denominator name is an input error naming the field
    let out = cefas()
        .arg("identify")
        .arg(&csv)
        .args([
            "--input", "u", "--input", "u", "--output", "u", "--ts", "0.1", "--np", "1",
        ])
        .args(["--denominator", "shared"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("denominator"), "{}", stderr(&out));
}

#[test]
fn unknown_method_is_refused_even_for_siso_data() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let u: Vec<f64> = (0..300).map(|k| ((k / 9) % 2) as f64).collect();
    let y: Vec<f64> = (0..300).map(|k| (k as f64 * 0.1).sin()).collect();
    write_csv(&csv, &["u", "y"], &[u, y]);
    for (flag, value) in [("--method", "arx"), ("--denominator", "shared")] {
        let out = cefas()
            .arg("identify")
            .arg(&csv)
            .args(["--input", "u", "--output", "y", "--ts", "0.1", "--np", "1", flag, value])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(
            stderr(&out).contains(&flag[2..]) && stderr(&out).contains(value),
            "{}",
            stderr(&out)
        );
    }
}
