//! stepinfo against a MATLAB-definition reference computed in numpy on a 200 001-point grid with linear
//! interpolation of the crossings (tools/gen_lti_response.py, `matlab_stepinfo`), relative 1e-3.

use cefas_lti::model_file::model_from_value;
use cefas_lti::response::stepinfo::{stepinfo, stepinfo_data, stepinfo_tf, StepInfo, StepInfoOptions};
use cefas_lti::Tf;
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/response_stepinfo.json"
    ))
    .expect("fixture");
    serde_json::from_str(&s).expect("json")
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-3 * b.abs() + 1e-9 * scale
}

#[test]
fn stepinfo_matches_fine_grid_reference() {
    let fx = fixture();
    let opts = StepInfoOptions::default();
    let mut checked = 0;
    let mut worst = (0.0f64, String::new());
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let ss = model_from_value(&case["model"]).unwrap().to_ss().unwrap();
        let info = stepinfo(&ss, &opts).unwrap();
        if !case["stable"].as_bool().unwrap() {
            for row in &info {
                for si in row {
                    assert!(
                        si.rise_time.is_nan() && si.settling_time.is_nan() && si.peak.is_nan(),
                        "{name}: {si:?}"
                    );
                }
            }
            continue;
        }
        for ch in case["channels"].as_array().unwrap() {
            let (i, j) = (
                ch["output"].as_u64().unwrap() as usize,
                ch["input"].as_u64().unwrap() as usize,
            );
            let si: StepInfo = info[i][j];
            let yf = ch["y_final"].as_f64().unwrap();
            let tfinal = ch["t_final"].as_f64().unwrap();
            let mut check = |field: &str, ours: f64, scale: f64| {
                let Some(r) = ch.get(field).and_then(|v| v.as_f64()) else {
                    assert!(ours.is_nan(), "{name} y{i}u{j} {field}: expected NaN, got {ours}");
                    return;
                };
                let e = (ours - r).abs() / r.abs().max(1e-300);
                if r != 0.0 && e > worst.0 {
                    worst = (e, format!("{name} y{i}u{j} {field}"));
                }
                assert!(
                    close(ours, r, scale),
                    "{name} y{i}u{j} {field}: {ours} vs reference {r}"
                );
            };
            check("rise_time", si.rise_time, tfinal);
            check("settling_time", si.settling_time, tfinal);
            let rpt = ch["peak_time"].as_f64().unwrap();
            let creeping = rpt >= tfinal * (1.0 - 1e-9);
            if creeping {
                // The bound reached as t -> inf is y_final; the reference's sampled value depends on its horizon
                // and lies within half the settling band of it.
                let (ours, key) = if yf > 0.0 {
                    (si.settling_max, "settling_max")
                } else {
                    (si.settling_min, "settling_min")
                };
                assert!((ours - yf).abs() <= 1e-12 * yf.abs(), "{name} {key}: {ours} vs {yf}");
                assert!((ch[key].as_f64().unwrap() - yf).abs() <= 0.01 * yf.abs());
                let (ours, key) = if yf > 0.0 {
                    (si.settling_min, "settling_min")
                } else {
                    (si.settling_max, "settling_max")
                };
                check(key, ours, yf.abs());
            } else {
                check("settling_min", si.settling_min, yf.abs());
                check("settling_max", si.settling_max, yf.abs());
            }
            check("overshoot", si.overshoot, 100.0);
            check("undershoot", si.undershoot, 100.0);
            if creeping {
                // Monotone approach: the supremum |y_final| is reached only as t -> inf.
                assert!(si.peak_time.is_infinite(), "{name}: peak time {}", si.peak_time);
                assert!((si.peak - yf.abs()).abs() <= 1e-12 * yf.abs());
                assert!((ch["peak"].as_f64().unwrap() - yf.abs()).abs() <= 0.01 * yf.abs());
            } else {
                check("peak", si.peak, yf.abs());
                check("peak_time", si.peak_time, tfinal);
            }
            checked += 1;
        }
    }
    assert!(checked >= 25, "only {checked} channels");
    eprintln!(
        "stepinfo: {checked} channels, worst relative deviation {:.2e} ({})",
        worst.0, worst.1
    );
}

#[test]
fn second_order_closed_forms() {
    // zeta = 0.5, wn = 2: overshoot exp(-pi zeta / sqrt(1 - zeta^2)), peak time pi / (wn sqrt(1 - zeta^2)).
    let g = Tf::new(&[4.0], &[1.0, 2.0, 4.0]).unwrap();
    let si = stepinfo_tf(&g, &StepInfoOptions::default()).unwrap();
    let z: f64 = 0.5;
    let os = 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
    let tp = std::f64::consts::PI / (2.0 * (1.0 - z * z).sqrt());
    assert!((si.overshoot - os).abs() < 1e-9 * os, "{} vs {os}", si.overshoot);
    assert!((si.peak_time - tp).abs() < 1e-6 * tp, "{} vs {tp}", si.peak_time);
    assert!((si.peak - (1.0 + os / 100.0)).abs() < 1e-12);
    // First-order lag 1/(s+1): rise ln 9, settling ln 50.
    let g = Tf::new(&[1.0], &[1.0, 1.0]).unwrap();
    let si = stepinfo_tf(&g, &StepInfoOptions::default()).unwrap();
    assert!((si.rise_time - 9f64.ln()).abs() < 1e-10, "{}", si.rise_time);
    assert!((si.settling_time - 50f64.ln()).abs() < 1e-10, "{}", si.settling_time);
}

#[test]
fn data_form_and_options() {
    let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
    let y: Vec<f64> = t.iter().map(|x| 1.0 - (-x).exp()).collect();
    let si = stepinfo_data(&t, &y, 1.0, 0.0, &StepInfoOptions::default()).unwrap();
    assert!((si.rise_time - 9f64.ln()).abs() < 1e-4);
    let o = StepInfoOptions {
        settling_threshold: 0.05,
        rise_limits: (0.05, 0.95),
    };
    let si = stepinfo_data(&t, &y, 1.0, 0.0, &o).unwrap();
    assert!((si.settling_time - 20f64.ln()).abs() < 1e-4);
    assert!((si.rise_time - (20f64.ln() - (1.0f64 / 0.95).ln())).abs() < 1e-4);
    let bad = StepInfoOptions {
        settling_threshold: 1.5,
        ..Default::default()
    };
    assert!(stepinfo_data(&t, &y, 1.0, 0.0, &bad)
        .unwrap_err()
        .to_string()
        .contains("settling_threshold"));
    assert!(stepinfo_data(&t, &y[1..], 1.0, 0.0, &StepInfoOptions::default()).is_err());
    // Offset initial value: characteristics relative to y_init.
    let y2: Vec<f64> = y.iter().map(|v| 3.0 + 2.0 * v).collect();
    let si2 = stepinfo_data(&t, &y2, 5.0, 3.0, &StepInfoOptions::default()).unwrap();
    let si1 = stepinfo_data(&t, &y, 1.0, 0.0, &StepInfoOptions::default()).unwrap();
    assert!((si2.rise_time - si1.rise_time).abs() < 1e-12);
    assert!((si2.settling_time - si1.settling_time).abs() < 1e-12);
}
