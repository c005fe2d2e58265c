//! Property tests that run in CI (issue 18, fuzzing): the report's scenario parser (`cefas reproduce --config`,
//! `cefas report`: TOML into [`Config`], then [`Config::validate`] and `quicken`) never panics, whatever it is
//! given: arbitrary text, and TOML documents of the scenario's shape with every table and key of the scenario,
//! unknown keys, and values of every type (integers negative and beyond 64 bits, floats from subnormal to inf and
//! nan, strings, booleans, arrays). `CEFAS_FUZZ_CASES=k` multiplies every case count by `k` (the run recorded in
//! `docs/validation.md`); seeds of past failures are kept in `proptest-regressions/scenario_fuzz.txt` beside this
//! file and repeated in [`scenario_cases_fuzzing_found_finish`].

use cefas_thesis::report::Config;
use proptest::prelude::*;

fn cases(base: u32) -> ProptestConfig {
    let k: u32 = std::env::var("CEFAS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    ProptestConfig::with_cases(base.saturating_mul(k.max(1)))
}

/// The scenario's tables and keys (`crates/thesis/src/report/scenario.rs`), with one unknown key each.
const KEYS: &[(&str, &[&str])] = &[
    ("", &["seed", "colour"]),
    ("models", &["impulse_t_final", "impulse_points", "extra"]),
    ("stability", &["nyquist_points", "extra"]),
    ("actuator", &["step_voltage", "t_final", "extra"]),
    (
        "identification",
        &[
            "draft_fraction",
            "estimation_samples",
            "max_iterations",
            "enforce_stability",
            "extra",
        ],
    ),
    ("line_pid", &["pressure", "step_percent", "ts", "t_final", "extra"]),
    ("rl", &["episodes", "seed", "references", "extra"]),
    ("plant", &["preset", "params", "extra"]),
    ("data", &["file", "file00", "extra"]),
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => (0i64..2000).prop_map(|x| x.to_string()),
        2 => (-1e3..1e3f64).prop_map(|x| format!("{x:?}")),
        1 => prop::sample::select(vec![
            "-1", "0", "9223372036854775807", "99999999999999999999", "1e308", "5e-324", "nan", "inf", "-inf",
            "0.0", "true", "\"thesis-as-run\"", "\"default\"", "\"/nonexistent/file.toml\"", "\"\"", "[1, 2]",
            "{}", "1979-05-27",
        ])
        .prop_map(str::to_string),
        1 => any::<f64>().prop_map(|x| format!("{x:?}").replace("NaN", "nan")),
    ]
}

fn scenario() -> impl Strategy<Value = String> {
    prop::collection::vec((0..KEYS.len(), 0usize..8, value()), 0..8).prop_map(|entries| {
        // keys grouped by table, the root table first (TOML needs root keys before any [table])
        let mut s = String::new();
        for t in 0..KEYS.len() {
            let (table, keys) = KEYS[t];
            let mine: Vec<_> = entries.iter().filter(|(i, _, _)| *i == t).collect();
            if mine.is_empty() {
                continue;
            }
            if !table.is_empty() {
                s += &format!("[{table}]\n");
            }
            for (_, k, v) in mine {
                s += &format!("{} = {v}\n", keys[*k % keys.len()]);
            }
        }
        s
    })
}

/// What the report does with a scenario file's text (`read_scenario`, then `validate`, then `--quick`).
fn parse_and_check(text: &str) {
    if let Ok(mut c) = toml::from_str::<Config>(text) {
        let _ = c.validate();
        c.quicken();
        let _ = c.validate();
    }
}

proptest! {
    #![proptest_config(cases(3000))]

    #[test]
    fn scenario_parser_never_panics_on_text(s in "(?s).{0,200}") {
        let _ = toml::from_str::<Config>(&s);
    }
}

proptest! {
    #![proptest_config(cases(400))]

    #[test]
    fn scenario_parser_never_panics_on_scenario_shaped_toml(s in scenario()) {
        parse_and_check(&s);
    }
}

/// Scenario files fuzzing and the hardening review tried by hand: each finishes with an error naming the key
/// (or, for the valid ones, passes), without a panic.
#[test]
fn scenario_cases_fuzzing_found_finish() {
    for (text, key) in [
        ("", None),
        (
            "[models]\nimpulse_points = 99999999999999999999\n",
            Some("impulse_points"),
        ),
        ("[line_pid]\nts = nan\n", Some("line_pid.ts")),
        ("[line_pid]\npressure = 1e308\n", Some("line_pid.pressure")),
        ("[actuator]\nt_final = inf\n", Some("actuator.t_final")),
        ("[rl]\nepisodes = 0\n", Some("rl.episodes")),
        ("[rl]\nseed = -1\n", Some("seed")),
        ("[plant]\npreset = \"nope\"\n", Some("plant.preset")),
        ("[data]\nfile00 = \"x.csv\"\n", Some("data.file00")),
        ("[identification]\ndraft_fraction = 5e-324\n", None),
    ] {
        let r = toml::from_str::<Config>(text)
            .map_err(anyhow::Error::from)
            .and_then(|c| c.validate().map(|_| c));
        match (r, key) {
            (Ok(_), None) => {}
            (Err(e), Some(k)) => assert!(format!("{e:#}").contains(k), "{text:?}: {e:#}"),
            (r, k) => panic!("{text:?}: {:?}, expected an error naming {k:?}", r.map(|_| ())),
        }
    }
}
