//! `--preset` on the plant commands: `cefas model actuator --preset thesis-as-run --json` gives eq. 5.1's
//! coefficients to the printed digits (expected values: the thesis' printed eq. 5.1, committed in
//! crates/plant/tests/data/thesis_as_run.json by tools/gen_thesis_as_run.py).

use crate::cefas_command as cefas;

fn nums(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn model_actuator_with_the_thesis_as_run_preset_gives_eq_5_1() {
    let out = cefas()
        .args(["model", "actuator", "--preset", "thesis-as-run", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tf = &doc["transfer_functions"]["position"];
    let (num, den) = (nums(&tf["num"]), nums(&tf["den"]));
    let f: serde_json::Value =
        serde_json::from_str(include_str!("../../../plant/tests/data/thesis_as_run.json")).unwrap();
    let (want_num, want_den) = (nums(&f["eq51_num"]), nums(&f["eq51_den"]));
    let lead = den[0];
    assert_eq!(den.len(), 8);
    for k in 0..7 {
        let rel = (den[k] / lead - want_den[k]).abs() / want_den[k].abs();
        assert!(
            rel < 2.5e-4,
            "den[{k}]: {} vs eq. 5.1 {} ({rel:.1e})",
            den[k] / lead,
            want_den[k]
        );
    }
    assert!(
        (den[7] / lead).abs() < 1e-9 * den[6] / lead,
        "constant term {}",
        den[7] / lead
    );
    let num: Vec<f64> = num.into_iter().skip_while(|v| *v == 0.0).map(|v| v / lead).collect();
    for k in 0..2 {
        let rel = (num[k] - want_num[k]).abs() / want_num[k].abs();
        assert!(
            rel < 2.5e-4,
            "num[{k}]: {} vs eq. 5.1 {} ({rel:.1e})",
            num[k],
            want_num[k]
        );
    }
}

#[test]
fn an_unknown_preset_or_a_preset_beside_a_parameter_file_is_refused() {
    let out = cefas()
        .args(["model", "actuator", "--preset", "nope", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("preset") && err.contains("thesis-as-run"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.toml");
    std::fs::write(&p, "").unwrap();
    let out = cefas()
        .args([
            "simulate",
            "line",
            "--step",
            "1",
            "--preset",
            "thesis-as-run",
            "--params",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--preset"));
}
