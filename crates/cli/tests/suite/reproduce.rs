//! `cefas reproduce --quick`: the report is complete, every figure is a valid SVG with axes and data, the CSV
//! tables hold the values the library computes, and bad scenario files are rejected with exit code 2.

use std::collections::HashMap;
use std::path::Path;
use std::sync::OnceLock;

use cefas_lti::Tf;

use crate::cefas_command as cefas;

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
                svg.contains("axis")
                    || svg.contains("time (s)")
                    || svg.contains("(rad/s)")
                    || svg.contains("episode")
                    || svg.contains("(mm)")
                    || svg.contains("(rad)"),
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
        // the global minimum of |1 + L| (issue 16: the smallest interior local minimum missed end points)
        let (sm, sm_w) = cefas_lti::response::margins::global_stability_margin_tf(&l).unwrap();
        for (col, v) in [
            ("gain margin", m.gain_margin),
            ("phase margin (deg)", m.phase_margin),
            ("stability margin min |1 + L|", sm),
            ("at ω (rad/s)", sm_w),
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
fn a_scenario_sets_the_rl_episodes_and_references() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("scenario.toml");
    std::fs::write(&cfg, "[rl]\nepisodes = 2\nreferences = 2\nseed = 5\n").unwrap();
    let out = dir.path().join("r");
    let o = cefas()
        .args(["reproduce", "--no-progress", "--only", "rl", "--out"])
        .arg(&out)
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read_csv(&out.join("tables/rl_training.csv")).len(), 2);
    assert_eq!(read_csv(&out.join("tables/rl_evaluation.csv")).len(), 2);
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("rl/config.json")).unwrap()).unwrap();
    assert_eq!(c["seed"], 5);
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

// ---------------------------------------------------------------------------------------------------------------
// The sections built on cefas-sysid, cefas-plant, cefas-control and cefas-rl
// ---------------------------------------------------------------------------------------------------------------

fn figure_list(run: &Run) -> Vec<String> {
    sections(run)
        .iter()
        .flat_map(|s| {
            s["detail"]["figures"]
                .as_array()
                .cloned()
                .unwrap_or_default()
                .into_iter()
                .map(|f| f.as_str().unwrap().to_string())
        })
        .collect()
}

#[test]
fn no_section_is_pending_and_every_thesis_figure_is_drawn() {
    let run = quick_run();
    for s in sections(run) {
        assert_eq!(s["status"], "computed", "{}: {}", s["id"], s["detail"]);
    }
    let figs = figure_list(run);
    for stem in [
        "fig3_7_actuator_step",
        "fig3_9_prbs_actuator",
        "fig3_10_line_pressure",
        "fig3_11_compare_data00",
        "fig3_12_compare_data",
        "fig3_13_crossval_data",
        "fig3_14_crossval_data00",
        "fig3_15_best_candidates",
        "fig4_1_pzmap_actuator",
        "fig4_2_pzmap_identified",
        "fig4_4_pid_line",
        "fig4_9_lqg_tf71",
        "fig4_10_lqg_tf051",
        "fig5_1_line_models",
        "fig5_2_impulse",
        "rl_training_curve",
        "fig5_4_5_rl_during_training",
        "fig5_6_rl_final",
        "comparison_steps",
    ] {
        assert!(
            figs.iter().any(|f| f == &format!("figures/{stem}.svg")),
            "figure {stem} missing from {figs:?}"
        );
    }
    for t in [
        "prbs",
        "line_pressure",
        "identification",
        "table3_4",
        "table5_1",
        "table5_2_line",
        "rl_training",
        "rl_evaluation",
        "comparison",
        "comparison_pid",
    ] {
        let p = run.dir.path().join(format!("tables/{t}.csv"));
        assert!(!read_csv(&p).is_empty(), "table {t} empty");
    }
}

/// The script B.3/B.4 experiment recomputed here with the library: PRBS (seed 2024, the scenario's default),
/// actuator from rest, the flipped input applied, movement scaled onto half the largest draft, pressures.
struct Experiment {
    u: Vec<f64>,
    u_applied: Vec<f64>,
    x: Vec<f64>,
    p_mean: Vec<f64>,
    p_peak: Vec<f64>,
}

