//! Table 5.2 row 1 as the thesis ran it (`study::table_5_2::as_run_linearized_row`), against python-control on
//! the thesis' printed eq. 5.1 (tools/gen_thesis_as_run.py) and the thesis' printed figures.

use cefas_thesis::study::table_5_2::as_run_linearized_row;

#[test]
fn as_run_row_reproduces_table_5_2_row_1() {
    let f: serde_json::Value =
        serde_json::from_str(include_str!("../../../plant/tests/data/thesis_as_run.json")).unwrap();
    let row = as_run_linearized_row();
    assert!(row.stable, "{row:?}");
    let want = |k: &str| f[k].as_f64().unwrap();
    // python-control on eq. 5.1 as printed (4-5 digits) beside cefas' own 20 kg actuator: within 2 %
    for (got, key) in [
        (row.rise, "rise_time_s"),
        (row.settling, "settling_time_s"),
        (row.overshoot, "overshoot_pct"),
        (row.phase_margin, "phase_margin_deg"),
    ] {
        let w = want(key);
        assert!(
            (got - w).abs() < 0.02 * w.abs(),
            "{key}: cefas {got} vs python-control {w}"
        );
    }
    // and the thesis' table 5.2 row 1 (0.03 s, 0.52 s, 14.7 %) within 10 %
    for (got, thesis) in [(row.rise, 0.03), (row.settling, 0.52), (row.overshoot, 14.7)] {
        assert!((got - thesis).abs() < 0.1 * thesis, "cefas {got} vs thesis {thesis}");
    }
}
