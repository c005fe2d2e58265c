//! `cefas simulate steady` and `cefas simulate experiment N` (the dynamic line, issue 14) end to end, and the
//! hardening of `cefas simulate line` (issue 18): bad configurations and inputs exit with code 2 naming the
//! field (and the limit), a run that melts the strip stops naming the time and the temperature, the files
//! hold the trajectory with units, and a closed pipe ends the output quietly.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::run_cefas as cefas;

fn json(args: &[&str]) -> Value {
    let (code, out, err) = cefas(args);
    assert_eq!(code, 0, "cefas {args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("cefas {args:?}: {e}\n{out}"))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing or not a number in {v}"))
}

fn config(dir: &Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.to_str().unwrap().to_string()
}

/// Exit code 2 with every word of `words` in the message.
fn refused(args: &[&str], words: &[&str]) {
    let (code, _, err) = cefas(args);
    println!("cefas {args:?}: exit {code}: {}", err.trim());
    assert_eq!(code, 2, "cefas {args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "cefas {args:?}: {w:?} not in {err:?}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn steady_prints_the_summary_and_the_closed_form_holds_with_losses_off() {
    let v = json(&["simulate", "steady", "--json"]);
    for k in [
        "mass_flow_kg_per_s",
        "heating_power_w",
        "deformation_power_w",
        "t_in_k",
        "t_gap_k",
        "force_n",
        "pressure_pa",
        "density_exit",
    ] {
        assert!(v[k].is_number(), "{k} missing: {v}");
    }
    assert!(
        v["cp_j_per_kg_k"].is_null(),
        "cp is null with temperature-dependent properties"
    );
    // Mass flow: solid density x entry density x width x entry thickness x entry speed (defaults 7900, 0.6,
    // 0.08 m, 0.02 m).
    let m_dot = 7900.0 * 0.6 * 0.08 * 0.02 * num(&v, "entry_speed_m_per_s");
    assert!((num(&v, "mass_flow_kg_per_s") / m_dot - 1.0).abs() < 1e-9);
    // The nominal heating of the defaults (95 kW) and 1 rpm: v_r = omega R = (pi/30) 0.1778 m/s.
    assert!((num(&v, "heating_power_w") - 9.5e4).abs() < 1.0);
    assert!((num(&v, "roll_speed_rad_per_s") - std::f64::consts::PI / 30.0).abs() < 1e-9);
    // The mean pressure is the force over the contact area w L.
    let p = num(&v, "force_n") / (0.08 * num(&v, "contact_length_m"));
    assert!((num(&v, "pressure_pa") / p - 1.0).abs() < 1e-6);

    let dir = tempfile::tempdir().unwrap();
    let c = config(
        dir.path(),
        "lossless.toml",
        "[thermal]\nradiation = false\nconvection = false\nroll_contact = false\nconstant_properties = true\n",
    );
    for (rpm, power) in [("1", "6e4"), ("1.5", "8e4")] {
        let v = json(&[
            "simulate",
            "steady",
            "--config",
            &c,
            "--roll-speed-rpm",
            rpm,
            "--heating-power-w",
            power,
            "--draft-m",
            "0.002",
            "--json",
        ]);
        let cp = num(&v, "cp_j_per_kg_k");
        assert_eq!(cp, 500.0);
        let closed = num(&v, "t_in_k")
            + (num(&v, "heating_power_w") + num(&v, "deformation_power_w")) / (num(&v, "mass_flow_kg_per_s") * cp);
        println!(
            "{rpm} rpm, {power} W, draft 2 mm: T_g {:.3} K, closed form {closed:.3} K",
            num(&v, "t_gap_k")
        );
        assert!((num(&v, "t_gap_k") / closed - 1.0).abs() < 5e-3);
        assert!((num(&v, "draft_m") - 0.002).abs() < 1e-12);
        assert!((num(&v, "heating_power_w") - power.parse::<f64>().unwrap()).abs() < 1e-6 * 1e5);
    }
    let (code, text, _) = cefas(&["simulate", "steady"]);
    assert_eq!(code, 0);
    assert!(text.contains("t_gap_k: ") && text.contains("force_n: "), "{text}");
}

#[test]
fn bad_configurations_and_values_exit_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            "[rolls]\ncontact_conductance_w_per_m2_k = -10.0\n",
            "rolls.contact_conductance_w_per_m2_k",
        ),
        ("[electrical]\nheated_length_m = 0.0\n", "electrical.heated_length_m"),
        ("[strip]\nentry_density = 1.2\n", "strip.entry_density"),
        ("[nominal]\nroll_speed_rpm = 0.0\n", "nominal.roll_speed_rpm"),
        ("[thermal]\nradiaton = false\n", "radiaton"),
    ];
    for (i, (body, field)) in cases.iter().enumerate() {
        let c = config(d, &format!("bad{i}.toml"), body);
        refused(&["simulate", "steady", "--config", &c], &[field]);
        refused(
            &["simulate", "experiment", "1", "--duration", "1", "--config", &c],
            &[field],
        );
    }
    refused(&["simulate", "steady", "--config", "/nonexistent/x.toml"], &["x.toml"]);
    refused(
        &["simulate", "steady", "--roll-speed-rpm", "0"],
        &["--roll-speed-rpm", "stops the strip"],
    );
    refused(&["simulate", "steady", "--draft-m", "0.03"], &["--draft-m", "0.02"]);
    refused(
        &["simulate", "steady", "--heating-power-w", "-5"],
        &["--heating-power-w"],
    );
    refused(&["simulate", "steady", "--draft-m", "NaN"], &["--draft-m"]);
    refused(&["simulate", "experiment", "5"], &["experiment number 5", "1-4"]);
    refused(&["simulate", "experiment", "1", "--duration", "-1"], &["--duration"]);
    refused(
        &["simulate", "experiment", "1", "--duration", "1e9"],
        &["--duration", "1048574"],
    );
    refused(&["simulate", "experiment", "1", "--duration", "NaN"], &["--duration"]);
}

