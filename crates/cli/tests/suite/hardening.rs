//! Hostile but realistic inputs (issue 18) to the subcommands of `lti`, `pid`, `model`, `design`, `riccati`,
//! `input`, `train`, `evaluate`, `compare`, `bench`, `plot` and `reproduce`: values beyond what can finish or fit
//! are refused with exit code 2 naming the field and the limit; a closed pipe ends the output quietly; every
//! subcommand reads `--config` or refuses it, and a missing config file is an error; non-finite results are
//! named (`"inf"`, `"nan"`, `diverged`).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::cefas_command as cefas;

fn run(args: &[&str]) -> (i32, String, String) {
    let o = cefas().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Runs and asserts exit code 2 with every `words` in the message and no panic.
fn refused(args: &[&str], words: &[&str]) {
    let (code, _, err) = run(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "{args:?}: expected {w:?} in {err}");
    }
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(
        dir.path(),
        "lag.json",
        r#"{"tf": {"num": [1], "den": [1, 1]}, "ts": null}"#,
    );
    for args in [
        vec!["lti", "step", s(&m), "--csv", "--t-final", "1000", "--dt", "0.001"],
        vec!["lti", "bode", s(&m), "--points", "1000000"],
        vec!["lti", "bode", s(&m), "--csv", "--points", "1000000"],
    ] {
        let mut child = cefas()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut first)
            .unwrap();
        // the reader is dropped here: the pipe is closed like `| head -1`
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!first.is_empty(), "{args:?}");
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn sizes_beyond_the_limits_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "d.json",
        r#"{"tf": {"num": [1], "den": [1, -0.5]}, "ts": 0.1}"#,
    );
    refused(&["lti", "step", s(&d), "--t-final", "1e9"], &["t_final", "1e7"]);
    refused(
        &["input", "prbs", "--n", "1000000000"],
        &["--n x --periods", "10000000"],
    );
    refused(
        &["input", "prbs", "--n", "100", "--periods", "1000000000000"],
        &["--periods"],
    );
    refused(&["input", "prbs", "--n", "10", "--ts", "1e308"], &["--ts", "finite"]);
    refused(
        &["input", "multisine", "--n", "100", "--sinusoids", "1000000"],
        &["--sinusoids", "at most 50"],
    );
    refused(
        &["input", "multisine", "--n", "10000", "--trials", "1000000000"],
        &["--trials", "1e9"],
    );
    refused(&["compare", "--ts", "1e-9"], &["--ts"]);
    refused(&["compare", "--step-percent=-1000"], &["--step-percent"]);
    refused(&["bench", "rl", "--steps", "1000000000000"], &["--steps", "10000000"]);
    refused(
        &["model", "rolling", "--profile-points", "1000000000000"],
        &["--profile-points", "100000"],
    );
    let pol = dir.path().join("none");
    refused(
        &["evaluate", "--policy", s(&pol), "--references", "1000000000"],
        &["--references", "1000"],
    );
}

#[test]
fn enumerations_in_files_accept_only_their_names() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "lqg.json",
        r#"{"a": 0.5, "b": 1, "c": 1, "q": 1, "r": 1, "qn": 1, "rn": 1, "ts": 0.1, "form": 5}"#,
    );
    refused(&["design", "lqg", s(&p)], &["\"form\"", "predictor"]);
}

#[test]
fn every_subcommand_reads_config_or_refuses_it() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    let cfg = write(dir.path(), "c.toml", "points = 3\n");
    let m = write(
        dir.path(),
        "lag.json",
        r#"{"tf": {"num": [1], "den": [1, 1]}, "ts": null}"#,
    );
    let prob = write(dir.path(), "p.json", r#"{"a": 0, "b": 1, "q": 16, "r": 1}"#);
    // refused: the problem file, the flags or the run's config.json hold every input
    for args in [
        vec!["riccati", "care", s(&prob)],
        vec!["design", "lqr", s(&prob)],
        vec!["input", "prbs", "--n", "10"],
        vec!["input", "b3"],
        vec!["bench", "rl"],
        vec!["train", "--plant", "tf21_sys", "--resume", "--out", s(dir.path())],
    ] {
        let mut a = args.clone();
        a.extend(["--config", s(&cfg)]);
        refused(&a, &["--config"]);
    }
    // read: a missing file is an error naming it
    for args in [
        vec!["lti", "bode", s(&m)],
        vec!["pid", "tune", s(&m)],
        vec!["pid", "eval", s(&m)],
        vec!["model", "actuator"],
        vec!["plot", "step", s(&m), "--out", "x.svg"],
        vec!["compare"],
        vec!["reproduce", "--out", "r"],
        vec!["train", "--plant", "tf21_sys"],
        vec!["evaluate", "--policy", "p"],
    ] {
        let mut a = args.clone();
        a.extend(["--config", s(&missing)]);
        refused(&a, &["missing.toml"]);
    }
    // read: the keys are used
    let (code, out, err) = run(&["lti", "bode", s(&m), "--json", "--config", s(&cfg)]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["w"].as_array().unwrap().len(), 3);
    let ev = write(dir.path(), "e.toml", "references = 0\n");
    refused(&["evaluate", "--policy", "p", "--config", s(&ev)], &["--references"]);
    let ev = write(dir.path(), "e2.toml", "colour = 1\n");
    refused(&["evaluate", "--policy", "p", "--config", s(&ev)], &["colour"]);
}

