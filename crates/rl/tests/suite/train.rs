//! Training: bit-identical runs for the same seed, and a killed run resumed from its last checkpoint ends with the
//! same networks and log as an uninterrupted one.

use crate::common_plants;

use cefas_rl::train::{RunOptions, StopReason, TrainParams, Trainer};
use cefas_rl::{DdpgParams, EnvParams, ThesisEnv};

fn short_env() -> ThesisEnv<cefas_lti::SsPlant> {
    let p = EnvParams {
        final_time: 10.0,
        ..EnvParams::default()
    };
    ThesisEnv::new(common_plants::tf21(), p).unwrap()
}

fn params() -> TrainParams {
    TrainParams {
        max_episodes: 6,
        window: 3,
        stop_average_reward: None,
        checkpoint_every: 2,
        ..TrainParams::default()
    }
}

#[test]
fn same_seed_same_networks() {
    let run = |seed| {
        let mut t = Trainer::new(short_env(), DdpgParams::default(), params(), seed).unwrap();
        t.train(&RunOptions::default()).unwrap();
        (t.agent.checksum(), t.log.iter().map(|r| r.reward).collect::<Vec<_>>())
    };
    let (a, la) = run(7);
    let (b, lb) = run(7);
    let (c, _) = run(8);
    assert_eq!(a, b);
    assert_eq!(la, lb);
    assert_ne!(a, c);
}

#[test]
fn killed_and_resumed_equals_uninterrupted() {
    for algo in [cefas_rl::Algorithm::Ddpg, cefas_rl::Algorithm::Td3] {
        let ap = DdpgParams {
            algorithm: algo,
            ..DdpgParams::default()
        };
        let mut full = Trainer::new(short_env(), ap.clone(), params(), 42).unwrap();
        let reason = full.train(&RunOptions::default()).unwrap();
        assert_eq!(reason, StopReason::MaxEpisodes);

        let dir = tempfile::tempdir().unwrap();
        let opts = RunOptions {
            out_dir: Some(dir.path().to_path_buf()),
            progress: false,
            episode_budget: Some(3),
        };
        let mut first = Trainer::new(short_env(), ap.clone(), params(), 42).unwrap();
        // "killed" after episode 3: the checkpoint on disk is the one of episode 2
        assert_eq!(first.train(&opts).unwrap(), StopReason::Budget);
        drop(first);
        let ck = dir.path().join("checkpoint.bin");
        let mut resumed = Trainer::resume(short_env(), &ck, None).unwrap();
        assert_eq!(resumed.log.len(), 2);
        let opts = RunOptions {
            episode_budget: None,
            ..opts
        };
        assert_eq!(resumed.train(&opts).unwrap(), StopReason::MaxEpisodes);
        assert_eq!(resumed.agent.checksum(), full.agent.checksum(), "{algo:?}");
        assert_eq!(resumed.log, full.log);
        assert_eq!(resumed.agent.actor.adam, full.agent.actor.adam);
        // the log on disk has one row per episode, no duplicates from the killed run
        let csv = std::fs::read_to_string(dir.path().join("log.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 6);
        let policy: cefas_rl::Policy =
            serde_json::from_slice(&std::fs::read(dir.path().join("policy.json")).unwrap()).unwrap();
        assert_eq!(policy, full.policy());
    }
}

/// A stop request (Ctrl-C on the command line) ends the run after the episode in progress with the checkpoint,
/// log and policy of the episodes done, also before the first periodic checkpoint; resumed, the run ends with the
/// networks of an uninterrupted one. The flag is set before the start (0 episodes) and from another thread at
/// an arbitrary moment (whatever episode it lands in).
#[test]
fn a_stop_request_writes_the_checkpoint_and_resumes_bit_identically() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let p = TrainParams {
        checkpoint_every: 100,
        ..params()
    };
    let mut full = Trainer::new(short_env(), DdpgParams::default(), p.clone(), 5).unwrap();
    full.train(&RunOptions::default()).unwrap();
    for delay_ms in [None, Some(30)] {
        let dir = tempfile::tempdir().unwrap();
        let flag = Arc::new(AtomicBool::new(delay_ms.is_none()));
        let opts = RunOptions {
            out_dir: Some(dir.path().to_path_buf()),
            ..RunOptions::default()
        };
        let stop = flag.clone();
        let setter = delay_ms.map(|ms| {
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_millis(ms));
                flag.store(true, Ordering::SeqCst);
            })
        });
        let mut first = Trainer::new(short_env(), DdpgParams::default(), p.clone(), 5).unwrap();
        let reason = first.train_until(&opts, &stop).unwrap();
        if let Some(h) = setter {
            h.join().unwrap();
        }
        let done = first.log.len();
        if delay_ms.is_none() {
            assert_eq!((reason, done), (StopReason::Interrupted, 0));
        } else {
            assert!(
                reason == StopReason::Interrupted || done == 6,
                "{reason:?} after {done}"
            );
        }
        let ck = dir.path().join("checkpoint.bin");
        let mut resumed = Trainer::resume(short_env(), &ck, None).unwrap();
        assert_eq!(resumed.log.len(), done, "{delay_ms:?}");
        let csv = std::fs::read_to_string(dir.path().join("log.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + done);
        assert_eq!(resumed.train(&opts).unwrap(), StopReason::MaxEpisodes);
        assert_eq!(resumed.agent.checksum(), full.agent.checksum(), "{delay_ms:?}");
        assert_eq!(resumed.log, full.log);
    }
}