#[test]
fn simulate_line_refuses_runs_that_cannot_finish() {
    refused(
        &["simulate", "line", "--step", "0", "--duration", "1e300"],
        &["--duration / --ts", "limit 1e6"],
    );
    refused(
        &["simulate", "line", "--step", "-1", "--duration", "1e300"],
        &["--duration / --ts", "limit 1e6"],
    );
    refused(&["simulate", "line", "--step", "NaN"], &["--step", "finite"]);
    refused(&["simulate", "line", "--step", "inf"], &["--step", "finite"]);
    refused(
        &["simulate", "line", "--step", "1", "--ts", "1e-9", "--duration", "1e9"],
        &["--duration / --ts", "limit 1e6"],
    );
    let dir = tempfile::tempdir().unwrap();
    let c = config(dir.path(), "sub.toml", "[actuator]\nmax_substep_s = 1e-300\n");
    refused(
        &["simulate", "line", "--step", "1", "--config", &c],
        &["actuator.max_substep_s", "limit 1e9"],
    );
    let c = config(
        dir.path(),
        "two.toml",
        "[line]\ncoupling = \"two_way\"\ncoupling_substep_s = 1e-300\n",
    );
    refused(
        &["simulate", "line", "--step", "1", "--config", &c],
        &["line.coupling_substep_s", "limit 1e9"],
    );
    // A negative voltage within the supply is a valid run (the load rests on its lower end stop).
    let (code, out, err) = cefas(&["simulate", "line", "--step", "-1", "--duration", "1"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 12, "header and 11 samples");
}

/// Reads the first line of `cefas args`' stdout and closes the pipe: the run ends quietly (exit 0).
fn closed_pipe(args: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_cefas"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    println!("cefas {args:?} | head -1: {first:?}, exit {:?}", out.status.code());
    assert!(!first.is_empty());
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    closed_pipe(&["simulate", "line", "--step", "1", "--duration", "2000"]);
    closed_pipe(&["simulate", "experiment", "1", "--duration", "300"]);
}

#[test]
fn experiment_writes_csv_and_xlsx_with_units_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("exp");
    let v = json(&[
        "simulate",
        "experiment",
        "3",
        "--duration",
        "30",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    println!("{v:#}");
    assert_eq!(v["samples"], 300);
    assert!((num(&v, "duration_s") - 30.0).abs() < 1e-9);
    assert!(num(&v, "wall_s") > 0.0);
    assert!((num(&v, "realtime_factor") - 30.0 / num(&v, "wall_s")).abs() < 1e-6 * num(&v, "realtime_factor"));
    let e = &v["energy"];
    for k in [
        "heating_j",
        "deformation_j",
        "enthalpy_out_j",
        "losses_j",
        "stored_j",
        "relative_residual",
    ] {
        assert!(e[k].is_number(), "energy.{k} missing: {e}");
    }
    assert!(num(e, "relative_residual") < 1e-3);
    // 30 s of the nominal 95 kW (the supply holds the power demand).
    assert!((num(e, "heating_j") / (30.0 * 9.5e4) - 1.0).abs() < 1e-3);
    let csv_path = out.join("experiment3.csv");
    let mut r = csv::Reader::from_path(&csv_path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    for h in [
        "time (s)",
        "actuator_voltage (V)",
        "roll_speed_reference (rpm)",
        "heating_power (W)",
        "roll_force (N)",
        "mean_pressure (Pa)",
        "gap_temperature (K)",
        "exit_density (1)",
        "load_position (m)",
        "motor_current (A)",
        "peak_pressure (Pa)",
    ] {
        assert!(header.iter().any(|x| x == h), "{h} not in {header:?}");
    }
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 301);
    let col = |h: &str| header.iter().position(|x| x == h).unwrap();
    let (it, iv, iw) = (
        col("time (s)"),
        col("actuator_voltage (V)"),
        col("roll_speed_reference (rpm)"),
    );
    assert!((rows[300][it] - 30.0).abs() < 1e-9);
    // Experiment 3 varies the voltage by +-1 V about the nominal and the roll speed within 0-4 rpm.
    let vn = v["nominal_inputs"][0].as_f64().unwrap();
    assert!(rows.iter().all(|r| (r[iv] - vn).abs() <= 1.0 + 1e-12));
    assert!(rows.iter().any(|r| (r[iv] - vn - 1.0).abs() < 1e-12));
    assert!(rows.iter().any(|r| (r[iv] - vn + 1.0).abs() < 1e-12));
    assert!(rows.iter().all(|r| (0.0..=4.0).contains(&r[iw])));
    // The XLSX in script B.4's layout, read back by calamine (cefas-sysid's reader) as script B.4 reads it.
    let x = out.join("experiment3.xlsx");
    let t = cefas_sysid::data::read_xlsx_table(&x, None).unwrap();
    assert_eq!(t.columns.len(), header.len());
    assert_eq!(t.columns[0].len(), 301);
    let d = cefas_sysid::data::Layout::script_b4().apply(&t).unwrap();
    assert!((d.ts() - 0.1).abs() < 1e-12);
    for (xlsx_col, csv_name) in [
        (1, "mean_pressure (Pa)"),
        (2, "peak_pressure (Pa)"),
        (3, "load_position (m)"),
    ] {
        let c = col(csv_name);
        for (i, row) in rows.iter().enumerate() {
            let a = t.columns[xlsx_col][i];
            assert!(
                (a - row[c]).abs() <= 1e-9 * row[c].abs().max(1e-300),
                "{csv_name} row {i}: {a} vs {}",
                row[c]
            );
        }
    }
    assert!(
        t.names[1].contains("(-1.25,0)") && t.names[2].contains("(0,0)"),
        "{:?}",
        t.names
    );
    // The peak pressure exceeds the mean pressure (friction hill).
    assert!(rows
        .iter()
        .all(|r| r[col("peak_pressure (Pa)")] > r[col("mean_pressure (Pa)")]));
}

#[test]
fn a_run_that_melts_the_strip_stops_naming_time_and_temperature() {
    // Experiment 4 steps the heating by +-10 %; with the solidus just above the nominal heated-line exit
    // temperature, the first +10 % step melts the strip.
    let dir = tempfile::tempdir().unwrap();
    let c = config(dir.path(), "melt.toml", "[strip]\nsolidus_k = 1330.0\n");
    let out = dir.path().join("melt");
    let (code, _, err) = cefas(&[
        "simulate",
        "experiment",
        "4",
        "--seed",
        "1",
        "--config",
        &c,
        "--out",
        out.to_str().unwrap(),
    ]);
    println!("exit {code}: {err}");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("experiment 4 stopped after"), "{err}");
    assert!(err.contains("solidus") && err.contains(" K"), "{err}");
    assert!(err.contains(" s"), "{err}");
    // What ran is written.
    let text = std::fs::read_to_string(out.join("experiment4.csv")).unwrap();
    assert!(text.lines().count() > 10);
}

fn read_table(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            header
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(str::to_string))
                .collect()
        })
        .collect()
}