fn run_line(u_applied: &[f64]) -> Experiment {
    use cefas_lti::Plant;
    let p = cefas_plant::params::PlantParams::default();
    let mut act =
        cefas_plant::actuator::ActuatorPlant::new(cefas_plant::actuator::Actuator::full(&p.actuator).unwrap(), 0.0)
            .unwrap();
    let rolling = cefas_plant::rolling::RollingModel::new(p.rolling.clone()).unwrap();
    let gain = 0.5 * rolling.max_draft() / p.actuator.stroke_m;
    let mut e = Experiment {
        u: vec![],
        u_applied: vec![],
        x: vec![],
        p_mean: vec![],
        p_peak: vec![],
    };
    let mut y = [0.0; 3];
    for &uk in u_applied {
        act.output(&mut y);
        let s = rolling
            .solve_exit(p.rolling.entry_thickness_m - gain * y[0].max(0.0))
            .unwrap();
        e.x.push(y[0]);
        e.p_mean.push(s.mean_pressure);
        e.p_peak.push(s.peak_pressure);
        act.step(&[uk], 0.1).unwrap();
        e.u_applied.push(act.applied_voltage());
    }
    e
}

fn b3_experiment() -> Experiment {
    use rand::SeedableRng;
    let sig = cefas_sysid::input::B3Preset::default()
        .generate(&mut rand_chacha::ChaCha8Rng::seed_from_u64(2024))
        .unwrap();
    let mut e = run_line(&sig.u_applied);
    e.u = sig.u;
    e
}

#[test]
fn prbs_and_line_tables_hold_the_simulated_experiment() {
    let run = quick_run();
    let e = b3_experiment();
    let rows = read_csv(&run.dir.path().join("tables/prbs.csv"));
    let get = |q: &str| num(rows.iter().find(|r| r["quantity"] == q).unwrap(), "cefas");
    assert_eq!(get("samples"), 1001.0);
    let xmax = e.x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(close(get("largest movement (m)"), xmax, 1e-12));
    assert!(xmax <= 0.1524 + 1e-12 && e.x.iter().all(|x| *x >= -1e-12));
    let low = e.x.iter().filter(|x| **x <= 1e-9).count() as f64;
    assert_eq!(get("samples on the lower stop"), low);
    let rows = read_csv(&run.dir.path().join("tables/line_pressure.csv"));
    let peak = rows.iter().find(|r| r["zone"] == "(0,0)").unwrap();
    let pmax = e.p_peak.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(close(num(peak, "max (Pa)"), pmax, 1e-12));
    let mean = rows.iter().find(|r| r["zone"] == "(−1.25,0)").unwrap();
    let m = e.p_mean.iter().sum::<f64>() / e.p_mean.len() as f64;
    assert!(close(num(mean, "mean (Pa)"), m, 1e-12));
}

#[test]
fn table_3_4_holds_the_library_estimate_of_tf051() {
    use cefas_sysid::compare::compare_tf;
    use cefas_sysid::tfest::{tfest, InitialCondition, TfestOptions};
    let run = quick_run();
    let e = b3_experiment();
    let d00 = cefas_sysid::IdData::siso(e.p_peak.clone(), e.u.clone(), 0.1).unwrap();
    let d = cefas_sysid::IdData::siso(e.p_mean.clone(), e.u.clone(), 0.1).unwrap();
    let (est, val00, val) = (
        d00.slice(0..801).unwrap(),
        d00.slice(801..1001).unwrap(),
        d.slice(801..1001).unwrap(),
    );
    let opts = TfestOptions {
        enforce_stability: true,
        ..TfestOptions::default()
    };
    let m = tfest(&est, 5, 1, &opts).unwrap();
    let rows = read_csv(&run.dir.path().join("tables/table3_4.csv"));
    let r = rows.iter().find(|r| r["model"] == "tf051").expect("tf051 row");
    assert_eq!(num(r, "fit estimation (%) thesis"), 24.51);
    assert_eq!(num(r, "FPE thesis"), 1.44e14);
    assert!(
        close(num(r, "fit estimation (%) cefas"), m.metrics.fit, 1e-6),
        "{r:?} vs {}",
        m.metrics.fit
    );
    assert!(close(num(r, "MSE cefas"), m.metrics.mse, 1e-6));
    assert!(close(num(r, "FPE cefas"), m.metrics.fpe, 1e-6));
    let np = m.params.len();
    let v = compare_tf(&m.model, m.delay, &val, InitialCondition::Estimate, np).unwrap();
    let v00 = compare_tf(&m.model, m.delay, &val00, InitialCondition::Estimate, np).unwrap();
    assert!(close(num(r, "fit data_val (%) cefas"), v.metrics.fit, 1e-6));
    assert!(close(num(r, "fit data00_val (%) cefas"), v00.metrics.fit, 1e-6));
    // the transfer functions side by side, with the DC gains
    let tfs = read_csv(&run.dir.path().join("tables/identified_tfs.csv"));
    assert_eq!(tfs.len(), 4);
    let r = tfs.iter().find(|r| r["model"] == "tf051").unwrap();
    let dc = |n: &[f64], d: &[f64]| n[n.len() - 1] / d[d.len() - 1];
    assert!(close(
        num(r, "DC gain cefas (Pa/V)"),
        dc(m.model.num(), m.model.den()),
        1e-6
    ));
    assert!(close(num(r, "DC gain thesis (Pa/V)"), -1187.0 / 7.5e-6, 1e-12));
    // every model of script B.5 is in the sweep table
    let sweep = read_csv(&run.dir.path().join("tables/identification.csv"));
    assert_eq!(sweep.len(), 10, "{sweep:?}");
    let rows = read_csv(&run.dir.path().join("tables/table3_4.csv"));
    assert_eq!(rows.len(), 2);
}

