//! `cefas train`, `cefas evaluate` and `cefas bench rl` end to end (short runs).

use std::path::Path;
use std::process::Command;

fn cefas() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cefas"))
}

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
    assert_eq!(v["controllers"][0]["rollouts"].as_array().unwrap().len(), 3);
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