fn train_small(dir: &Path, out: &str, episodes: &str) -> PathBuf {
    let cfg = write(
        dir,
        "small.toml",
        "[env]\nfinal_time = 5.0\n[train]\ncheckpoint_every = 1\n",
    );
    let o = dir.join(out);
    let (code, _, err) = run(&[
        "train",
        "--plant",
        "tf21_sys",
        "--json",
        "--episodes",
        episodes,
        "--config",
        s(&cfg),
        "--out",
        s(&o),
    ]);
    assert_eq!(code, 0, "{err}");
    o
}

#[test]
fn training_inputs_are_bounded_and_run_files_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    for (toml, field) in [
        ("[env]\nfinal_time = 1e9\n", "final_time"),
        ("[env]\nsample_time = 1e-300\n", "final_time"),
        ("[agent]\nminibatch = 1000000000\n", "minibatch"),
        ("[agent]\nbuffer_length = 1000000000000\n", "buffer_length"),
        ("[agent]\nactor_hidden = [100000000]\n", "actor_hidden"),
    ] {
        let c = write(dir.path(), "bad.toml", toml);
        let out = dir.path().join("never");
        refused(
            &["train", "--plant", "tf21_sys", "--config", s(&c), "--out", s(&out)],
            &[field],
        );
        assert!(!out.exists(), "{toml}");
    }
    refused(
        &["train", "--plant", "tf21_sys", "--episodes", "100000000000"],
        &["max_episodes"],
    );

    let run_dir = train_small(dir.path(), "run", "3");
    let config = std::fs::read_to_string(run_dir.join("config.json")).unwrap();
    // fewer episodes than done: refused, config.json untouched
    refused(
        &[
            "train",
            "--plant",
            "tf21_sys",
            "--resume",
            "--episodes",
            "2",
            "--out",
            s(&run_dir),
        ],
        &["--episodes", "3 episodes done"],
    );
    assert_eq!(std::fs::read_to_string(run_dir.join("config.json")).unwrap(), config);

    // a config.json that `train` would refuse is refused by `evaluate` too, naming the field
    let v: Value = serde_json::from_str(&config).unwrap();
    for (field, value, word) in [
        ("reference_min", serde_json::json!(1e9), "reference_min"),
        ("output_index", serde_json::json!(7), "output_index"),
        ("final_time", serde_json::json!(1e12), "final_time"),
    ] {
        let mut bad = v.clone();
        bad["env"][field] = value;
        std::fs::write(run_dir.join("config.json"), bad.to_string()).unwrap();
        refused(&["evaluate", "--policy", s(&run_dir), "--references", "2"], &[word]);
        refused(
            &["train", "--plant", "tf21_sys", "--resume", "--out", s(&run_dir)],
            &[word],
        );
    }
    std::fs::write(run_dir.join("config.json"), &config).unwrap();

    // a checkpoint header edited to absurd sizes
    let ck = run_dir.join("checkpoint.bin");
    let bytes = std::fs::read(&ck).unwrap();
    let hl = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let mut header: Value = serde_json::from_slice(&bytes[8..8 + hl]).unwrap();
    header["agent_params"]["buffer_length"] = serde_json::json!(1_000_000_000_000u64);
    let hb = serde_json::to_vec(&header).unwrap();
    let mut edited = (hb.len() as u64).to_le_bytes().to_vec();
    edited.extend_from_slice(&hb);
    edited.extend_from_slice(&bytes[8 + hl..]);
    std::fs::write(&ck, &edited).unwrap();
    refused(
        &[
            "train",
            "--plant",
            "tf21_sys",
            "--resume",
            "--episodes",
            "4",
            "--out",
            s(&run_dir),
        ],
        &["buffer_length"],
    );
    let mut huge = u64::MAX.to_le_bytes().to_vec();
    huge.extend_from_slice(&bytes[8..]);
    std::fs::write(&ck, &huge).unwrap();
    refused(
        &[
            "train",
            "--plant",
            "tf21_sys",
            "--resume",
            "--episodes",
            "4",
            "--out",
            s(&run_dir),
        ],
        &["header"],
    );
}

