//! Training: bit-identical runs for the same seed, and a killed run resumed from its last checkpoint ends with the
//! same networks and log as an uninterrupted one.

mod common_plants;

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

#[test]
fn corrupt_checkpoint_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("checkpoint.bin");
    std::fs::write(&p, b"nonsense").unwrap();
    let e = Trainer::resume(short_env(), &p, None).unwrap_err();
    assert!(e.to_string().contains("checkpoint"), "{e}");
}