#[test]
fn table_5_1_holds_the_library_fit_of_tf21_sys() {
    use cefas_sysid::compare::compare_tf;
    use cefas_sysid::input::{multisine, rbs, InputOptions, SineData};
    use cefas_sysid::tfest::{tfest, InitialCondition, TfestOptions};
    use rand::SeedableRng;
    let run = quick_run();
    let e = b3_experiment();
    let est = cefas_sysid::IdData::siso(e.p_mean.clone(), e.u_applied.clone(), 0.1).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2025);
    let per_u = multisine(
        &InputOptions {
            period: 500,
            n_periods: 2,
            band: [0.0, 1.0],
            range: [-10.0, 10.0],
        },
        &SineData {
            n_sinusoids: 12,
            n_trials: 15,
            grid_skip: 2,
        },
        &mut rng,
    )
    .unwrap()
    .u;
    let non_u = rbs(&InputOptions::new(1000), &mut rng).unwrap();
    let per = run_line(&per_u);
    let non = run_line(&non_u);
    let per = cefas_sysid::IdData::siso(per.p_mean, per.u_applied, 0.1).unwrap();
    let non = cefas_sysid::IdData::siso(non.p_mean, non.u_applied, 0.1).unwrap();
    let opts = TfestOptions {
        enforce_stability: true,
        ..TfestOptions::default()
    };
    let m = tfest(&est, 2, 1, &opts).unwrap();
    let cp = compare_tf(&m.model, m.delay, &per, InitialCondition::Estimate, 4).unwrap();
    let cn = compare_tf(&m.model, m.delay, &non, InitialCondition::Estimate, 4).unwrap();
    let rows = read_csv(&run.dir.path().join("tables/table5_1.csv"));
    let r = rows.iter().find(|r| r["model"] == "tf21_sys").unwrap();
    assert_eq!(num(r, "fit periodic (%) thesis"), 61.75);
    assert_eq!(num(r, "fit non-periodic (%) thesis"), 39.93);
    assert!(close(num(r, "fit estimation (%) cefas"), m.metrics.fit, 1e-6));
    assert!(close(num(r, "fit periodic (%) cefas"), cp.metrics.fit, 1e-6));
    assert!(close(num(r, "fit non-periodic (%) cefas"), cn.metrics.fit, 1e-6));
}

