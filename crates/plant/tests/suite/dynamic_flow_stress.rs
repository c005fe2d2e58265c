//! Flow-stress laws against the specification's figures.

use cefas_plant::dynamic::flow_stress::FlowStress;
use cefas_plant::dynamic::params::{FlowLawKind, FlowParams};

#[test]
fn hensel_spittel_c45_and_zener_hollomon_figures() {
    let hs = FlowStress::new(&FlowParams::default());
    let s = hs.dense(1273.15, 0.1, 0.2) / 1e6;
    let s1 = hs.dense(1273.15, 1.0, 0.2) / 1e6;
    println!("HS C45 1000 C, eps 0.2: {s:.2} MPa at 0.1/s, {s1:.2} MPa at 1/s");
    assert!((s - 83.0).abs() < 1.0, "{s}");
    assert!((s1 - 107.0).abs() < 1.5, "{s1}");
    // Temperature sensitivity about -0.32 %/K at 1000 C.
    let sens = (hs.dense(1274.15, 0.1, 0.2) / hs.dense(1272.15, 0.1, 0.2)).ln() / 2.0 * 100.0;
    println!("d ln sigma / dT = {sens:.3} %/K");
    assert!((sens + 0.32).abs() < 0.05);
    let zp = FlowParams {
        law: FlowLawKind::ZenerHollomon,
        ..FlowParams::default()
    };
    let zh = FlowStress::new(&zp);
    let z = zh.dense(1373.15, 0.1, 0.2) / 1e6;
    println!("ZH medium C 1100 C 0.1/s: {z:.2} MPa");
    assert!((z - 67.0).abs() < 1.0, "{z}");
    let tp = FlowParams {
        law: FlowLawKind::Thesis,
        ..FlowParams::default()
    };
    let th = FlowStress::new(&tp);
    let eps: f64 = 0.1;
    assert!((th.pass_mean(300.0, 0.0, eps) - 500e6 * eps.powf(0.25) / 1.25).abs() < 1e-6);
    // Pass mean of HS: between the values at the ends.
    let m = hs.pass_mean(1273.15, 0.1, 0.2);
    assert!(m > hs.dense(1273.15, 0.1, 0.0) && m < hs.dense(1273.15, 0.1, 0.2));
}
