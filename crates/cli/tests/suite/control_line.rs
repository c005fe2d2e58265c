//! `cefas control line` end to end (issue 15): the JSON fields of a closed loop on the dynamic line, and
//! refused inputs naming what is wrong.

use serde_json::Value;

use crate::run_cefas as cefas;

#[test]
fn control_line_prints_the_issue_fields() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("short.toml");
    // a short run keeps the test fast (the figures are the library's, checked in cefas-thesis)
    std::fs::write(&cfg, "[scenario]\npressure_step_duration_s = 2.0\n").unwrap();
    let cfg = cfg.to_str().unwrap();
    for controller in ["mpc", "lqg"] {
        let args = [
            "control",
            "line",
            "--controller",
            controller,
            "--scenario",
            "pressure-step",
            "--config",
            cfg,
            "--json",
        ];
        let (code, out, err) = cefas(&args);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        for o in ["pressure_pa", "t_gap_k"] {
            for f in [
                "settling_time_s",
                "overshoot_pct",
                "iae",
                "max_deviation",
                "final_error_pct",
            ] {
                assert!(
                    v["outputs"][o].get(f).is_some(),
                    "{controller}: outputs.{o}.{f} missing: {out}"
                );
            }
            assert!(v["outputs"][o]["iae"].as_f64().unwrap() > 0.0);
        }
        for f in ["constraint_violations", "max_solve_time_s", "mean_solve_time_s"] {
            assert!(v.get(f).is_some(), "{controller}: {f} missing");
        }
        assert_eq!(v["constraint_violations"].as_u64(), Some(0), "{controller}");
        assert_eq!(v["max_solve_time_s"].is_f64(), controller == "mpc", "{controller}");
        assert!(v.get("trajectory").is_none());
    }
    let (code, text, _) = cefas(&[
        "control",
        "line",
        "--controller",
        "pid",
        "--scenario",
        "pressure-step",
        "--config",
        cfg,
    ]);
    assert_eq!(code, 0);
    assert!(
        text.contains("pressure") && text.contains("hard-limit violations"),
        "{text}"
    );
}

#[test]
fn control_line_refuses_bad_names_and_keys() {
    let (code, _, err) = cefas(&["control", "line", "--controller", "hinf", "--scenario", "pressure-step"]);
    assert_eq!(code, 2);
    assert!(err.contains("--controller hinf"), "{err}");
    let (code, _, err) = cefas(&["control", "line", "--controller", "mpc", "--scenario", "bump"]);
    assert_eq!(code, 2);
    assert!(err.contains("speed-ramp"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    for (text, key) in [("[mpc]\nhorizon = 3\n", "horizon"), ("ts_s = -1\n", "ts_s")] {
        std::fs::write(&cfg, text).unwrap();
        let (code, _, err) = cefas(&[
            "control",
            "line",
            "--controller",
            "mpc",
            "--scenario",
            "pressure-step",
            "--config",
            cfg.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(key), "{err}");
    }
}

#[test]
fn control_line_rl_names_its_policy_and_refuses_a_missing_one() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("rl.toml");
    // no [rl] table: the default budget trained in place, named in the JSON
    std::fs::write(&cfg, "[scenario]\npressure_step_duration_s = 2.0\n").unwrap();
    let args = |cfg: &str| {
        [
            "control",
            "line",
            "--controller",
            "rl",
            "--scenario",
            "pressure-step",
            "--config",
            cfg,
            "--json",
        ]
        .map(String::from)
    };
    let a = args(cfg.to_str().unwrap());
    let (code, out, err) = cefas(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["controller"], "rl");
    assert_eq!(v["rl"]["episodes"].as_u64(), Some(20), "{out}");
    assert!(
        v["rl"]["policy"].is_null() && v["rl"]["trained_on"] == "dynamic_line_pressure",
        "{out}"
    );
    assert!(v["outputs"]["pressure_pa"]["iae"].is_f64(), "{out}");
    // what `cefas train --plant dynamic_line_pressure` writes, named by its directory
    let run = dir.path().join("run");
    let (code, _, err) = cefas(&[
        "train",
        "--plant",
        "dynamic_line_pressure",
        "--episodes",
        "2",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&cfg, format!("[rl]\npolicy = {:?}\n", run.to_str().unwrap())).unwrap();
    let (code, out, err) = cefas(
        &args(cfg.to_str().unwrap())
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["rl"]["policy"].as_str(), run.to_str(), "{out}");
    assert!(v["rl"]["episodes"].is_null(), "{out}");
    // `cefas evaluate` on the same run: the policy alone, PID and LQG named as not compared (no linear model)
    let (code, text, err) = cefas(&[
        "evaluate",
        "--plant",
        "dynamic_line_pressure",
        "--policy",
        run.to_str().unwrap(),
        "--references",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("ddpg") && text.contains("not compared: pid") && text.contains("not compared: lqg"),
        "{text}"
    );
    let missing = dir.path().join("no_such_run");
    std::fs::write(&cfg, format!("[rl]\npolicy = {:?}\n", missing.to_str().unwrap())).unwrap();
    let (code, _, err) = cefas(
        &args(cfg.to_str().unwrap())
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("rl.policy") && err.contains("no_such_run"), "{err}");
}

/// `--params`: the line's own parameters (the committed 20 V example), read and used (the loops' voltage limits
/// follow the actuator's), and a bad parameter file refused with exit 2 naming the field.
#[test]
fn control_line_runs_on_the_parameters_given() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let params = format!("{root}/examples/line_control/actuator_20v.toml");
    let mpc = format!("{root}/examples/line_control/mpc_20v.toml");
    let args = [
        "control",
        "line",
        "--controller",
        "mpc",
        "--scenario",
        "pressure-step",
        "--params",
        &params,
        "--config",
        &mpc,
        "--json",
    ];
    let (code, out, err) = cefas(&args);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["limits"]["voltage"], serde_json::json!([-20.0, 20.0]));
    let ts = v["outputs"]["pressure_pa"]["settling_time_s"].as_f64().unwrap();
    assert!(ts < 1.0, "{ts}");
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[actuator]\nvoltage_limit_v = -3\n").unwrap();
    let bad = bad.to_str().unwrap();
    let (code, _, err) = cefas(&[
        "control",
        "line",
        "--controller",
        "pid",
        "--scenario",
        "pressure-step",
        "--params",
        bad,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("actuator.voltage_limit_v") && err.contains("bad.toml"),
        "{err}"
    );
}
