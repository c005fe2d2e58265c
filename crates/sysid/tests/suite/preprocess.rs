//! Preprocessing: detrending, clipping, Butterworth filters against scipy.signal, decimation, splitting.

use crate::common::{fixture, vecf};
use cefas_sysid::preprocess::{butter, decimate, detrend, detrend_signal, split_at, split_fraction, Band, Detrend};
use cefas_sysid::IdData;

#[test]
fn detrend_mean_and_linear() {
    let mut x: Vec<f64> = (0..50)
        .map(|k| 3.0 + 0.5 * k as f64 + if k % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let t = detrend_signal(&mut x, Detrend::Linear);
    assert!((t.slope - 0.5).abs() < 0.01 && (t.offset - 3.0).abs() < 0.1);
    assert!(x.iter().all(|v| (v.abs() - 1.0).abs() < 0.1));
    let d = IdData::siso(vec![1.0, 2.0, 3.0], vec![5.0, 5.0, 8.0], 1.0).unwrap();
    let m = detrend(&d, Detrend::Mean);
    assert_eq!(m.y(0, 0), &[-1.0, 0.0, 1.0]);
    assert_eq!(m.u(0, 0), &[-1.0, -1.0, 2.0]);
}

#[test]
fn butterworth_matches_scipy() {
    let f = fixture("butter.json");
    for case in f["cases"].as_array().unwrap() {
        let order = case["order"].as_u64().unwrap() as usize;
        let kind = case["btype"].as_str().unwrap();
        let w = vecf(&case["wn"]);
        let band = match kind {
            "low" => Band::Low(w[0]),
            "high" => Band::High(w[0]),
            _ => Band::Pass(w[0], w[1]),
        };
        let sos = butter(order, band).unwrap();
        let x = vecf(&f["x"]);
        let y = sos.filter(&x);
        let yref = vecf(&case["sosfilt"]);
        let scale = yref.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (a, b) in y.iter().zip(&yref) {
            assert!(
                (a - b).abs() < 1e-9 * scale.max(1.0),
                "{kind} {order} {w:?}: {a} vs {b}"
            );
        }
        // zero-phase: agrees with scipy's filtfilt away from the ends (the edge handling differs)
        let zf = sos.filtfilt(&x);
        let zref = vecf(&case["filtfilt"]);
        let n = x.len();
        for k in n / 4..3 * n / 4 {
            assert!(
                (zf[k] - zref[k]).abs() < 1e-6 * scale.max(1.0),
                "filtfilt {kind} {order} at {k}"
            );
        }
    }
    assert!(butter(0, Band::Low(0.5)).is_err());
    assert!(butter(4, Band::Low(1.5)).is_err());
    assert!(butter(4, Band::Pass(0.5, 0.2)).is_err());
}

#[test]
fn decimation_keeps_the_pass_band_and_removes_aliases() {
    let n = 2000;
    let slow: Vec<f64> = (0..n).map(|k| (0.02 * k as f64).sin()).collect();
    let fast: Vec<f64> = (0..n).map(|k| 0.5 * (2.5 * k as f64).sin()).collect();
    let x: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
    let d = IdData::siso(x.clone(), x, 0.01).unwrap();
    let r = decimate(&d, 4).unwrap();
    assert!((r.ts() - 0.04).abs() < 1e-15);
    assert_eq!(r.len(0), 500);
    for k in 50..450 {
        let want = slow[4 * k];
        assert!(
            (r.y(0, 0)[k] - want).abs() < 0.02,
            "sample {k}: {} vs {want}",
            r.y(0, 0)[k]
        );
    }
    assert!(decimate(&d, 0).is_err());
}

#[test]
fn split_by_index_and_fraction() {
    let d = IdData::siso((0..10).map(f64::from).collect(), vec![0.0; 10], 1.0).unwrap();
    let (a, b) = split_at(&d, 8).unwrap();
    assert_eq!((a.len(0), b.len(0)), (8, 2));
    assert_eq!(b.y(0, 0), &[8.0, 9.0]);
    let (a, b) = split_fraction(&d, 0.5).unwrap();
    assert_eq!((a.len(0), b.len(0)), (5, 5));
    assert!(split_at(&d, 0).is_err());
    assert!(split_fraction(&d, 1.0).is_err());
}
