//! `cefas pid tune`, `cefas pid eval` and `cefas compare` end to end.

use serde_json::Value;

use crate::cefas_command as cefas;

fn model(dir: &tempfile::TempDir, name: &str, num: &[f64], den: &[f64]) -> std::path::PathBuf {
    let p = dir.path().join(name);
    let v = serde_json::json!({"tf": {"num": num, "den": den}, "ts": null});
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

fn json_out(args: &[&str]) -> Value {
    let out = cefas().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn tune_reproduces_the_matlab_example() {
    let d = tempfile::tempdir().unwrap();
    let m = model(&d, "g.json", &[1.0], &[1.0, 3.0, 3.0, 1.0]);
    let v = json_out(&["pid", "tune", m.to_str().unwrap(), "--type", "pi", "--json"]);
    for k in [
        "kp",
        "ki",
        "kd",
        "tf",
        "crossover",
        "phase_margin",
        "gain_margin",
        "stable",
    ] {
        assert!(v.get(k).is_some(), "missing {k}: {v}");
    }
    assert!((v["kp"].as_f64().unwrap() - 1.14).abs() < 0.02 * 1.14);
    assert!((v["ki"].as_f64().unwrap() - 0.454).abs() < 0.02 * 0.454);
    assert!((v["crossover"].as_f64().unwrap() - 0.5205).abs() < 0.02 * 0.5205);
    assert!((v["phase_margin"].as_f64().unwrap() - 60.0).abs() < 1.2);
    assert_eq!(v["stable"], Value::Bool(true));
    // fixed crossover and phase margin
    let v = json_out(&[
        "pid",
        "tune",
        m.to_str().unwrap(),
        "--type",
        "pi",
        "--crossover",
        "0.3",
        "--phase-margin",
        "50",
        "--json",
    ]);
    assert!((v["crossover"].as_f64().unwrap() - 0.3).abs() < 1e-6);
    assert!((v["phase_margin"].as_f64().unwrap() - 50.0).abs() < 1e-6);
    // text output names the same fields
    let out = cefas()
        .args(["pid", "tune", m.to_str().unwrap(), "--type", "pidf"])
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && s.contains("kp") && s.contains("phase_margin") && s.contains("stable"),
        "{s}"
    );
}

#[test]
fn eval_reports_the_thesis_table_5_2_rows() {
    let d = tempfile::tempdir().unwrap();
    let m = model(&d, "tf21.json", &[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8]);
    let v = json_out(&[
        "pid",
        "eval",
        m.to_str().unwrap(),
        "--kp",
        "1.6e-7",
        "--ki",
        "3.2e-8",
        "--kd",
        "-6.1e-8",
        "--n",
        "1",
        "--json",
    ]);
    assert_eq!(v["stable"], Value::Bool(true));
    let si = &v["step_info"];
    assert!((si["rise_time"].as_f64().unwrap() - 1.44).abs() < 0.05, "{si}");
    assert!((si["settling_time"].as_f64().unwrap() - 12.4).abs() < 0.3, "{si}");
    assert!((si["overshoot"].as_f64().unwrap() - 13.2).abs() < 0.5, "{si}");
    assert!(v["margins"]["phase_margin"].as_f64().is_some());
    let m51 = model(
        &d,
        "tf051.json",
        &[7670.0, -1187.0],
        &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6],
    );
    let v = json_out(&[
        "pid",
        "eval",
        m51.to_str().unwrap(),
        "--kp",
        "-8.8e-9",
        "--ki",
        "-1.9e-10",
        "--json",
    ]);
    assert_eq!(v["stable"], Value::Bool(false));
    assert_eq!(v["step_info"], Value::Null);
}

#[test]
fn bad_input_exits_with_code_2() {
    let d = tempfile::tempdir().unwrap();
    let m = model(&d, "g.json", &[1.0], &[1.0, 1.0]);
    let out = cefas()
        .args(["pid", "tune", m.to_str().unwrap(), "--type", "pidx"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let out = cefas()
        .args(["pid", "tune", "/nonexistent/model.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = cefas()
        .args([
            "pid",
            "eval",
            m.to_str().unwrap(),
            "--kp",
            "1",
            "--kd",
            "1",
            "--n",
            "-3",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = cefas().args(["compare", "--format", "xml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn compare_prints_thesis_and_cefas_rows() {
    let v = json_out(&["compare", "--format", "json"]);
    let rows = v["rows"].as_array().unwrap();
    let find = |plant: &str, who: &str| {
        rows.iter()
            .find(|r| r["plant"] == plant && r["controller"].as_str().unwrap().starts_with(who))
            .unwrap_or_else(|| panic!("no row {plant}/{who}"))
    };
    for p in ["tf71", "tf21_sys"] {
        let t = find(p, "thesis");
        let c = find(p, "cefas");
        assert_eq!(t["stable"], Value::Bool(true));
        assert_eq!(c["stable"], Value::Bool(true));
        assert!(c["settling_time"].as_f64().unwrap() < t["settling_time"].as_f64().unwrap());
    }
    assert_eq!(find("tf051", "thesis")["stable"], Value::Bool(false));
    find("line (linearized)", "cefas");
    find("line (nonlinear)", "cefas");
    let out = cefas().args(["compare", "--format", "csv"]).output().unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.starts_with("plant,controller,kp,ki,kd,n,rise_time,settling_time,overshoot"),
        "{s}"
    );
    let out = cefas().args(["compare"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("| Model | Controller | Kp |"));
}
