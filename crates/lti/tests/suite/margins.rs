//! Gain/phase/stability margins against python-control 0.10.1 `stability_margins` (minimum and all
//! crossings, 1e-6), sensitivity peaks and the balanced disk margin against a 400 001-point numpy grid.

use cefas_lti::model_file::model_from_value;
use cefas_lti::response::margins::{
    all_margins, all_margins_tf, disk_margin_tf, margins, margins_tf, sensitivity_peaks_tf, AllMargins,
};
use cefas_lti::{Model, Tf};
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/response_margins.json"))
        .expect("fixture");
    serde_json::from_str(&s).expect("json")
}

/// `None` (JSON null) means infinite (margins) or NaN (frequencies).
fn num(v: &Value, inf: bool) -> f64 {
    v.as_f64().unwrap_or(if inf { f64::INFINITY } else { f64::NAN })
}

fn same(a: f64, b: f64, tol: f64) -> bool {
    (a.is_nan() && b.is_nan())
        || (a.is_infinite() && b.is_infinite() && a.signum() == b.signum())
        || (a - b).abs() <= tol * b.abs().max(1e-12)
}

fn list(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| num(x, true)).collect()
}

fn margins_of(case: &Value) -> AllMargins {
    match model_from_value(&case["model"]).unwrap() {
        Model::Tf(tf) => all_margins_tf(&tf).unwrap(),
        m => all_margins(&m.to_ss().unwrap()).unwrap(),
    }
}

#[test]
fn minimum_margins_match_stability_margins() {
    let fx = fixture();
    let mut n = 0;
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let am = margins_of(case);
        let m = am.minimum();
        let checks = [
            ("gm", m.gain_margin, num(&case["gm"], true)),
            ("wpc", m.gm_frequency, num(&case["wpc"], false)),
            ("pm", m.phase_margin, num(&case["pm"], true)),
            ("wgc", m.pm_frequency, num(&case["wgc"], false)),
            ("sm", m.stability_margin, num(&case["sm"], true)),
            ("wms", m.sm_frequency, num(&case["wms"], false)),
        ];
        for (k, ours, r) in checks {
            // The stability-margin frequency sits at a flat minimum: 1e-4 there, 1e-6 everywhere else.
            let tol = if k == "wms" { 1e-4 } else { 1e-6 };
            assert!(same(ours, r, tol), "{name} {k}: {ours} vs python-control {r}\n{am:?}");
        }
        assert_eq!(
            am.closed_loop_stable,
            case["closed_loop_stable"].as_bool().unwrap(),
            "{name}"
        );
        n += 1;
    }
    assert!(n >= 25, "{n}");
}

#[test]
fn all_crossings_match_returnall() {
    let fx = fixture();
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let am = margins_of(case);
        for (ours_w, ours_v, rw, rv, what) in [
            (
                &am.gm_frequencies,
                &am.gain_margins,
                "all_wpc",
                "all_gm",
                "phase crossovers",
            ),
            (
                &am.pm_frequencies,
                &am.phase_margins,
                "all_wgc",
                "all_pm",
                "gain crossovers",
            ),
        ] {
            let (rw, rv) = (list(&case[rw]), list(&case[rv]));
            assert_eq!(ours_w.len(), rw.len(), "{name} {what}: {ours_w:?} vs {rw:?}");
            for k in 0..rw.len() {
                assert!(
                    same(ours_w[k], rw[k], 1e-6),
                    "{name} {what} w: {} vs {}",
                    ours_w[k],
                    rw[k]
                );
                assert!(
                    same(ours_v[k], rv[k], 1e-6),
                    "{name} {what} value: {} vs {}",
                    ours_v[k],
                    rv[k]
                );
            }
        }
    }
}

