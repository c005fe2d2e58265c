//! Subspace identification on the raw hair-dryer data against SLICOT IB01AD's published singular values.

use crate::common::{fixture, hairdryer, vecf};
use cefas_sysid::n4sid::{n4sid, order_by_gap, N4sidOptions, SubspaceMethod};
use cefas_sysid::IdData;

/// SLICOT-Reference examples/results/IB01AD.res (METH = 'M', NOBR = 15, raw data), printed to 4 decimals.
const SLICOT_SV: [f64; 15] = [
    69.8841, 14.9963, 3.6675, 1.9677, 0.3000, 0.2078, 0.1651, 0.1373, 0.1133, 0.1059, 0.0856, 0.0784, 0.0733, 0.0678,
    0.0571,
];

#[test]
fn moesp_reproduces_slicot_singular_values() {
    let (u, y) = hairdryer();
    let d = IdData::siso(y, u, 0.08).unwrap();
    let r = n4sid(&d, &N4sidOptions::default()).unwrap();
    println!("singular values {:?}", &r.singular_values[..6]);
    assert_eq!(r.singular_values.len(), 15);
    for (a, b) in r.singular_values.iter().zip(SLICOT_SV) {
        assert!((a - b).abs() <= 0.5e-4 + 1e-9, "{a} vs SLICOT {b}");
    }
    assert_eq!(r.order, 4, "SLICOT chooses order 4");
    // numpy's QR gives the same values to rounding
    let np = vecf(&fixture("moesp_sv.json")["singular_values"]);
    for (a, b) in r.singular_values.iter().zip(&np) {
        assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{a} vs numpy {b}");
    }
    // the model simulates the data well (SLICOT IB01CD finds the same structure)
    println!("order-4 MOESP simulation fit {:.2} %", r.metrics.fit);
    assert!(r.metrics.fit > 80.0);
    let mut ev: Vec<f64> = r.model.poles().unwrap().iter().map(|p| p.norm()).collect();
    ev.sort_by(f64::total_cmp);
    assert!(ev.iter().all(|m| *m < 1.0));
}

#[test]
fn n4sid_weighting_order_four_model() {
    // with unit weights the raw data's large mean dominates the first singular value, so the order is given
    let (u, y) = hairdryer();
    let d = IdData::siso(y, u, 0.08).unwrap();
    let opts = N4sidOptions {
        method: SubspaceMethod::N4sid,
        order: Some(4),
        ..N4sidOptions::default()
    };
    let r = n4sid(&d, &opts).unwrap();
    println!(
        "N4SID singular values {:?}, fit {:.2}",
        &r.singular_values[..6],
        r.metrics.fit
    );
    assert_eq!(r.order, 4);
    assert!(r.metrics.fit > 80.0);
}

#[test]
fn order_by_largest_log_gap() {
    assert_eq!(order_by_gap(&SLICOT_SV, 14), 4);
    assert_eq!(order_by_gap(&[10.0, 1.0, 0.9], 2), 1);
}

#[test]
fn too_few_samples_is_an_error() {
    let d = IdData::siso(vec![1.0; 20], vec![0.5; 20], 1.0).unwrap();
    assert!(n4sid(&d, &N4sidOptions::default()).is_err());
}
