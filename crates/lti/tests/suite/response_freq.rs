//! Frequency response and Bode data against python-control 0.10.1 (complex response of the same model,
//! magnitude, `numpy.unwrap`ped phase) and its default frequency range.

use cefas_lti::model_file::model_from_value;
use cefas_lti::response::freq::{
    bode, bode_tf, default_frequencies_tf, freqresp, freqresp_tf, nyquist, nyquist_tf, unwrap_deg,
};
use cefas_lti::{Model, Tf};
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/response_freq.json"))
        .expect("fixture");
    serde_json::from_str(&s).expect("json")
}

fn v1(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("vector")
}

fn v3(v: &Value) -> Vec<Vec<Vec<f64>>> {
    serde_json::from_value(v.clone()).expect("3-array")
}

#[test]
fn freqresp_matches_python_control() {
    let fx = fixture();
    let mut worst = 0.0f64;
    let cases = fx["cases"].as_array().unwrap();
    assert!(cases.len() >= 25);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let m = model_from_value(&case["model"]).unwrap();
        let w = v1(&case["w"]);
        let (re, im) = (v3(&case["re"]), v3(&case["im"]));
        let h = match &m {
            Model::Tf(tf) => vec![vec![freqresp_tf(tf, &w).unwrap()]],
            _ => freqresp(&m.to_ss().unwrap(), &w).unwrap().h,
        };
        for i in 0..re.len() {
            for j in 0..re[i].len() {
                for k in 0..w.len() {
                    let r = cefas_lti::C64::new(re[i][j][k], im[i][j][k]);
                    let e = (h[i][j][k] - r).norm() / r.norm().max(1e-300);
                    worst = worst.max(e);
                    assert!(
                        e < 1e-9,
                        "{name} ({i},{j}) w = {}: {:?} vs {r:?} ({e:.2e})",
                        w[k],
                        h[i][j][k]
                    );
                }
            }
        }
    }
    eprintln!("freqresp: worst relative error {worst:.2e}");
}

#[test]
fn bode_magnitude_and_unwrapped_phase_match() {
    let fx = fixture();
    let mut n = 0;
    for case in fx["cases"].as_array().unwrap() {
        let Some(mag) = case.get("mag") else { continue };
        let name = case["name"].as_str().unwrap();
        let m = model_from_value(&case["model"]).unwrap();
        let w = v1(&case["w"]);
        let b = match &m {
            Model::Tf(tf) => bode_tf(tf, &w).unwrap(),
            _ => bode(&m.to_ss().unwrap(), &w).unwrap().remove(0).remove(0),
        };
        let (rm, rp) = (v1(mag), v1(&case["phase_deg"]));
        for k in 0..w.len() {
            assert!((b.mag[k] - rm[k]).abs() <= 1e-9 * rm[k], "{name} mag at {}", w[k]);
            assert!(
                (b.phase_deg[k] - rp[k]).abs() <= 1e-7,
                "{name} phase at {}: {} vs {}",
                w[k],
                b.phase_deg[k],
                rp[k]
            );
        }
        n += 1;
    }
    assert!(n >= 25);
}

#[test]
fn default_frequency_range_matches_python_control() {
    let fx = fixture();
    let mut n = 0;
    for case in fx["cases"].as_array().unwrap() {
        let Some(d) = case.get("default_w") else { continue };
        let Model::Tf(tf) = model_from_value(&case["model"]).unwrap() else {
            continue;
        };
        if tf.domain().is_discrete() {
            // python-control maps discrete roots by |ln |z|| / T (magnitude only, its "TODO: improve"); we use
            // the complex |ln z| / T, so discrete ranges differ by design.
            continue;
        }
        let w = default_frequencies_tf(&tf).unwrap();
        let (lo, hi, len) = (d[0].as_f64().unwrap(), d[1].as_f64().unwrap(), d[2].as_u64().unwrap());
        assert!((w[0] / lo - 1.0).abs() < 1e-12, "{}: {} vs {lo}", case["name"], w[0]);
        assert!(
            (w[w.len() - 1] / hi - 1.0).abs() < 1e-12,
            "{}: {} vs {hi}",
            case["name"],
            w[w.len() - 1]
        );
        assert_eq!(w.len() as u64, len);
        n += 1;
    }
    assert!(n >= 15, "{n}");
}

#[test]
fn nyquist_and_unwrap() {
    let g = Tf::new(&[1.0], &[1.0, 3.0, 3.0, 1.0]).unwrap();
    let w = [0.0, 1.0, 3f64.sqrt(), 10.0];
    let ny = nyquist_tf(&g, &w).unwrap();
    assert!((ny.re[0] - 1.0).abs() < 1e-15 && ny.im[0] == 0.0);
    // Phase crossover of 1/(s+1)^3 at sqrt(3): G = -1/8.
    assert!((ny.re[2] + 0.125).abs() < 1e-14 && ny.im[2].abs() < 1e-14);
    let ss = cefas_lti::convert::tf2ss(&g).unwrap();
    let ny2 = nyquist(&ss, 0, 0, &w).unwrap();
    for k in 0..w.len() {
        assert!((ny.re[k] - ny2.re[k]).abs() < 1e-13 && (ny.im[k] - ny2.im[k]).abs() < 1e-13);
    }
    let mut p = vec![170.0, -170.0, 170.0, -10.0];
    unwrap_deg(&mut p);
    // A jump of exactly -180 is kept (numpy.unwrap's convention), +-190 is unwrapped.
    assert_eq!(p, vec![170.0, 190.0, 170.0, -10.0]);
    // 1/(s+1)^3 phase goes continuously to -270.
    let b = bode_tf(&g, &[0.01, 1.0, 100.0, 1e4]).unwrap();
    assert!((b.phase_deg[3] + 270.0).abs() < 0.1, "{:?}", b.phase_deg);
    assert!(freqresp_tf(&g, &[-1.0]).is_err());
}
