//! The report's sections "rolling" (tables 3.1/3.2 as used, figs. 3.5/3.6) and "review" (table 3.3, the thesis'
//! statements against cefas' computations), run through the library without the binary.

use cefas_thesis::report::document::{Cell, Outcome, Section};
use cefas_thesis::report::{run, ReportOptions};

fn sections() -> Vec<(String, Section)> {
    let dir = tempfile::tempdir().unwrap();
    let opts = ReportOptions {
        out: dir.path().to_path_buf(),
        quick: true,
        only: vec!["rolling".into(), "review".into()],
        progress: false,
    };
    let r = run(Default::default(), &opts).unwrap();
    r.entries
        .into_iter()
        .map(|e| match e.outcome {
            Outcome::Done(s) => (e.id, s),
            other => panic!("section {} did not complete: {other:?}", e.id),
        })
        .collect()
}

fn text(c: &Cell) -> String {
    match c {
        Cell::Text(s) => s.clone(),
        Cell::Num(v) => v.to_string(),
        Cell::Empty => String::new(),
    }
}

#[test]
fn rolling_and_review_sections_hold_the_tables_and_figures() {
    let all = sections();
    assert_eq!(all.len(), 2, "{:?}", all.iter().map(|s| &s.0).collect::<Vec<_>>());
    let rolling = &all.iter().find(|s| s.0 == "rolling").unwrap().1;
    let names: Vec<&str> = rolling.tables.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["table3_1_rolling", "table3_2_actuator"]);
    assert_eq!(rolling.figures.len(), 2);
    // table 3.2: the load mass differs between the default (2000 kg) and the preset (20 kg)
    let t32 = &rolling.tables[1];
    let load = t32.rows.iter().find(|r| text(&r[0]).starts_with("load mass")).unwrap();
    assert_eq!((text(&load[1]), text(&load[2])), ("2000".to_string(), "20".to_string()));

    let review = &all.iter().find(|s| s.0 == "review").unwrap().1;
    let t33 = review.tables.iter().find(|t| t.name == "table3_3_experiments").unwrap();
    assert_eq!(t33.rows.len(), 4);
    let claims = review.tables.iter().find(|t| t.name == "thesis_claims").unwrap();
    assert!(claims.rows.len() >= 7);
    // the actuator is found observable, with its smallest PBH margin shown
    assert!(
        text(&claims.rows[0][2]).starts_with("controllable and observable"),
        "{:?}",
        claims.rows[0]
    );
    // the force capacity: stall force some three orders of magnitude below the roll force
    let force = text(&claims.rows[3][3]);
    let nums: Vec<f64> = force
        .split(|c: char| c.is_whitespace())
        .filter_map(|w| w.parse::<f64>().ok())
        .collect();
    let (stall, roll) = (nums[0], *nums.last().unwrap());
    assert!(roll / stall > 100.0, "{force}");
}

#[test]
fn rl_on_the_thesis_plants_finds_the_dip_where_a_rhp_zero_is() {
    let dir = tempfile::tempdir().unwrap();
    let opts = ReportOptions {
        out: dir.path().to_path_buf(),
        quick: true,
        only: vec!["rl_plants".into()],
        progress: false,
    };
    let r = run(Default::default(), &opts).unwrap();
    let s = match &r.entries[0].outcome {
        Outcome::Done(s) => s,
        other => panic!("{other:?}"),
    };
    let t = &s.tables[0];
    assert_eq!(t.rows.len(), 3, "{:?} / notes {:?}", t.rows, s.notes);
    let num = |c: &Cell| match c {
        Cell::Num(v) => *v,
        other => panic!("{other:?}"),
    };
    for row in &t.rows {
        let (plant, rhp) = (text(&row[0]), num(&row[1]));
        // tf71 and tf051 are non-minimum phase; the line's linear model is not
        let want = if plant == "line" { 0.0 } else { 1.0 };
        assert!(
            rhp >= want && (plant != "line" || rhp == 0.0),
            "{plant}: {rhp} RHP zeros"
        );
    }
}
