//! `cefas train`, `cefas evaluate` and `cefas bench rl` end to end (short runs).

use std::path::Path;

use crate::cefas_command as cefas;

fn small_config(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("small.toml");
    std::fs::write(&p, "[env]\nfinal_time = 5.0\n[train]\ncheckpoint_every = 1\n").unwrap();
    p
}

fn train(dir: &Path, out: &str, episodes: usize, resume: bool) -> serde_json::Value {
    let cfg = small_config(dir);
    let mut c = cefas();
    c.args([
        "train",
        "--plant",
        "tf21_sys",
        "--seed",
        "5",
        "--json",
        "--episodes",
        &episodes.to_string(),
    ]);
    c.arg("--out").arg(dir.join(out));
    if resume {
        c.arg("--resume");
    } else {
        c.arg("--config").arg(&cfg);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn train_writes_policy_log_and_summary_and_resumes_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let full = train(dir.path(), "full", 4, false);
    assert_eq!(full["episodes"], 4);
    assert!(full["final_average_reward"].is_number());
    assert_eq!(full["weights_checksum"].as_str().unwrap().len(), 16);
    for f in [
        "policy.json",
        "log.csv",
        "summary.json",
        "checkpoint.bin",
        "config.json",
    ] {
        assert!(dir.path().join("full").join(f).exists(), "{f}");
    }
    let log = std::fs::read_to_string(dir.path().join("full/log.csv")).unwrap();
    assert_eq!(log.lines().count(), 5);
    // two episodes, then resumed to four
    train(dir.path(), "split", 2, false);
    let resumed = train(dir.path(), "split", 4, true);
    assert_eq!(resumed["episodes"], 4);
    assert_eq!(resumed["weights_checksum"], full["weights_checksum"]);
    assert_eq!(resumed["final_average_reward"], full["final_average_reward"]);

    // evaluate beside PID
    let o = cefas()
        .args(["evaluate", "--references", "3", "--json", "--policy"])
        .arg(dir.path().join("full"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = v["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names[0], "ddpg");
    assert!(names.contains(&"pid"), "{names:?}");
    assert!(names.contains(&"lqg"), "{names:?}");
    assert_eq!(v["controllers"][0]["rollouts"].as_array().unwrap().len(), 3);
    // the same references for every controller
    for c in v["controllers"].as_array().unwrap() {
        let refs: Vec<f64> = c["rollouts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["reference"].as_f64().unwrap())
            .collect();
        let want: Vec<f64> = v["references"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_f64().unwrap())
            .collect();
        assert_eq!(refs, want);
    }
    // the tracking LQG on tf21_sys stays in bounds (this run's episodes are 5 s: too short to judge settling)
    let lqg = v["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "lqg")
        .unwrap();
    assert_eq!(lqg["summary"]["terminations"], 0);
}

#[test]
fn evaluate_compares_with_lqg_on_every_plant() {
    // a policy trained for one short episode; what is checked is that PID and LQG are designed and run on each
    // plant's own linear model (the line: its reduced linearization about 50 MPa)
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("tiny.toml");
    for plant in ["tf21_sys", "tf71", "tf051", "line"] {
        std::fs::write(&cfg, "[env]\nfinal_time = 1.0\n[train]\neval_every = 0\n").unwrap();
        let out = dir.path().join(plant);
        let o = cefas()
            .args(["train", "--plant", plant, "--episodes", "1", "--json", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{plant}: {}", String::from_utf8_lossy(&o.stderr));
        // evaluate over the full 200 s horizon: rewrite the environment's final time in config.json
        let cj = out.join("config.json");
        let mut c: serde_json::Value = serde_json::from_slice(&std::fs::read(&cj).unwrap()).unwrap();
        c["env"]["final_time"] = serde_json::json!(200.0);
        std::fs::write(&cj, serde_json::to_vec(&c).unwrap()).unwrap();
        let o = cefas()
            .args(["evaluate", "--references", "4", "--json", "--policy"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{plant}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let lqg = v["controllers"].as_array().unwrap().iter().find(|c| c["name"] == "lqg");
        let lqg = lqg.unwrap_or_else(|| panic!("{plant}: no lqg in {v}"));
        assert_eq!(lqg["summary"]["terminations"], 0, "{plant}: {lqg}");
        let sse = lqg["summary"]["mean_steady_state_error_pct"].as_f64().unwrap();
        let tol = if plant == "tf21_sys" { 0.01 } else { 2.0 };
        assert!(sse < tol, "{plant}: LQG steady-state error {sse} %");
        // PID: run, or (tf051, whose poles sit on the imaginary axis: pidtune finds no stable design) listed as
        // not compared with pidtune's reason, as the report does (before the unification `cefas evaluate` ran
        // a zero PID in its place)
        let pid_run = v["controllers"].as_array().unwrap().iter().any(|c| c["name"] == "pid");
        let pid_missing = v["missing"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m.as_str().unwrap().starts_with("pid:"));
        assert!(pid_run || (plant == "tf051" && pid_missing), "{plant}: {v}");
    }
}

#[test]
fn bad_input_exits_with_code_2() {
    let o = cefas().args(["train", "--plant", "nope"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope"));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[agent]\nminibatchh = 3\n").unwrap();
    let o = cefas()
        .args(["train", "--plant", "tf21_sys", "--config"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("minibatchh"));
    std::fs::write(&p, "[agent]\nminibatch = 0\n").unwrap();
    let o = cefas()
        .args(["train", "--plant", "tf21_sys", "--config"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("DdpgParams.minibatch"));
}

#[test]
fn bench_rl_reports_steps_per_second() {
    let o = cefas()
        .args(["bench", "rl", "--steps", "300", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["steps_per_second"].as_f64().unwrap() > 0.0);
}