#[test]
fn non_finite_results_are_named_not_null() {
    let dir = tempfile::tempdir().unwrap();
    // 1/(s - 2): |L| < 1 everywhere, no gain crossover (PM inf); unstable, NaN step characteristics
    let u = write(
        dir.path(),
        "u.json",
        r#"{"tf": {"num": [1], "den": [1, -2]}, "ts": null}"#,
    );
    let (code, out, err) = run(&["lti", "analyze", s(&u)]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["margins"]["phase_margin"], "inf");
    assert_eq!(v["step_info"]["rise_time"], "nan");
    assert_eq!(v["methods"]["poles"], "polynomial_roots");
    // its step response overflows: it says where
    let (code, out, err) = run(&["lti", "step", s(&u), "--t-final", "1000", "--dt", "0.1"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("diverged"), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["diverged"]["time"].as_f64().unwrap() > 300.0, "{}", v["diverged"]);
    // a pole on the grid (1/(s^2 + 1) at w = 1) does not poison the other points' phase
    let o = write(
        dir.path(),
        "o.json",
        r#"{"tf": {"num": [1], "den": [1, 0, 1]}, "ts": null}"#,
    );
    let (code, out, err) = run(&["lti", "bode", s(&o), "--w-min", "0.5", "--w-max", "2", "--points", "3"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let ph = &v["channels"][0]["phase_deg"];
    assert!(ph[0].as_f64().unwrap().abs() < 1e-9, "{ph}");
    assert!(ph[2].is_number(), "{ph}");
    // CSV: integer-valued times are integers
    let lag = write(
        dir.path(),
        "lag.json",
        r#"{"tf": {"num": [2], "den": [1, 1]}, "ts": null}"#,
    );
    let (_, out, _) = run(&["lti", "impulse", s(&lag), "--t-final", "20", "--dt", "0.5", "--csv"]);
    let last = out.lines().last().unwrap();
    assert!(last.starts_with("20,"), "{last}");
}

#[test]
fn pid_eval_margins_agree_with_lti_analyze_on_the_same_loop() {
    let dir = tempfile::tempdir().unwrap();
    // tf21_sys (Pa) with the thesis' table 5.2 gains, N = 1 (Tf = 1)
    let g = write(
        dir.path(),
        "g.json",
        r#"{"tf": {"num": [7.5e6, 4.6e6], "den": [1, 0.75, 7.4e-8]}, "ts": null}"#,
    );
    let (kp, ki, kd, tf) = (1.6e-7, 3.2e-8, -6.1e-8, 1.0);
    let (code, out, err) = run(&[
        "pid",
        "eval",
        s(&g),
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
    assert_eq!(code, 0, "{err}");
    let e: Value = serde_json::from_str(&out).unwrap();
    // C = (kp s (Tf s + 1) + ki (Tf s + 1) + kd s^2) / (s (Tf s + 1)), L = C G
    let cn = [kp * tf + kd, kp + ki * tf, ki];
    let cd = [tf, 1.0, 0.0];
    let mul = |a: &[f64], b: &[f64]| {
        let mut r = vec![0.0; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                r[i + j] += x * y;
            }
        }
        r
    };
    let l = serde_json::json!({"tf": {"num": mul(&cn, &[7.5e6, 4.6e6]), "den": mul(&cd, &[1.0, 0.75, 7.4e-8])}, "ts": null});
    let lp = write(dir.path(), "l.json", &l.to_string());
    let (code, out, err) = run(&["lti", "analyze", s(&lp)]);
    assert_eq!(code, 0, "{err}");
    let a: Value = serde_json::from_str(&out).unwrap();
    let pm_eval = e["margins"]["phase_margin"].as_f64().unwrap();
    let pm_lti = a["margins"]["phase_margin"].as_f64().unwrap();
    assert!(
        (pm_eval - pm_lti).abs() < 1e-6 * pm_lti.abs().max(1.0),
        "{pm_eval} vs {pm_lti}"
    );
    let wc_eval = e["margins"]["crossover"].as_f64().unwrap();
    let wc_lti = a["margins"]["pm_frequency"].as_f64().unwrap();
    assert!((wc_eval / wc_lti - 1.0).abs() < 1e-6, "{wc_eval} vs {wc_lti}");
}

/// Every `null` in a JSON document, by path (`a.b[3].c`).
fn nulls(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(path.to_string()),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| nulls(x, &format!("{path}[{i}]"), out)),
        Value::Object(o) => o.iter().for_each(|(k, x)| nulls(x, &format!("{path}.{k}"), out)),
        _ => {}
    }
}

/// The JSON of `args` (exit 0), with the paths of its `null`s that are not in `absent` (values that are absent
/// by design, `Option::None`).
fn json_without_nulls(args: &[&str], absent: &[&str]) -> Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"));
    let mut n = vec![];
    nulls(&v, "", &mut n);
    n.retain(|p| !absent.iter().any(|a| p.ends_with(a)));
    assert!(n.is_empty(), "{args:?}: null at {n:?}");
    v
}

/// Serde-serialized parts (the rolling state, the plant structure, the dynamic line's steady state and
/// experiment summary, identification reports) name non-finite values (`cefas_lti::export::to_json_value`)
/// instead of printing `null`; a `null` left is an absent value.
#[test]
fn serialized_documents_name_non_finite_values() {
    let v = json_without_nulls(&["model", "rolling", "--json"], &[]);
    assert!(v["entry_thickness"].is_number());
    // the naive rank test of the actuator: its condition number is infinite where a singular value is 0
    let v = json_without_nulls(&["model", "actuator", "--json"], &[]);
    let cond = &v["structure"]["naive_controllability"]["condition"];
    assert!(cond.is_number() || cond == "inf", "{cond}");
    json_without_nulls(&["model", "line", "--json"], &[]);
    json_without_nulls(&["simulate", "steady", "--json"], &[".cp_j_per_kg_k"]);
    json_without_nulls(
        &["simulate", "experiment", "1", "--duration", "20", "--json"],
        &[".stopped"],
    );
    // identification of a first-order lag from a square wave
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("t,u,y\n");
    let mut y = 0.0;
    for k in 0..200 {
        let u = if (k / 25) % 2 == 0 { 1.0 } else { -1.0 };
        csv += &format!("{},{u},{y}\n", k as f64 * 0.1);
        y = 0.9 * y + 0.2 * u;
    }
    let data = write(dir.path(), "lag.csv", &csv);
    let base = ["identify", s(&data), "--input", "u", "--output", "y", "--time", "t"];
    let v = json_without_nulls(
        &[&base[..], &["--np", "1", "--json"]].concat(),
        &[".fit_validation", ".model.ts"],
    );
    assert!(v["fit_estimation"].as_f64().unwrap() > 99.0, "{v}");
    let v = json_without_nulls(
        &[&base[..], &["--method", "n4sid", "--order", "1", "--json"]].concat(),
        &[".fit_validation"],
    );
    assert_eq!(v["method"], "n4sid");
    let mut sweep = base.to_vec();
    sweep.insert(1, "sweep");
    json_without_nulls(&[&sweep[..], &["--poles", "1..2", "--json"]].concat(), &[]);
}

/// Ctrl-C (SIGINT) during `cefas train`, before the first periodic checkpoint: the run writes its checkpoint at
/// the interruption, says where, exits non-zero, and `--resume` continues from it.
#[cfg(unix)]
#[test]
fn ctrl_c_during_training_leaves_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write(
        dir.path(),
        "long.toml",
        "[env]\nfinal_time = 5.0\n[train]\ncheckpoint_every = 1000000\n",
    );
    let out = dir.path().join("run");
    let child = cefas()
        .args([
            "train",
            "--plant",
            "tf21_sys",
            "--episodes",
            "1000000",
            "--config",
            s(&cfg),
        ])
        .args(["--out", s(&out)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // wait until a few episodes are logged (log.csv: header and one row per episode)
    let log = out.join("log.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |s| s.lines().count()) < 3 {
        assert!(t0.elapsed().as_secs() < 60, "no episode logged in 60 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(!out.join("checkpoint.bin").exists(), "no periodic checkpoint yet");
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("interrupted after") && err.contains("checkpoint.bin"),
        "{err}"
    );
    let done = std::fs::read_to_string(&log).unwrap().lines().count() - 1;
    assert!(done >= 2, "{done}");
    // resumed with as many episodes as were done, it stops at once (max_episodes reached) and keeps them
    let (code, stdout, err) = run(&[
        "train",
        "--plant",
        "tf21_sys",
        "--resume",
        "--json",
        "--episodes",
        &done.to_string(),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["episodes"], done as u64);
    assert_eq!(v["episodes_this_run"], 0);
}

/// Inputs the issue did not list, found by the review (docs/validation.md, "Issue 18: fuzzing to 1e6 ..."):
/// PID gains whose loop cannot be represented are refused instead of reported as an unstable loop with Ms 0.
#[test]
fn inputs_beyond_the_issue_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let lag = write(
        dir.path(),
        "lag.json",
        r#"{"tf": {"num": [1], "den": [1, 1]}, "ts": null}"#,
    );
    refused(
        &["pid", "eval", s(&lag), "--kp", "1e308", "--ki", "1e308"],
        &["--kp", "1e100"],
    );
    let empty = write(dir.path(), "empty.csv", "");
    refused(&["simulate", "line", "--voltage-profile", s(&empty)], &["no samples"]);
    refused(
        &[
            "identify",
            s(&empty),
            "--input",
            "0",
            "--output",
            "1",
            "--ts",
            "1",
            "--np",
            "1",
        ],
        &["data file"],
    );
}
