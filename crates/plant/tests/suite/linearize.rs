//! Trim and linearization: the linear model predicts a 1 % pressure step of the nonlinear line within 2 %.

use cefas_lti::{Plant, SsPlant};
use cefas_plant::linearize::{linearize, output_slope, trim};
use cefas_plant::{Line, PlantParams};

#[test]
fn trim_holds_the_target_at_zero_voltage() {
    let line = Line::new(&PlantParams::default()).unwrap();
    let t = trim(&line, 250.0).unwrap();
    assert!((t.output - 250.0).abs() < 1e-9 * 250.0, "{}", t.output);
    assert_eq!(t.voltage, 0.0);
    assert!(t.position > 0.0 && t.position < 0.015);
    assert!((t.gap - (0.05 - t.position)).abs() < 1e-15);
    // At rest at the trim, zero voltage keeps the output.
    let mut l = line.clone();
    l.reset(Some(&t.state)).unwrap();
    for _ in 0..20 {
        l.step(&[0.0], 0.1).unwrap();
    }
    let mut y = [0.0];
    l.output(&mut y);
    assert!((y[0] - 250.0).abs() < 1e-9 * 250.0);
    assert!(trim(&line, 1e6).is_err(), "beyond the bite limit");
    assert!(trim(&line, f64::NAN).is_err());
}

#[test]
fn linear_model_predicts_a_one_percent_step() {
    let line0 = Line::new(&PlantParams::default()).unwrap();
    let target = 250.0;
    let t = trim(&line0, target).unwrap();
    let lin = linearize(&line0, &t).unwrap();
    assert_eq!(lin.n_states(), 7);
    assert!((lin.c()[(0, 6)] - output_slope(&line0, t.position).unwrap()).abs() < 1e-12 * t.slope.abs());
    // A 1 V pulse long enough for a 1 % pressure rise in the linear model: dy = slope * ramp * T.
    let ramp = line0.actuator().actuator().ramp_slope();
    let pulse = 0.01 * target / (t.slope * ramp);
    let n_pulse = 10;
    let dt = pulse / n_pulse as f64;
    let n_after = (3.0 / dt) as usize;
    let mut nl = line0.clone();
    nl.reset(Some(&t.state)).unwrap();
    let mut lp = SsPlant::new(lin);
    let (mut y, mut yl) = ([0.0], [0.0]);
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    let mut final_nl = 0.0;
    let mut final_lin = 0.0;
    for k in 0..n_pulse + n_after {
        let u = if k < n_pulse { 1.0 } else { 0.0 };
        nl.step(&[u], dt).unwrap();
        lp.step(&[u], dt).unwrap();
        nl.output(&mut y);
        lp.output(&mut yl);
        final_nl = y[0] - target;
        final_lin = yl[0];
        worst = worst.max((final_nl - final_lin).abs());
        peak = peak.max(final_nl.abs());
    }
    let rel_final = (final_lin - final_nl).abs() / final_nl.abs();
    let rel_worst = worst / peak;
    eprintln!(
        "1 % step at {target} MPa: nonlinear {final_nl:.5} MPa, linear {final_lin:.5} MPa, final mismatch \
         {:.3} %, worst over the trajectory {:.3} % of the peak deviation",
        100.0 * rel_final,
        100.0 * rel_worst
    );
    assert!(
        (final_lin / target - 0.01).abs() < 1e-4,
        "the linear step is 1 %: {final_lin}"
    );
    assert!(rel_final < 0.02 && rel_worst < 0.02);
}
