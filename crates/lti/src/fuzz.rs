//! Property tests that run in CI (issue 18, fuzzing): the model-file parser, the problem-file parser, `Tf`/`Ss`
//! construction and [`crate::analysis::analyze_model`] with its JSON document never panic, whatever they are
//! given. Inputs: arbitrary text, and JSON documents of the model-file shape with arbitrary shapes (ragged,
//! empty) and numbers (zero, tiny, huge, negative). `CEFAS_FUZZ_CASES=k` multiplies every case count by `k`
//! (the run recorded in `docs/validation.md`).

use proptest::prelude::*;
use serde_json::{json, Value};

use crate::analysis::analyze_model;
use crate::export::analysis_json;
use crate::model_file::{model_from_str, model_from_value};
use crate::problem_file::{riccati_problem, ProblemFile};
use crate::{Ss, Tf};

fn cases(base: u32) -> ProptestConfig {
    let k: u32 = std::env::var("CEFAS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    ProptestConfig::with_cases(base.saturating_mul(k.max(1)))
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -10.0..10.0f64,
        1 => Just(0.0),
        1 => prop_oneof![Just(1e300), Just(-1e300), Just(1e-300), Just(f64::MAX), Just(f64::MIN_POSITIVE)],
        1 => any::<f64>().prop_filter("finite", |x| x.is_finite()),
        1 => (-3i32..4).prop_map(f64::from),
    ]
}

fn vector() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(number(), 0..7)
}

fn matrix() -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop_oneof![
        // square-ish, consistent
        (0usize..4, 0usize..4).prop_flat_map(|(r, c)| prop::collection::vec(prop::collection::vec(number(), c), r)),
        // ragged
        prop::collection::vec(vector(), 0..4),
    ]
}

fn ts() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => Just(Value::Null),
        2 => number().prop_map(|x| json!(x)),
        1 => Just(json!("0.1")),
    ]
}

fn model_doc() -> impl Strategy<Value = Value> {
    prop_oneof![
        (vector(), vector(), ts()).prop_map(|(n, d, t)| json!({"tf": {"num": n, "den": d}, "ts": t})),
        (matrix(), matrix(), matrix(), matrix(), ts())
            .prop_map(|(a, b, c, d, t)| json!({"ss": {"a": a, "b": b, "c": c, "d": d}, "ts": t})),
        (
            prop::collection::vec((number(), number()), 0..5),
            prop::collection::vec((number(), number()), 0..5),
            number(),
            ts()
        )
            .prop_map(|(z, p, k, t)| {
                let pairs = |v: Vec<(f64, f64)>| v.into_iter().map(|(a, b)| json!([a, b])).collect::<Vec<_>>();
                json!({"zpk": {"z": pairs(z), "p": pairs(p), "k": k}, "ts": t})
            }),
        (vector(), vector()).prop_map(|(n, d)| json!({"tf": {"num": n, "den": d, "extra": 1}})),
    ]
}

/// Small models that usually parse, so that the analysis is exercised on most cases.
fn small_model_doc() -> impl Strategy<Value = Value> {
    prop_oneof![
        (
            prop::collection::vec(number(), 1..4),
            prop::collection::vec(number(), 1..6),
            ts()
        )
            .prop_map(|(n, d, t)| json!({"tf": {"num": n, "den": d}, "ts": t})),
        (1usize..5).prop_flat_map(|n| {
            (
                prop::collection::vec(prop::collection::vec(number(), n), n),
                prop::collection::vec(prop::collection::vec(number(), 1), n),
                prop::collection::vec(number(), n),
                number(),
                ts(),
            )
                .prop_map(|(a, b, c, d, t)| json!({"ss": {"a": a, "b": b, "c": [c], "d": [[d]]}, "ts": t}))
        }),
    ]
}

proptest! {
    #![proptest_config(cases(4000))]

    #[test]
    fn model_file_parser_never_panics_on_text(s in ".{0,200}") {
        let _ = model_from_str(&s);
        let _ = ProblemFile::parse("fuzz.json", &s);
    }

    #[test]
    fn model_file_parser_never_panics_on_model_shaped_json(v in model_doc()) {
        let _ = model_from_value(&v);
        let _ = model_from_str(&v.to_string());
    }

    #[test]
    fn tf_and_ss_construction_never_panic(n in vector(), d in vector(), a in matrix(), b in matrix(), c in matrix()) {
        let _ = Tf::new(&n, &d);
        let rows = |m: &Vec<Vec<f64>>| crate::linalg::from_rows("m", m);
        if let (Ok(a), Ok(b), Ok(c)) = (rows(&a), rows(&b), rows(&c)) {
            let d = crate::Mat::zeros(c.nrows(), b.ncols());
            let _ = Ss::new(a, b, c, d);
        }
    }
}

proptest! {
    #![proptest_config(cases(300))]

    #[test]
    fn analysis_never_panics(v in small_model_doc()) {
        if let Ok(m) = model_from_value(&v) {
            if std::env::var("CEFAS_FUZZ_TRACE").is_ok() {
                eprintln!("analyze {v}");
            }
            let a = analyze_model(&m);
            let doc = analysis_json(&a);
            prop_assert!(doc.get("poles").is_some());
        }
    }

    #[test]
    fn riccati_problems_never_panic(a in matrix(), b in matrix(), q in matrix(), r in matrix()) {
        let p = ProblemFile::parse("fuzz.json", &json!({"a": a, "b": b, "q": q, "r": r}).to_string());
        if let Ok(p) = p {
            let _ = riccati_problem(&p, false);
            let _ = riccati_problem(&p, true);
        }
    }
}

/// The inputs on which the properties above failed (kept in `proptest-regressions/fuzz.txt` too): each used to
/// hang or panic and now finishes.
#[test]
fn the_cases_fuzzing_found_finish() {
    // A denominator led by 2.2e-308: its companion matrix overflows, and balancing looped forever on it.
    let t = Tf::new(
        &[5.96, 1.7976931348623157e308, 1e-300],
        &[2.2250738585072014e-308, 8.0e-309, -2.32, 0.0, 8.72],
    );
    if let Ok(t) = t {
        let _ = t.poles();
    }
    // 0.54/(s + 2.2e-308): a step horizon of 1e308 s overflowed the sample count of the step information.
    let m = crate::Model::Tf(Tf::new(&[0.54], &[1.0, 2.2250738585072014e-308]).unwrap());
    let doc = analysis_json(&analyze_model(&m));
    assert!(doc.get("step_info").is_some());
    // ts = 1e-308: the Nyquist frequency is infinite and the margin grid overflowed its point count.
    let s = r#"{"ss": {"a": [[0]], "b": [[0]], "c": [[0]], "d": [[0]]}, "ts": 9.94671220771904e-309}"#;
    if let Ok(m) = model_from_str(s) {
        let _ = analysis_json(&analyze_model(&m));
    }
}