#[test]
fn report_section_holds_experiments_map_and_identified_models() {
    let dir = tempfile::tempdir().unwrap();
    let (code, out, err) = cefas(&[
        "reproduce",
        "--quick",
        "--no-progress",
        "--only",
        "dynamic",
        "--json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let s = &v["sections"][0];
    assert_eq!(s["id"], "dynamic");
    assert_eq!(s["status"], "computed", "{s}");
    println!("section took {} s", s["seconds"]);
    for stem in [
        "dynamic_experiment1",
        "dynamic_experiment2",
        "dynamic_experiment3",
        "dynamic_experiment4",
        "dynamic_steady_map",
    ] {
        let svg = std::fs::read_to_string(dir.path().join(format!("figures/{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"), "{stem}");
        assert!(dir.path().join(format!("figures/{stem}.png")).exists(), "{stem}.png");
    }
    let f = |r: &std::collections::HashMap<String, String>, k: &str| r[k].parse::<f64>().unwrap_or(f64::NAN);
    // Every experiment's energy balance closes.
    let e = read_table(&dir.path().join("tables/dynamic_experiments.csv"));
    assert_eq!(e.len(), 4);
    for r in &e {
        assert!(f(r, "relative residual") < 1e-3, "{r:?}");
        assert_eq!(f(r, "samples"), 3000.0);
        assert!(r["stopped"].is_empty(), "{r:?}");
    }
    // The steady map: at each power the gap temperature falls and the force rises with the roll speed; at
    // each speed the temperature rises and the force falls with the power.
    let m = read_table(&dir.path().join("tables/dynamic_steady_map.csv"));
    let ok: Vec<_> = m.iter().filter(|r| f(r, "gap temperature (K)").is_finite()).collect();
    assert!(ok.len() >= 15, "{} steady points", ok.len());
    for a in &ok {
        for b in &ok {
            let (pa, pb) = (f(a, "heating power (W)"), f(b, "heating power (W)"));
            let (wa, wb) = (f(a, "roll speed (rpm)"), f(b, "roll speed (rpm)"));
            let (ta, tb) = (f(a, "gap temperature (K)"), f(b, "gap temperature (K)"));
            let (fa, fb) = (f(a, "roll force (N)"), f(b, "roll force (N)"));
            if pa == pb && wa < wb {
                assert!(ta > tb && fa < fb, "{a:?} vs {b:?}");
            }
            if wa == wb && pa < pb {
                assert!(ta < tb && fa > fb, "{a:?} vs {b:?}");
            }
        }
    }
    // Identified DC gains against the linearization's (an independent path: the Jacobian of the
    // continuous-time model at the nominal point).
    let id = read_table(&dir.path().join("tables/dynamic_identification.csv"));
    let find = |exp: &str, io: &str, model: &str| {
        id.iter()
            .find(|r| r["experiment"] == exp && r["input → output"] == io && r["model"].starts_with(model))
            .unwrap_or_else(|| panic!("{exp} {io} {model} missing"))
    };
    for (exp, io, tol) in [
        ("1", "actuator_voltage → mean_pressure", 0.2),
        ("2", "roll_speed_reference → gap_temperature", 0.3),
        ("4", "heating_power → gap_temperature", 0.05),
    ] {
        let r = find(exp, io, "1 pole");
        let (g, lin) = (f(r, "DC gain"), f(r, "linearization DC gain"));
        println!("experiment {exp}, {io}: identified DC gain {g:.4e}, linearization {lin:.4e}");
        assert!(((g - lin) / lin).abs() < tol, "{r:?}");
        assert!(f(r, "fit estimation (%)") > 50.0, "{r:?}");
    }
    assert_eq!(id.iter().filter(|r| r["experiment"] == "thesis, exp. 1").count(), 4);
}
