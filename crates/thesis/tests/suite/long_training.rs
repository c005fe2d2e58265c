//! The acceptance runs (not unit tests: a minute or more each, run with `--ignored`): train with the defaults of
//! `cefas train --plant tf21_sys|line` ([`cefas_thesis::study::presets`]) and seed 1, evaluating the deterministic policy
//! every `train.eval_every` episodes on the 20 references of seed 2024 and keeping the best (the evaluation
//! callback); the kept policy tracks the 20 references without termination with a mean steady-state error under
//! 2 % of the reference. `cefas train --plant tf21_sys|line --seed 1` runs the same training bit for bit
//! (docs/validation.md, "Reinforcement learning"). `CEFAS_RL_EPISODES` and `CEFAS_RL_SEED` override the preset's
//! episodes and the seed; tf71 is here for the record (it does not meet the criterion).

use cefas_plant::registry;
use cefas_rl::evaluate::PolicyEvaluator;
use cefas_rl::train::{RunOptions, Trainer};
use cefas_rl::{ThesisEnv, ThesisEvaluator};
use cefas_thesis::study::presets;

fn env_var<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

fn run(name: &str) {
    let build = || registry::find(name).unwrap().build().unwrap();
    let plant = build();
    let mut p = presets::preset(name).unwrap();
    if let Some(n) = env_var("CEFAS_RL_EPISODES") {
        p.train.max_episodes = n;
    }
    let seed = env_var("CEFAS_RL_SEED").unwrap_or(1);
    let env = ThesisEnv::new(plant, p.env.clone()).unwrap();
    let mut t = Trainer::new(env, p.agent.clone(), p.train.clone(), seed).unwrap();
    let plant_for_test = build();
    let ev = ThesisEvaluator::new(build(), p.env.clone(), p.train.eval_references, p.train.eval_seed).unwrap();
    t.set_evaluator(Box::new(ev));
    let t0 = std::time::Instant::now();
    t.train(&RunOptions::default()).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    for e in &t.evaluations {
        let s = &e.summary;
        eprintln!(
            "{name} ep {:>3} ({:>6} steps): term {:>2}, mean sse {:8.3} %, max {:8.3} %{}",
            e.episode,
            e.total_steps,
            s.terminations,
            s.mean_steady_state_error_pct,
            s.max_steady_state_error_pct,
            if e.best { "  best so far" } else { "" }
        );
    }
    let best = t.best.as_ref().expect("the evaluation callback kept a policy");
    eprintln!(
        "{name}: {} episodes ({} steps) in {wall:.0} s; kept the policy of episode {}: {} terminations, mean \
         steady-state error {:.3} %",
        t.log.len(),
        t.total_steps,
        best.episode,
        best.summary.terminations,
        best.summary.mean_steady_state_error_pct
    );
    // Selected on the validation references (seed 7); judged on the held-out test references of seed 2024.
    assert_ne!(p.train.eval_seed, 2024, "selection and test sets must differ");
    let mut test = ThesisEvaluator::new(plant_for_test, p.env.clone(), 20, 2024).unwrap();
    let s = test.evaluate(&best.policy).unwrap();
    eprintln!(
        "{name}: test set (seed 2024): {} terminations, mean steady-state error {:.3} %",
        s.terminations, s.mean_steady_state_error_pct
    );
    assert!(
        s.meets(2.0),
        "{name}: the kept policy (episode {}) has {} terminations and mean steady-state error {:.3} % on the test set",
        best.episode,
        s.terminations,
        s.mean_steady_state_error_pct
    );
    // the kept policy written by `cefas train` is re-evaluated by `cefas evaluate`: check it is what was scored
    assert_eq!(t.selected_policy(), best.policy);
}

#[test]
#[ignore]
fn tf21_sys_learns_to_track() {
    run("tf21_sys");
}

#[test]
#[ignore]
fn line_learns_to_track() {
    run("line");
}

#[test]
#[ignore]
fn tf71_record() {
    run("tf71");
}
