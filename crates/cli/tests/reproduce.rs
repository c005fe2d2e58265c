//! `cefas reproduce --quick`: the report is complete, every figure is a valid SVG with axes and data, the CSV
//! tables hold the values the library computes, and bad scenario files are rejected with exit code 2.

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use cefas_lti::Tf;

fn cefas() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cefas"))
}

struct Run {
    dir: tempfile::TempDir,
    summary: serde_json::Value,
}

/// One quick run shared by the tests of this file.
fn quick_run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let o = cefas()
            .args(["reproduce", "--quick", "--json", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "reproduce failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        Run { dir, summary }
    })
}

fn sections(run: &Run) -> &Vec<serde_json::Value> {
    run.summary["sections"].as_array().unwrap()
}

fn max_polyline_points(svg: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|s| s.split("points=\"").nth(1))
        .map(|s| s.split('"').next().unwrap_or("").split_whitespace().count())
        .max()
        .unwrap_or(0)
}

fn read_csv(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            assert_eq!(rec.len(), header.len(), "{}: ragged row", path.display());
            header.iter().cloned().zip(rec.iter().map(str::to_string)).collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    let s = row.get(key).unwrap_or_else(|| panic!("no column {key:?} in {row:?}"));
    s.parse()
        .unwrap_or_else(|_| panic!("column {key:?}: {s:?} is not a number"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn report_has_every_section_and_no_failure() {
    let run = quick_run();
    let index = std::fs::read_to_string(run.dir.path().join("index.html")).unwrap();
    assert!(index.starts_with("<!DOCTYPE html>"));
    assert!(index.trim_end().ends_with("</html>"));
    let ids: Vec<&str> = sections(run).iter().map(|s| s["id"].as_str().unwrap()).collect();
    for id in [
        "actuator",
        "prbs",
        "line",
        "identification",
        "models",
        "pid",
        "lqg",
        "impulse",
        "tf051",
        "rl",
        "comparison",
    ] {
        assert!(ids.contains(&id), "section {id} missing");
        assert!(index.contains(&format!("id=\"{id}\"")), "section {id} not in the page");
    }
    for s in sections(run) {
        assert_ne!(s["status"], "failed", "section {} failed: {}", s["id"], s["detail"]);
    }
    // sections that need no crate beyond cefas-lti are always computed
    for id in ["actuator", "models", "pid", "lqg", "impulse", "tf051"] {
        let s = sections(run).iter().find(|s| s["id"] == id).unwrap();
        assert_eq!(s["status"], "computed", "{id}: {}", s["detail"]);
    }
}

#[test]
fn every_figure_is_a_valid_svg_with_axes_and_data() {
    let run = quick_run();
    let mut n_fig = 0;
    for s in sections(run).iter().filter(|s| s["status"] == "computed") {
        for f in s["detail"]["figures"].as_array().unwrap() {
            let rel = f.as_str().unwrap();
            let path = run.dir.path().join(rel);
            let svg = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{rel}: {e}"));
            assert!(
                svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
                "{rel}: not a complete SVG"
            );
            // axes: tick labels and axis descriptions
            assert!(svg.matches("<text").count() >= 10, "{rel}: too few text elements");
            assert!(
                svg.contains("axis") || svg.contains("time (s)") || svg.contains("(rad/s)"),
                "{rel}: no axis label"
            );
            // data: a long polyline, or markers (pole-zero maps)
            let pts = max_polyline_points(&svg);
            let markers = svg.matches("<circle").count() + svg.matches("<line").count();
            assert!(
                pts >= 20 || markers >= 4,
                "{rel}: no data drawn ({pts} points, {markers} markers)"
            );
            let png = std::fs::read(path.with_extension("png")).unwrap();
            assert!(
                png.starts_with(b"\x89PNG\r\n\x1a\n"),
                "{rel}: PNG copy missing or invalid"
            );
            n_fig += 1;
        }
    }
    assert!(n_fig >= 5, "only {n_fig} figures");
}

fn thesis_tf(name: &str) -> Tf {
    match name {
        "tf051" => Tf::new(&[7670.0, -1187.0], &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6]).unwrap(),
        "tf71" => Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]).unwrap(),
        "tf21_sys" => Tf::new(&[7.5e6, 4.6e6], &[1.0, 0.75, 7.4e-8]).unwrap(),
        "tf71_LA" => Tf::new(&[7821.0, -226.5], &[1.0, 0.6, 0.28, 0.08, 0.02, 0.002, 9e-6, 1.5e-6]).unwrap(),
        other => panic!("unknown model {other}"),
    }
}

