//! Property tests that run in CI (issue 18, fuzzing): the identification data-file parser never panics, whatever
//! it is given: [`parse_csv_table`] on arbitrary text and on CSV-shaped text (any separator, ragged rows, empty,
//! non-numeric, non-finite and extreme cells, a time column that may or may not be uniform), [`Layout::apply`]
//! with any column choice and sample time, then the checks `cefas identify` makes before estimating
//! ([`IdData::check_excitation`], detrending, slicing) and a first-order `tfest` on what passes;
//! [`parse_xlsx_table`] on the committed workbook `tests/data/b4_layout.xlsx` with bytes flipped, cut or
//! inserted. `CEFAS_FUZZ_CASES=k` multiplies every case count by `k` (the run recorded in `docs/validation.md`);
//! the seeds of past failures are `proptest-regressions/fuzz.txt`.

use proptest::prelude::*;

use crate::data::{parse_csv_table, parse_xlsx_table, Column, Layout};
use crate::preprocess::{detrend, Detrend};

fn cases(base: u32) -> ProptestConfig {
    let k: u32 = std::env::var("CEFAS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    ProptestConfig::with_cases(base.saturating_mul(k.max(1)))
}

/// A cell as a user's file may hold it.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (-1e3..1e3f64).prop_map(|x| x.to_string()),
        1 => (-5i64..5).prop_map(|x| x.to_string()),
        1 => prop::sample::select(vec![
            "1e308", "-1e308", "1e-320", "NaN", "inf", "-inf", "", " ", "x", "\"1,5\"", "0x10", "1e999", "\"",
        ])
        .prop_map(str::to_string),
        1 => any::<f64>().prop_map(|x| format!("{x:e}")),
    ]
}

fn csv_text() -> impl Strategy<Value = String> {
    (
        prop_oneof![Just(","), Just(";"), Just("\t"), Just(" "), Just("  ")],
        1usize..5,
        0usize..40,
        any::<bool>(),
        prop::collection::vec(prop::collection::vec(cell(), 0..6), 0..40),
        prop_oneof![Just(0.0), Just(0.1), Just(1e-300), Just(1e300), Just(-1.0)],
    )
        .prop_map(|(sep, width, n, header, cells, dt)| {
            let mut s = String::new();
            if header {
                let names: Vec<String> = (0..width).map(|j| format!("c{j}")).collect();
                s += &names.join(sep);
                s.push('\n');
            }
            for k in 0..n.max(cells.len()) {
                // column 0 a time column with step dt (when the generated row is long enough)
                let mut row = vec![format!("{}", k as f64 * dt)];
                match cells.get(k) {
                    Some(c) if k % 3 != 0 => row.extend(c.iter().cloned()),
                    _ => row.extend((1..width).map(|j| format!("{}", ((k * 7 + j * 3) % 11) as f64 - 5.0))),
                }
                s += &row.join(sep);
                s.push('\n');
            }
            s
        })
}

fn layout() -> impl Strategy<Value = Layout> {
    let col = prop_oneof![
        4 => (0usize..5).prop_map(Column::Index),
        1 => Just(Column::Name("c1".into())),
        1 => Just(Column::Name("missing".into())),
    ];
    (
        prop::collection::vec(col.clone(), 0..3),
        prop::collection::vec(col, 0..3),
        any::<bool>(),
        prop_oneof![
            Just(None),
            Just(Some(0.1)),
            Just(Some(0.0)),
            Just(Some(f64::NAN)),
            Just(Some(1e308))
        ],
    )
        .prop_map(|(outputs, inputs, time, ts)| Layout {
            outputs,
            inputs,
            time: time.then_some(Column::Index(0)),
            ts,
            ..Layout::default()
        })
}

/// Everything `cefas identify` does with parsed text before and during a first-order estimate.
fn identify_path(text: &str, layout: &Layout, estimate: bool) {
    let Ok(t) = parse_csv_table(text) else { return };
    let Ok(d) = layout.apply(&t) else { return };
    let n = d.len(0);
    let _ = d.slice(0..n / 2);
    let _ = d.slice(n / 2..n + 1);
    let _ = detrend(&d, Detrend::Linear);
    if d.check_excitation().is_ok() && estimate && d.n_inputs() == 1 && d.n_outputs() == 1 && n <= 64 {
        let _ = crate::tfest(&d, 1, 0, &crate::TfestOptions::default());
    }
}

const WORKBOOK: &[u8] = include_bytes!("../tests/data/b4_layout.xlsx");

/// An edit of the committed workbook: (position fraction, kind, byte).
fn workbook_edit() -> impl Strategy<Value = Vec<(f64, u8, u8)>> {
    prop::collection::vec((0.0..1.0f64, 0u8..4, any::<u8>()), 1..6)
}

fn edited_workbook(edits: &[(f64, u8, u8)]) -> Vec<u8> {
    let mut b = WORKBOOK.to_vec();
    for &(at, kind, byte) in edits {
        let i = ((at * b.len() as f64) as usize).min(b.len().saturating_sub(1));
        match kind {
            0 => b[i] ^= byte | 1,
            1 => b.truncate(i),
            2 => b.insert(i, byte),
            _ => b[i] = byte,
        }
        if b.is_empty() {
            break;
        }
    }
    b
}

proptest! {
    #![proptest_config(cases(3000))]

    #[test]
    fn data_parser_never_panics_on_text(s in "(?s).{0,300}", l in layout()) {
        identify_path(&s, &l, false);
    }

    #[test]
    fn data_parser_never_panics_on_csv_shaped_text(s in csv_text(), l in layout()) {
        identify_path(&s, &l, false);
    }
}

proptest! {
    #![proptest_config(cases(100))]

    #[test]
    fn identification_never_panics_on_parsed_data(s in csv_text(), l in layout()) {
        identify_path(&s, &l, true);
    }

    #[test]
    fn workbook_parser_never_panics_on_edited_files(e in workbook_edit()) {
        let b = edited_workbook(&e);
        if let Ok(t) = parse_xlsx_table(&b, None) {
            let _ = Layout::script_b4().apply(&t);
        }
        let _ = parse_xlsx_table(&b, Some("missing"));
    }
}

/// The committed workbook itself parses (so the edits above start from a valid file).
#[test]
fn the_committed_workbook_parses() {
    let t = parse_xlsx_table(WORKBOOK, None).unwrap();
    assert!(Layout::script_b4().apply(&t).is_ok());
}
