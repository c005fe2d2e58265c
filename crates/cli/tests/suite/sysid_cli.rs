//! `cefas identify` and `cefas input` end to end.

use std::path::PathBuf;

use crate::cefas_command as cefas;

fn hairdryer() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sysid/tests/data/daisy_hairdryer.csv")
}

#[test]
fn identify_hairdryer_json() {
    let out = cefas()
        .args(["identify"])
        .arg(hairdryer())
        .args([
            "--input",
            "u_heater_voltage",
            "--output",
            "1",
            "--ts",
            "0.08",
            "--np",
            "2",
            "--nz",
            "1",
        ])
        .args(["--delay", "auto", "--max-delay", "6", "--detrend", "mean"])
        .args(["--estimation", "0..500", "--validation", "500..1000", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"]["tf"]["den"].as_array().unwrap().len(), 3);
    assert!(v["model"]["ts"].is_null());
    assert_eq!(
        v["delay"].as_u64(),
        Some(2),
        "continuous delay 2 samples (+ the zoh sample = the discrete nk = 3)"
    );
    assert!(v["fit_validation"].as_f64().unwrap() >= 85.0, "{v}");
    for k in ["fit_estimation", "mse", "fpe", "aic"] {
        assert!(v[k].as_f64().is_some(), "{k}");
    }
}

#[test]
fn identify_text_and_sweep() {
    let out = cefas()
        .arg("identify")
        .arg(hairdryer())
        .args([
            "--input",
            "0",
            "--output",
            "1",
            "--ts",
            "0.08",
            "--np",
            "1",
            "--delay",
            "2",
            "--detrend",
            "mean",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("model:") && s.contains("delay: 2") && s.contains("fit_estimation"),
        "{s}"
    );
    let out = cefas()
        .args(["identify", "sweep"])
        .arg(hairdryer())
        .args([
            "--input", "0", "--output", "1", "--ts", "0.08", "--poles", "1..3", "--delay", "2",
        ])
        .args(["--detrend", "mean", "--validation", "500..1000"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        s.lines().filter(|l| l.starts_with("| ") && l.contains("tf")).count(),
        6,
        "{s}"
    );
}

#[test]
fn identify_bad_input_exits_2() {
    let out = cefas()
        .arg("identify")
        .arg(hairdryer())
        .args(["--input", "nope", "--output", "1", "--ts", "0.08", "--np", "2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope"));
    let out = cefas()
        .arg("identify")
        .arg(hairdryer())
        .args([
            "--input", "0", "--output", "1", "--ts", "0.08", "--np", "2", "--nz", "2",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn input_signals_to_csv() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("prbs.csv");
    let out = cefas()
        .args([
            "input", "prbs", "--n", "127", "--band", "0,0.5", "--range", "-10,10", "--ts", "0.1", "--out",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.starts_with("time,u\n"));
    assert_eq!(text.lines().count(), 128);
    for kind in ["rbs", "rgs", "multisine"] {
        let out = cefas()
            .args(["input", kind, "--n", "100", "--band", "0,0.3"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{kind}: {}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 101);
    }
    let out = cefas().args(["input", "b3", "--seed", "1"]).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.starts_with("time,u,u_applied"));
    assert_eq!(s.lines().count(), 1002);
    let out = cefas()
        .args(["input", "prbs", "--n", "10", "--band", "0.5,0.2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
