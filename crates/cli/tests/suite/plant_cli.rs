//! `cefas model` and `cefas simulate line` end to end.

use serde_json::Value;

use crate::run_cefas as cefas;

fn json(args: &[&str]) -> Value {
    let (code, out, err) = cefas(args);
    assert_eq!(code, 0, "cefas {args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("cefas {args:?}: {e}\n{out}"))
}

#[test]
fn model_actuator_prints_tf_poles_ranks_pbh() {
    let v = json(&["model", "actuator", "--json"]);
    let pos = &v["transfer_functions"]["position"];
    assert_eq!(pos["den"].as_array().unwrap().len(), 8);
    assert_eq!(pos["num"].as_array().unwrap().len(), 2);
    assert_eq!(pos["poles"].as_array().unwrap().len(), 7);
    let z = pos["zeros"][0][0].as_f64().unwrap();
    assert!((z + 150.0).abs() < 1e-6, "{z}");
    assert_eq!(v["structure"]["minimal"], Value::Bool(true));
    assert!(v["structure"]["naive_observability"]["rank"].as_u64().unwrap() < 7);
    assert_eq!(v["structure"]["scaled_observability"]["rank"].as_u64().unwrap(), 7);
    let (code, text, _) = cefas(&["model", "actuator"]);
    assert_eq!(code, 0);
    assert!(
        text.contains("PBH") && text.contains("minimal (controllable and observable): true"),
        "{text}"
    );
    let r = json(&["model", "actuator-reduced", "--json"]);
    assert_eq!(
        r["transfer_functions"]["position"]["poles"].as_array().unwrap().len(),
        5
    );
}

#[test]
fn model_rolling_prints_every_quantity() {
    let v = json(&["model", "rolling", "--reduction", "0.005", "--json"]);
    for k in [
        "force_integrated",
        "force_closed_form",
        "torque",
        "power",
        "mean_pressure",
        "peak_pressure",
        "neutral_angle",
        "contact_length",
        "bite_angle",
        "strain",
        "flow_stress",
    ] {
        assert!(v[k].as_f64().is_some(), "missing {k}");
    }
    let f = v["force_integrated"].as_f64().unwrap();
    assert!(f > 1e6 && f < 2e6, "{f}");
    let (code, _, err) = cefas(&["model", "rolling", "--reduction", "0.02"]);
    assert_eq!(code, 2, "refused bite is an input error");
    assert!(err.contains("bite refused"), "{err}");
    let (code, _, err) = cefas(&["model", "rolling", "--reduction", "0.06"]);
    assert_eq!(code, 2);
    assert!(err.contains("reduction") && err.contains("0.06"), "{err}");
}

#[test]
fn bad_parameter_files_exit_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[rolling]\nfriction = -0.3\n").unwrap();
    let (code, _, err) = cefas(&["model", "rolling", "--params", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("rolling.friction") && err.contains("-0.3"), "{err}");
    std::fs::write(&p, "[rolling]\nfrict = 0.3\n").unwrap();
    let (code, _, err) = cefas(&["model", "actuator", "--config", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("frict"), "{err}");
}

#[test]
fn model_line_trims_and_linearizes() {
    let v = json(&["model", "line", "--target", "200", "--json"]);
    assert!((v["trim"]["output"].as_f64().unwrap() - 200.0).abs() < 1e-6);
    assert_eq!(v["trim"]["voltage"].as_f64().unwrap(), 0.0);
    assert_eq!(v["transfer_function"]["poles"].as_array().unwrap().len(), 7);
}

#[test]
fn simulate_line_step_and_profile() {
    let v = json(&[
        "simulate",
        "line",
        "--step",
        "1",
        "--duration",
        "2",
        "--initial-position",
        "0.001",
        "--json",
    ]);
    let t = &v["trajectory"];
    let x: Vec<f64> = t["position_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(x.len(), 21);
    assert!(x[20] > x[0] + 0.004, "ramp: {x:?}");
    let p: Vec<f64> = t["mean_pressure"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(p[20] > p[0] && p[0] > 100.0, "{p:?}");
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("u.csv");
    std::fs::write(&f, "time_s,voltage_v\n0,4\n0.5,-20\n1.0,0\n").unwrap();
    let (code, out, err) = cefas(&["simulate", "line", "--voltage-profile", f.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].starts_with("time_s,voltage_v,position_m"));
    assert_eq!(lines.len(), 1 + 12);
    for l in &lines[1..] {
        let c: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
        assert!(c[1].abs() <= 10.0, "voltage limit: {l}");
        assert!((0.0..=0.1524).contains(&c[2]), "stroke: {l}");
    }
    // Driving past the largest draft stops the run and says so.
    let v = json(&["simulate", "line", "--step", "20", "--duration", "1", "--json"]);
    assert!(
        v["stopped"].as_str().unwrap().contains("bite refused"),
        "{}",
        v["stopped"]
    );
    let (code, _, _) = cefas(&["simulate", "line"]);
    assert_eq!(code, 2);
}