#[test]
fn rl_tables_hold_the_written_policy_and_its_evaluation() {
    use cefas_lti::{convert::tf2ss, SsPlant};
    use cefas_rl::evaluate::{references, rollout};
    use rand::SeedableRng;
    let run = quick_run();
    let dir = run.dir.path().join("rl");
    let log = read_csv(&run.dir.path().join("tables/rl_training.csv"));
    assert_eq!(log.len(), 3, "quick run trains 3 episodes");
    let cfg: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("config.json")).unwrap()).unwrap();
    assert_eq!(cfg["plant"], "tf21_sys");
    assert_eq!(cfg["seed"], 1);
    let env: cefas_rl::EnvParams = serde_json::from_value(cfg["env"].clone()).unwrap();
    let policy: cefas_rl::Policy =
        serde_json::from_str(&std::fs::read_to_string(dir.join("policy.json")).unwrap()).unwrap();
    let mut plant = SsPlant::new(tf2ss(&thesis_tf("tf21_sys")).unwrap());
    let mut rt = cefas_rl::PolicyRuntime::new(policy.clone(), env.clone()).unwrap();
    let refs = references(&env, 5, &mut rand_chacha::ChaCha8Rng::seed_from_u64(2024));
    let rows = read_csv(&run.dir.path().join("tables/rl_evaluation.csv"));
    assert_eq!(rows.len(), 5);
    for (r, row) in refs.iter().zip(&rows) {
        let m = rollout(&mut plant, &mut rt, &env, *r, None)
            .unwrap()
            .tracking(0)
            .unwrap();
        assert!(close(num(row, "reference (MPa)"), *r, 1e-12));
        let got = num(row, "IAE (MPa s)");
        assert!(close(got, m.iae, 1e-9), "IAE {got} vs {}", m.iae);
        assert_eq!(row["terminated"], if m.terminated { "yes" } else { "no" });
    }
}

#[test]
fn comparison_has_pid_lqg_and_rl_for_every_identified_plant() {
    let run = quick_run();
    let rows = read_csv(&run.dir.path().join("tables/comparison.csv"));
    for plant in ["tf21_sys", "tf71", "tf051"] {
        for c in ["PID", "LQG", "RL (DDPG)"] {
            assert!(
                rows.iter().any(|r| r["plant"] == plant && r["controller"] == c),
                "{plant}/{c} missing"
            );
        }
    }
    // PID and LQG run on tf21_sys and track (no termination)
    for c in ["PID", "LQG"] {
        let r = rows
            .iter()
            .find(|r| r["plant"] == "tf21_sys" && r["controller"] == c)
            .unwrap();
        assert_eq!(num(r, "references"), 5.0);
        assert_eq!(num(r, "terminations"), 0.0, "{c} on tf21_sys: {r:?}");
    }
    // cefas compare's rows: table 5.2's tf21_sys row reproduced
    let pid = read_csv(&run.dir.path().join("tables/comparison_pid.csv"));
    let r = pid
        .iter()
        .find(|r| r["plant"] == "tf21_sys" && r["controller"] == "thesis")
        .unwrap();
    assert!((num(r, "rise time (s)") - 1.44).abs() < 0.05);
    let line = read_csv(&run.dir.path().join("tables/table5_2_line.csv"));
    assert_eq!(line.len(), 3, "thesis gains, cefas PIDF, thesis gains as run");
    assert!(close(num(&line[0], "Kp"), 6.6, 1e-12), "thesis gain ×1e6");
    // issue 16: the "as run" row (preset thesis-as-run, linearized at its trim) within 10 % of table 5.2 row 1
    let as_run = line.iter().find(|r| r["controller"].contains("as run")).unwrap();
    for (col, thesis) in [
        ("rise time (s) cefas", 0.03),
        ("settling time (s) cefas", 0.52),
        ("overshoot (%) cefas", 14.7),
    ] {
        let v = num(as_run, col);
        assert!(
            (v - thesis).abs() < 0.1 * thesis,
            "as run {col}: {v} vs thesis {thesis}"
        );
    }
    assert_eq!(as_run["stability cefas"], "Stable");
}

#[test]
fn bad_scenarios_of_the_new_sections_exit_2_naming_the_key() {
    for (body, key) in [
        (
            "[identification]\ndraft_fraction = 2.0\n",
            "identification.draft_fraction",
        ),
        (
            "[identification]\nestimation_samples = 5\n",
            "identification.estimation_samples",
        ),
        ("[identification]\nmax_iteration = 5\n", "max_iteration"),
        ("[rl]\nepisodes = 0\n", "rl.episodes"),
        ("[rl]\nseed = \"one\"\n", "seed"),
        ("[rl]\nepisode = 3\n", "episode"),
        ("[line_pid]\nts = -1.0\n", "line_pid.ts"),
        ("[line_pid]\nstep_percent = 0.0\n", "line_pid.step_percent"),
        ("[line_pid]\npressure = 1e6\n", "line_pid.pressure"),
    ] {
        let (code, err) = run_with_config(body);
        assert_eq!(code, Some(2), "{body}: {err}");
        assert!(err.contains(key), "{body}: {err}");
    }
}