#[test]
fn model_table_holds_the_library_poles() {
    let run = quick_run();
    let rows = read_csv(&run.dir.path().join("tables/models_poles.csv"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let tf = thesis_tf(&r["model"]);
        let max_re = tf
            .poles()
            .unwrap()
            .iter()
            .map(|p| p.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            close(num(r, "max Re(pole)"), max_re, 1e-9),
            "{}: {} vs {max_re}",
            r["model"],
            r["max Re(pole)"]
        );
        assert_eq!(r["stable (cefas)"], if max_re < 0.0 { "yes" } else { "no" });
    }
    // the thesis facts: tf051 and tf71_LA are unstable as printed
    let by: HashMap<_, _> = rows.iter().map(|r| (r["model"].clone(), r)).collect();
    assert_eq!(by["tf051"]["stable (cefas)"], "no");
    assert_eq!(by["tf71"]["stable (cefas)"], "yes");
}

#[test]
fn tf051_table_counts_rhp_poles_and_distance_to_critical_point() {
    let run = quick_run();
    let rows = read_csv(&run.dir.path().join("tables/tf051_stability.csv"));
    assert_eq!(rows.len(), 2);
    let tf = thesis_tf("tf051");
    let rhp = tf.poles().unwrap().iter().filter(|p| p.re > 0.0).count() as f64;
    for r in &rows {
        assert_eq!(num(r, "open-loop poles in RHP"), rhp);
        let l = if r["loop"] == "tf051" { tf.clone() } else { tf.neg() };
        let m = cefas_lti::response::margins::margins_tf(&l).unwrap();
        let all = cefas_lti::response::margins::all_margins_tf(&l).unwrap();
        for (col, v) in [
            ("gain margin", m.gain_margin),
            ("phase margin (deg)", m.phase_margin),
            ("stability margin min |1 + L|", m.stability_margin),
            ("at ω (rad/s)", m.sm_frequency),
        ] {
            let got = num(r, col);
            assert!(
                got == v || close(got, v, 1e-12) || (got.is_nan() && v.is_nan()),
                "{}: {col} {got} vs {v}",
                r["loop"]
            );
        }
        assert_eq!(
            r["closed-loop stable"],
            if all.closed_loop_stable { "yes" } else { "no" }
        );
    }
}

fn run_with_config(body: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("scenario.toml");
    std::fs::write(&cfg, body).unwrap();
    let o = cefas()
        .args(["reproduce", "--quick", "--no-progress", "--only", "models", "--out"])
        .arg(dir.path().join("r"))
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).to_string())
}

#[test]
fn bad_scenarios_exit_2_naming_the_key() {
    let (code, err) = run_with_config("[models]\nimpulse_tfinal = 10\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("impulse_tfinal"), "{err}");

    let (code, err) = run_with_config("seeed = 3\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("seeed"), "{err}");

    let (code, err) = run_with_config("seed = \"three\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("seed"), "{err}");

    let (code, err) = run_with_config("[actuator]\nt_final = -1.0\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("actuator.t_final"), "{err}");

    let (code, err) = run_with_config("[actuator]\nstep_voltage = 50.0\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("actuator.step_voltage"), "{err}");

    let (code, err) = run_with_config("[models]\nimpulse_points = 3\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("models.impulse_points"), "{err}");
}

#[test]
fn a_good_scenario_overrides_defaults() {
    let (code, err) = run_with_config("seed = 7\n[models]\nimpulse_t_final = 100.0\n");
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn table_5_2_holds_the_library_step_info() {
    use cefas_control::sim::closed_loop_step_info;
    use cefas_control::PidGains;
    let run = quick_run();
    let rows = read_csv(&run.dir.path().join("tables/table5_2.csv"));
    assert_eq!(rows.len(), 3);
    for r in &rows {
        let g = PidGains::with_n(num(r, "Kp"), num(r, "Ki"), num(r, "Kd"), num(r, "N")).unwrap();
        let si = closed_loop_step_info(&thesis_tf(&r["model"]), &g, 20001).unwrap();
        match si {
            Some(si) => {
                assert!(
                    close(num(r, "rise time (s) cefas"), si.rise_time, 1e-9),
                    "{}",
                    r["model"]
                );
                assert!(
                    close(num(r, "settling time (s) cefas"), si.settling_time, 1e-9),
                    "{}",
                    r["model"]
                );
                assert!(
                    close(num(r, "overshoot (%) cefas"), si.overshoot, 1e-9),
                    "{}",
                    r["model"]
                );
                assert_eq!(r["stability cefas"], "Stable");
            }
            None => {
                assert_eq!(r["stability cefas"], "Unstable");
                assert_eq!(r["model"], "tf051");
            }
        }
    }
    // the thesis' own numbers within rounding (model-notes.md)
    let by: HashMap<_, _> = rows.iter().map(|r| (r["model"].clone(), r)).collect();
    assert!((num(by["tf21_sys"], "rise time (s) cefas") - 1.44).abs() < 0.05);
    assert!((num(by["tf71"], "settling time (s) cefas") - 574.0).abs() < 10.0);
}

#[test]
fn lqg_table_shows_thesis_error_and_tracking_fix() {
    let run = quick_run();
    let rows = read_csv(&run.dir.path().join("tables/lqg.csv"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let e = num(r, "steady-state error").abs();
        assert!(num(r, "max Re(closed-loop pole)") < 0.0);
        if r["controller"].starts_with("tracking") {
            assert!(e < 1e-6, "{}: {e}", r["plant"]);
        } else {
            assert!(e > 1e-2, "{}: {e}", r["plant"]);
        }
    }
}

#[test]
fn actuator_table_holds_the_plant_model() {
    let run = quick_run();
    let rows = read_csv(&run.dir.path().join("tables/actuator_poles.csv"));
    let act = cefas_plant::actuator::Actuator::full(&cefas_plant::params::ActuatorParams::default()).unwrap();
    assert_eq!(rows.iter().filter(|r| r["quantity"] == "pole").count(), 7);
    let slope = rows.iter().find(|r| r["quantity"] == "ramp slope (m/s per V)").unwrap();
    assert!(close(num(slope, "value"), act.ramp_slope(), 1e-12));
    let sim = rows
        .iter()
        .find(|r| r["quantity"].starts_with("simulated slope"))
        .unwrap();
    assert!(close(num(sim, "value"), act.ramp_slope(), 0.05));
}