#[test]
fn corrupt_checkpoint_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("checkpoint.bin");
    std::fs::write(&p, b"nonsense").unwrap();
    let e = Trainer::resume(short_env(), &p, None).unwrap_err();
    assert!(e.to_string().contains("checkpoint"), "{e}");
}

fn short_evaluator() -> cefas_rl::ThesisEvaluator<cefas_lti::SsPlant> {
    let p = EnvParams {
        final_time: 10.0,
        ..EnvParams::default()
    };
    cefas_rl::ThesisEvaluator::new(common_plants::tf21(), p, 4, 2024).unwrap()
}

fn eval_params() -> TrainParams {
    TrainParams {
        eval_every: 2,
        eval_references: 4,
        ..params()
    }
}

#[test]
fn evaluation_callback_keeps_the_best_and_changes_no_network() {
    let mut plain = Trainer::new(short_env(), DdpgParams::default(), params(), 42).unwrap();
    plain.train(&RunOptions::default()).unwrap();
    let mut t = Trainer::new(short_env(), DdpgParams::default(), eval_params(), 42).unwrap();
    t.set_evaluator(Box::new(short_evaluator()));
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        ..RunOptions::default()
    };
    t.train(&opts).unwrap();
    // evaluation draws nothing from the training generator
    assert_eq!(t.agent.checksum(), plain.agent.checksum());
    assert_eq!(t.log, plain.log);
    // episodes 2, 4, 6 evaluated; the kept one is the best by (terminations, mean steady-state error, IAE)
    let eps: Vec<usize> = t.evaluations.iter().map(|e| e.episode).collect();
    assert_eq!(eps, [2, 4, 6]);
    let best = t.best.clone().unwrap();
    for e in &t.evaluations {
        assert!(!e.summary.is_better_than(&best.summary), "{e:?} beats {best:?}");
    }
    assert!(t.evaluations.iter().any(|e| e.best && e.episode == best.episode));
    // the kept policy scores what was recorded
    let again = cefas_rl::PolicyEvaluator::evaluate(&mut short_evaluator(), &best.policy).unwrap();
    assert_eq!(again.terminations, best.summary.terminations);
    assert_eq!(again.mean_iae, best.summary.mean_iae);
    // files: policy.json is the kept policy, policy_final.json the last actor, eval.csv one row per evaluation
    let read =
        |f: &str| -> cefas_rl::Policy { serde_json::from_slice(&std::fs::read(dir.path().join(f)).unwrap()).unwrap() };
    assert_eq!(read("policy.json"), best.policy);
    assert_eq!(read("policy_final.json"), t.policy());
    let csv = std::fs::read_to_string(dir.path().join("eval.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3);
}

#[test]
fn killed_and_resumed_keeps_the_best_policy() {
    let mut full = Trainer::new(short_env(), DdpgParams::default(), eval_params(), 11).unwrap();
    full.set_evaluator(Box::new(short_evaluator()));
    full.train(&RunOptions::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.path().to_path_buf()),
        progress: false,
        episode_budget: Some(5),
    };
    let mut first = Trainer::new(short_env(), DdpgParams::default(), eval_params(), 11).unwrap();
    first.set_evaluator(Box::new(short_evaluator()));
    assert_eq!(first.train(&opts).unwrap(), StopReason::Budget);
    drop(first);
    // last checkpoint: episode 4, with the evaluations of episodes 2 and 4
    let mut resumed = Trainer::resume(short_env(), &dir.path().join("checkpoint.bin"), None).unwrap();
    assert_eq!(resumed.log.len(), 4);
    assert_eq!(resumed.evaluations.len(), 2);
    resumed.set_evaluator(Box::new(short_evaluator()));
    resumed
        .train(&RunOptions {
            episode_budget: None,
            ..opts
        })
        .unwrap();
    assert_eq!(resumed.agent.checksum(), full.agent.checksum());
    assert_eq!(
        resumed.best.as_ref().map(|b| (b.episode, &b.policy)),
        full.best.as_ref().map(|b| (b.episode, &b.policy))
    );
    assert_eq!(resumed.evaluations.len(), full.evaluations.len());
    let csv = std::fs::read_to_string(dir.path().join("eval.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
}

#[test]
fn summary_ordering_and_json_round_trip() {
    let s = |terminations, sse: f64, iae| cefas_control::TrackingSummary {
        n: 4,
        terminations,
        mean_steady_state_error_pct: sse,
        max_steady_state_error_pct: sse,
        mean_iae: iae,
        mean_overshoot_pct: 0.0,
        mean_settling_time: f64::NAN,
        settled: 0,
    };
    assert!(s(0, 5.0, 9.0).is_better_than(&s(1, 0.1, 1.0)));
    assert!(s(0, 1.0, 9.0).is_better_than(&s(0, 5.0, 1.0)));
    assert!(s(2, f64::INFINITY, 1.0).is_better_than(&s(2, f64::INFINITY, 2.0)));
    assert!(!s(0, 1.0, 1.0).is_better_than(&s(0, 1.0, 1.0)));
    assert!(s(0, 1.0, 1.0).meets(2.0) && !s(0, 2.5, 1.0).meets(2.0) && !s(1, 1.0, 1.0).meets(2.0));
    let x = s(3, f64::INFINITY, 7.5);
    let back: cefas_control::TrackingSummary = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
    assert!(back.mean_steady_state_error_pct.is_infinite() && back.mean_settling_time.is_nan());
    assert_eq!((back.terminations, back.mean_iae), (3, 7.5));
}
