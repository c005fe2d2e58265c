//! Continuous-time transfer-function estimation on measured data: the DaISy hair-dryer set (heater voltage to
//! outlet air temperature, Ts = 0.08 s), first half for estimation, second half for validation.
//!
//! `cargo run -p cefas-sysid --example tfest_hair_dryer`

use cefas_sysid::compare::compare_tf;
use cefas_sysid::tfest::{tfest, InitialCondition, TfestOptions};
use cefas_sysid::IdData;

fn main() -> cefas_sysid::Result<()> {
    let text = include_str!("../tests/data/daisy_hairdryer.csv");
    let (mut u, mut y) = (Vec::new(), Vec::new());
    for line in text.lines().skip(1) {
        let mut it = line.split(',').map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN));
        u.push(it.next().unwrap_or(f64::NAN));
        y.push(it.next().unwrap_or(f64::NAN));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mu, my) = (mean(&u), mean(&y));
    let u: Vec<f64> = u.iter().map(|v| v - mu).collect();
    let y: Vec<f64> = y.iter().map(|v| v - my).collect();
    let half = u.len() / 2;
    let est = IdData::new(vec![y[..half].to_vec()], vec![u[..half].to_vec()], 0.08)?;
    let val = IdData::new(vec![y[half..].to_vec()], vec![u[half..].to_vec()], 0.08)?;
    let m = tfest(&est, 2, 1, &TfestOptions::default())?;
    println!(
        "estimated: {} (delay {} samples), fit {:.1} %",
        m.model, m.delay, m.metrics.fit
    );
    let v = compare_tf(&m.model, m.delay, &val, InitialCondition::Estimate, 2)?;
    println!("validation fit {:.1} %", v.metrics.fit);
    Ok(())
}
