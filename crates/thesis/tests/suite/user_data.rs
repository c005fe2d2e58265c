//! The report on a user's own data (`[data]` of the scenario, script B.4's layout): chapter 3.2's identification
//! runs on the committed example `examples/user_data/act_data01.csv` (tools/gen_user_data_example.py: zone (0,0)
//! is `3e6 * 1.5/(s + 1.5)` Pa/V, zone (-1.25,0) `2e6 * 4/(s + 2)^2` Pa/V, sampled at 0.1 s with noise).

use cefas_thesis::report::document::{Cell, Outcome, Table};
use cefas_thesis::report::{run, Config, ReportOptions};

fn num(c: &Cell) -> f64 {
    match c {
        Cell::Num(v) => *v,
        other => panic!("not a number: {other:?}"),
    }
}

fn col(t: &Table, name: &str) -> usize {
    t.header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("{name} not in {:?}", t.header))
}

#[test]
fn a_report_on_user_data_identifies_models_from_that_data() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = Config::default();
    cfg.data.file = Some(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/user_data/act_data01.csv").into());
    let opts = ReportOptions {
        out: dir.path().to_path_buf(),
        quick: true,
        only: vec!["identification".into()],
        progress: false,
    };
    let r = run(cfg, &opts).unwrap();
    let s = match &r.entries[0].outcome {
        Outcome::Done(s) => s,
        other => panic!("{other:?}"),
    };
    assert!(s.text[0].contains("act_data01.csv"), "{}", s.text[0]);
    let tfs = s.tables.iter().find(|t| t.name == "identified_tfs").unwrap();
    let sweep = s.tables.iter().find(|t| t.name == "identification").unwrap();
    // zone (0,0): tf051's DC gain is the data's 3.0e6 Pa/V, zone (-1.25,0): tf71's is 2.0e6 Pa/V
    for (name, want) in [("tf051", 3.0e6), ("tf71", 2.0e6)] {
        let row = tfs
            .rows
            .iter()
            .find(|r| matches!(&r[0], Cell::Text(n) if n == name))
            .unwrap_or_else(|| panic!("{name} not in identified_tfs"));
        let dc = num(&row[col(tfs, "DC gain cefas (Pa/V)")]);
        assert!(
            (dc - want).abs() < 0.03 * want,
            "{name} DC gain {dc}, the data's {want}"
        );
    }
    let fit = |name: &str| {
        let r = sweep
            .rows
            .iter()
            .find(|r| matches!(&r[0], Cell::Text(n) if n == name))
            .unwrap();
        num(&r[col(sweep, "fit estimation (%)")])
    };
    assert!(fit("tf010") > 95.0, "tf010 fit {}", fit("tf010"));
    // zone (-1.25,0): the best of its models fits the second-order data
    let best = ["tf71", "tf43", "tf73", "tf51", "tf41"]
        .iter()
        .filter(|n| sweep.rows.iter().any(|r| matches!(&r[0], Cell::Text(m) if m == *n)))
        .map(|n| fit(n))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(best > 95.0, "best zone (-1.25,0) fit {best}");
}

#[test]
fn bad_data_settings_are_refused_naming_the_key() {
    let mut cfg = Config::default();
    cfg.data.file00 = Some("x.csv".into());
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("data.file00"), "{e}");
    let mut cfg = Config::default();
    cfg.plant.preset = Some("nope".into());
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("plant.preset"), "{e}");
}
