//! `cefas lti analyze|step|impulse|bode` run as the built binary: JSON fields, CSV, input errors (exit 2).

use std::path::PathBuf;

use serde_json::Value;

fn write(dir: &tempfile::TempDir, name: &str, body: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, body).unwrap();
    p
}

use crate::run_cefas as cefas;

fn json(s: &str) -> Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

#[test]
fn analyze_tf71_reports_the_thesis_facts() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(
        &dir,
        "tf71.json",
        r#"{"tf": {"num": [1625, -1295], "den": [1, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]}, "ts": null}"#,
    );
    let (code, out, err) = cefas(&["lti", "analyze", m.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    for key in [
        "poles",
        "zeros",
        "dc_gain",
        "stable",
        "controllable",
        "observable",
        "ctrb_rank",
        "obsv_rank",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["poles"].as_array().unwrap().len(), 7);
    let z = &v["zeros"][0];
    assert!((z[0].as_f64().unwrap() - 1295.0 / 1625.0).abs() < 1e-12 && z[1].as_f64().unwrap() == 0.0);
    assert!((v["dc_gain"].as_f64().unwrap() - (-1295.0 / 2.02e-4)).abs() < 1e-6 * 6.4e6);
    assert_eq!(v["stable"], true);
    assert_eq!(v["controllable"], true);
    // Margins as python-control's stability_margins gives them (tests/data/response_margins.json).
    let mg = &v["margins"];
    assert!((mg["gain_margin"].as_f64().unwrap() / 3.866731447124635e-05 - 1.0).abs() < 1e-6);
    assert!((mg["phase_margin"].as_f64().unwrap() / 36.37094586911701 - 1.0).abs() < 1e-6);
    assert!((mg["gm_frequency"].as_f64().unwrap() / 0.5587811775751301 - 1.0).abs() < 1e-6);
    assert!((mg["pm_frequency"].as_f64().unwrap() / 3.508137641484184 - 1.0).abs() < 1e-6);
    let si = &v["step_info"];
    for key in [
        "rise_time",
        "settling_time",
        "settling_min",
        "settling_max",
        "overshoot",
        "undershoot",
        "peak",
        "peak_time",
    ] {
        assert!(si.get(key).is_some(), "missing step_info.{key}");
    }
}

#[test]
fn analyze_state_space_and_nulls() {
    let dir = tempfile::tempdir().unwrap();
    // Unstable: step_info is all "nan"; 1/(s - 1) has L(0) = -1: GM 1 and a gain crossover at w = 0 (PM 0 there,
    // counted by the one margin routine, `AllMargins::minimum_with_endpoints`; it was null before issue 18).
    let m = write(
        &dir,
        "u.json",
        r#"{"ss": {"a": [[1]], "b": [[1]], "c": [[1]], "d": [[0]]}, "ts": null}"#,
    );
    let (code, out, err) = cefas(&["lti", "analyze", m.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["stable"], false);
    assert!(v["step_info"]["rise_time"] == "nan" && v["step_info"]["peak"] == "nan");
    assert!(v["margins"]["phase_margin"] == 0.0 && v["margins"]["pm_frequency"] == 0.0);
    assert_eq!(v["ctrb_rank"], 1);
    // MIMO: no step_info/margins, dc_gain as a matrix.
    let m = write(
        &dir,
        "mimo.json",
        r#"{"ss": {"a": [[-1, 0], [0, -2]], "b": [[1, 0], [0, 1]], "c": [[1, 0], [0, 1]], "d": [[0, 0], [0, 0]]}, "ts": null}"#,
    );
    let (code, out, _) = cefas(&["lti", "analyze", m.to_str().unwrap()]);
    assert_eq!(code, 0);
    let v = json(&out);
    assert!(v.get("step_info").is_none());
    assert!((v["dc_gain"][1][1].as_f64().unwrap() - 0.5).abs() < 1e-15);
}

#[test]
fn malformed_model_is_an_input_error_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(&dir, "bad.json", r#"{"tf": {"num": [1], "den": "x"}, "ts": null}"#);
    let (code, _, err) = cefas(&["lti", "analyze", m.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("den"), "{err}");
    let (code, _, _) = cefas(&["lti", "step", dir.path().join("missing.json").to_str().unwrap()]);
    assert_eq!(code, 2);
    let good = write(&dir, "g.json", r#"{"tf": {"num": [1], "den": [1, 1]}, "ts": null}"#);
    let (code, _, err) = cefas(&["lti", "step", good.to_str().unwrap(), "--dt=-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--dt"));
}

#[test]
fn step_impulse_bode_json_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(&dir, "lag.json", r#"{"tf": {"num": [2], "den": [1, 1]}, "ts": null}"#);
    let p = m.to_str().unwrap();
    let (code, out, err) = cefas(&["lti", "step", p, "--t-final", "5", "--dt", "0.01"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let t = v["t"].as_array().unwrap();
    assert_eq!(t.len(), 501);
    let y = v["y"][0][0].as_array().unwrap();
    let k = 100; // t = 1
    assert!((y[k].as_f64().unwrap() - 2.0 * (1.0 - (-1f64).exp())).abs() < 1e-12);
    let (code, out, _) = cefas(&["lti", "impulse", p, "--t-final", "1", "--dt", "0.5", "--csv"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "t,y0_u0");
    assert_eq!(lines.len(), 4);
    let last: Vec<f64> = lines[3].split(',').map(|s| s.parse().unwrap()).collect();
    assert!((last[1] - 2.0 * (-1f64).exp()).abs() < 1e-12);
    let (code, out, _) = cefas(&["lti", "bode", p, "--w-min", "0.1", "--w-max", "10", "--points", "3"]);
    assert_eq!(code, 0);
    let v = json(&out);
    let mag = v["channels"][0]["mag"].as_array().unwrap();
    assert!((mag[1].as_f64().unwrap() - 2.0 / 2f64.sqrt()).abs() < 1e-12);
    assert!((v["channels"][0]["phase_deg"][1].as_f64().unwrap() + 45.0).abs() < 1e-12);
    let (code, out, _) = cefas(&["lti", "bode", p, "--csv", "--points", "10"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("w,mag_y0_u0,phase_deg_y0_u0"));
}