#[test]
fn sensitivity_peaks_and_disk_margin_match_fine_grid() {
    let fx = fixture();
    let mut n = 0;
    for case in fx["cases"].as_array().unwrap() {
        let Model::Tf(tf) = model_from_value(&case["model"]).unwrap() else {
            continue;
        };
        if tf.domain().is_discrete() {
            continue;
        }
        let name = case["name"].as_str().unwrap();
        let p = sensitivity_peaks_tf(&tf).unwrap();
        // The refined supremum is never below the grid maximum and within 1e-6 of it.
        let (ms, mt) = (num(&case["ms"], true), num(&case["mt"], true));
        if ms.is_infinite() || mt.is_infinite() {
            // |1 + L| = 0 on the grid (e.g. L(0) = -1): the peak is infinite.
            assert!(p.ms.is_infinite() || p.mt.is_infinite(), "{name}: {p:?}");
            continue;
        }
        assert!(
            p.ms >= ms * (1.0 - 1e-9) && p.ms <= ms * (1.0 + 1e-6),
            "{name} Ms {} vs {ms}",
            p.ms
        );
        assert!(
            p.mt >= mt * (1.0 - 1e-9) && p.mt <= mt * (1.0 + 1e-6),
            "{name} Mt {} vs {mt}",
            p.mt
        );
        let dm = disk_margin_tf(&tf).unwrap();
        if case["closed_loop_stable"].as_bool().unwrap() {
            let alpha = 2.0 / num(&case["st_peak"], true);
            assert!(same(dm.alpha, alpha, 1e-6), "{name} alpha {} vs {alpha}", dm.alpha);
        } else {
            assert_eq!(dm.alpha, 0.0);
        }
        n += 1;
    }
    assert!(n >= 15);
}

#[test]
fn textbook_cases() {
    // L = 1/(s+1)^3: GM = 8 at sqrt(3); no gain crossover.
    let l = Tf::new(&[1.0], &[1.0, 3.0, 3.0, 1.0]).unwrap();
    let m = margins_tf(&l).unwrap();
    assert!((m.gain_margin - 8.0).abs() < 1e-10 && (m.gm_frequency - 3f64.sqrt()).abs() < 1e-10);
    assert!(m.phase_margin.is_infinite() && m.pm_frequency.is_nan());
    // L = 2/(s (s + 1)) via state space equals the transfer-function path.
    let l = Tf::new(&[2.0], &[1.0, 1.0, 0.0]).unwrap();
    let a = margins_tf(&l).unwrap();
    let b = margins(&cefas_lti::convert::tf2ss(&l).unwrap()).unwrap();
    assert!((a.phase_margin - b.phase_margin).abs() < 1e-9 && (a.pm_frequency - b.pm_frequency).abs() < 1e-9);
    // Disk margin of L = 1/s: S - T = (s - 1)/(s + 1), |S - T| = 1, alpha = 2: gains [0, inf), phase 90 deg.
    let dm = disk_margin_tf(&Tf::new(&[1.0], &[1.0, 0.0]).unwrap()).unwrap();
    assert!((dm.alpha - 2.0).abs() < 1e-9 && dm.gain_low.abs() < 1e-9 && (dm.phase_deg - 90.0).abs() < 1e-6);
    // Improper loops (a PID with an ideal derivative) have margins since issue 18 (they were rejected before);
    // their values are checked against python-control in scale::margins_of_an_improper_loop.
    assert!(margins_tf(&Tf::new(&[1.0, 0.0, 0.0], &[1.0, 1.0]).unwrap()).is_ok());
}

#[test]
fn global_stability_margin_includes_the_end_points() {
    use cefas_lti::response::margins::global_stability_margin_tf;
    // 2/(s+1): |1 + L| = |(jw + 3)/(jw + 1)| falls from 3 at w = 0 to 1 as w -> inf (no interior minimum).
    let l = cefas_lti::Tf::new(&[2.0], &[1.0, 1.0]).unwrap();
    let (v, w) = global_stability_margin_tf(&l).unwrap();
    assert!((v - 1.0).abs() < 1e-9 && w.is_infinite(), "{v} at {w}");
    // -0.5/(s+1): |1 + L| = |(jw + 0.5)/(jw + 1)| is smallest at w = 0: 0.5.
    let l = cefas_lti::Tf::new(&[-0.5], &[1.0, 1.0]).unwrap();
    let (v, w) = global_stability_margin_tf(&l).unwrap();
    assert!((v - 0.5).abs() < 1e-12 && w == 0.0, "{v} at {w}");
    // A lightly damped loop: 0.5 / (s^2 + 0.02 s + 1) has |1 + L| minimal near the resonance; against a
    // brute-force search on 2e6 points (Horner on the polynomials).
    let l = cefas_lti::Tf::new(&[-1.5], &[1.0, 0.02, 1.0]).unwrap();
    let (v, _) = global_stability_margin_tf(&l).unwrap();
    let brute = (0..2_000_000)
        .map(|k| {
            let w = 10f64.powf(-2.0 + 4.0 * k as f64 / 2e6);
            let s = cefas_lti::C64::new(0.0, w);
            (cefas_lti::C64::new(-1.5, 0.0) / (s * s + s * 0.02 + 1.0) + 1.0).norm()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(
        v <= brute * (1.0 + 1e-6) && v >= brute * (1.0 - 1e-3),
        "{v} vs brute force {brute}"
    );
}
