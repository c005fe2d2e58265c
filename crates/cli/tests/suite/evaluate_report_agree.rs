//! One question, one answer: `cefas evaluate` and the report's comparison section compute PID, LQG and the RL
//! policy on tf21_sys and tf71 through the same closed loop, and print the same figures for the same
//! references and seed (1e-9 relative).

use std::collections::HashMap;

use crate::cefas_command as cefas;

/// Equal to 1e-9 relative; `cefas evaluate`'s JSON writes a non-finite figure as `null` (read here as NaN),
/// which matches any non-finite value of the report's CSV (`inf`, `NaN`).
fn close(a: f64, b: f64) -> bool {
    (!a.is_finite() && !b.is_finite() && (a.is_nan() || b.is_nan() || a == b))
        || a == b
        || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

#[test]
fn evaluate_and_the_report_comparison_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let o = cefas()
        .args([
            "reproduce",
            "--quick",
            "--only",
            "rl,comparison",
            "--no-progress",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // the report's comparison table: (plant, controller) -> row
    let mut rd = csv::Reader::from_path(out.join("tables/comparison.csv")).unwrap();
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut rows: HashMap<(String, String), Vec<String>> = HashMap::new();
    for r in rd.records() {
        let r = r.unwrap();
        rows.insert(
            (r[0].to_string(), r[1].to_string()),
            r.iter().map(String::from).collect(),
        );
    }
    let num = |s: &str| -> f64 {
        match s {
            "NaN" => f64::NAN,
            "inf" => f64::INFINITY,
            _ => s.parse().unwrap(),
        }
    };
    for plant in ["tf21_sys", "tf71"] {
        let o = cefas()
            .args([
                "evaluate",
                "--plant",
                plant,
                "--references",
                "5",
                "--seed",
                "2024",
                "--json",
                "--policy",
            ])
            .arg(out.join("rl"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let ctrls = v["controllers"].as_array().unwrap();
        assert_eq!(ctrls.len(), 3, "{plant}: policy, PID and LQG");
        for c in ctrls {
            let name = c["label"].as_str().unwrap();
            let row = rows
                .get(&(plant.to_string(), name.to_string()))
                .unwrap_or_else(|| panic!("no report row {plant}/{name}"));
            let s = &c["summary"];
            let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
            for (json_key, csv_col) in [
                ("mean_steady_state_error_pct", "mean steady-state error (%)"),
                ("max_steady_state_error_pct", "max steady-state error (%)"),
                ("mean_iae", "mean IAE (MPa s)"),
                ("mean_overshoot_pct", "mean overshoot (%)"),
            ] {
                let (a, b) = (f(json_key), num(&row[col(csv_col)]));
                assert!(close(a, b), "{plant}/{name} {json_key}: evaluate {a} vs report {b}");
            }
            for (json_key, csv_col) in [
                ("terminations", "terminations"),
                ("settled", "settled"),
                ("references", "references"),
            ] {
                assert_eq!(
                    s[json_key].as_f64().unwrap(),
                    num(&row[col(csv_col)]),
                    "{plant}/{name} {json_key}"
                );
            }
            assert_eq!(num(&row[col("horizon (s)")]), v["horizon_s"].as_f64().unwrap());
        }
    }
}
