//! The thesis pipeline: the B.3 PRBS preset drives the 7-state actuator (tools/lti_systems.py "actuator7", built
//! here with cefas_lti::SsPlant), a static map stands in for the rolling model (the plant crate is not a
//! dependency of cefas-sysid), the order sweep ranks tf{p}{z} models and writes the table.

use crate::common::fixture;
use cefas_lti::{Plant, Ss, SsPlant};
use cefas_sysid::input::B3Preset;
use cefas_sysid::preprocess::{detrend, split_at, Detrend};
use cefas_sysid::sweep::{sweep, SweepOptions};
use cefas_sysid::IdData;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn rows(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect()
}

#[test]
fn b3_preset_actuator_sweep_table() {
    let f = fixture("actuator7.json");
    let ss = Ss::from_rows(&rows(&f["a"]), &rows(&f["b"]), &rows(&f["c"]), &rows(&f["d"])).unwrap();
    let mut plant = SsPlant::new(ss);
    let sig = B3Preset::default()
        .generate(&mut ChaCha8Rng::seed_from_u64(2024))
        .unwrap();
    let mut pos = Vec::with_capacity(sig.u.len());
    let mut y = [0.0];
    for u in &sig.u_applied {
        plant.output(&mut y);
        pos.push(y[0]);
        plant.step(&[*u], sig.ts).unwrap();
    }
    // stand-in for the rolling model: pressure rises with the actuator's push (Pa per m, plus a mild curvature)
    let pressure: Vec<f64> = pos.iter().map(|x| 2e9 * x + 1e10 * x * x).collect();
    let d = detrend(&IdData::siso(pressure, sig.u.clone(), sig.ts).unwrap(), Detrend::Mean);
    // the thesis' split: 801 estimation, 200 validation samples
    let (est, val) = split_at(&d, 801).unwrap();
    let opts = SweepOptions {
        poles: 1..=4,
        ..SweepOptions::default()
    };
    let table = sweep(&est, &val, &[&d], &opts).unwrap();
    assert_eq!(table.len(), 10, "(p, z) pairs with z < p for p = 1..4");
    for w in table.windows(2) {
        assert!(w[0].fit_validation >= w[1].fit_validation);
    }
    // (the Markdown table is the report's Table::from_sweep: crates/thesis/tests/document.rs)
    assert!(table[0].name.starts_with("tf"), "{}", table[0].name);
    // the input-to-pressure path is the actuator's integrator followed by a mildly nonlinear static map: low
    // orders already fit well and the nonlinearity caps the fit below 100 %
    assert!(
        table[0].fit_validation > 85.0,
        "best validation fit {}",
        table[0].fit_validation
    );
    assert!(table[0].fit_cross[0] > 80.0);
}
