//! The coupled line: gap, output selection, disturbances, noise, bite limit, two-way coupling.

use cefas_lti::Plant;
use cefas_plant::params::{Coupling, LineOutput};
use cefas_plant::{Line, PlantError, PlantParams, RollingModel};
use rand::SeedableRng;

fn line_at(x0: f64) -> Line {
    let mut p = PlantParams::default();
    p.line.initial_position_m = x0;
    Line::new(&p).unwrap()
}

#[test]
fn gap_and_mean_pressure_follow_the_actuator() {
    let mut line = line_at(0.001);
    let rolling = RollingModel::new(PlantParams::default().rolling).unwrap();
    let mut y = [0.0];
    line.output(&mut y);
    let expect = rolling.solve_reduction(0.001).unwrap().mean_pressure * 1e-6;
    assert!((y[0] - expect).abs() < 1e-9 * expect, "{} vs {expect}", y[0]);
    for _ in 0..10 {
        line.step(&[0.5], 0.1).unwrap();
    }
    let x = line.position();
    assert!(x > 0.001, "position moved: {x}");
    assert!((line.gap() - (0.05 - x)).abs() < 1e-15);
    line.output(&mut y);
    let expect = rolling.solve_exit(0.05 - x).unwrap().mean_pressure * 1e-6;
    assert!((y[0] - expect).abs() < 1e-9 * expect);
    assert_eq!(line.output_names(), vec!["mean_pressure".to_string()]);
    line.set_output(LineOutput::PeakPressure);
    line.output(&mut y);
    assert!((y[0] - line.rolling_state().peak_pressure * 1e-6).abs() < 1e-9 * y[0]);
}

#[test]
fn no_contact_no_pressure_and_refused_bites_are_errors() {
    let mut line = line_at(0.0);
    let mut y = [1.0];
    line.output(&mut y);
    assert_eq!(y[0], 0.0);
    // Pull back against the lower stop: still no contact.
    line.step(&[-5.0], 0.1).unwrap();
    line.output(&mut y);
    assert_eq!(y[0], 0.0);
    // Drive past the largest draft (about 15 mm at 10 V, 3.1 cm/s): the step reports the refused bite.
    let mut err = None;
    for _ in 0..20 {
        if let Err(e) = line.step(&[10.0], 0.1) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the bite limit must stop the line").to_string();
    assert!(e.contains("bite refused"), "{e}");
}

#[test]
fn disturbances_and_noise() {
    let mut line = line_at(0.002);
    let mut y = [0.0];
    line.output(&mut y);
    let p0 = y[0];
    line.set_friction(0.4).unwrap();
    line.output(&mut y);
    assert!(y[0] > p0, "more friction, more pressure");
    line.set_friction(0.3).unwrap();
    line.set_entry_thickness(0.051).unwrap();
    line.output(&mut y);
    assert!(y[0] > p0, "thicker strip at the same gap: larger draft");
    assert!(line.set_friction(-0.1).is_err());
    assert!(line.set_entry_thickness(f64::NAN).is_err());
    line.set_entry_thickness(0.05).unwrap();
    line.set_noise_std(2.0).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let n = 20000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        line.measure(&mut rng, &mut y);
        s += y[0] - p0;
        s2 += (y[0] - p0).powi(2);
    }
    let mean = s / n as f64;
    let std = (s2 / n as f64 - mean * mean).sqrt();
    assert!(mean.abs() < 0.05 && (std - 2.0).abs() < 0.05, "mean {mean} std {std}");
    assert!(line.set_noise_std(-1.0).is_err());
}

#[test]
fn two_way_coupling_shows_the_actuator_cannot_hold_roll_forces() {
    let mut p = PlantParams::default();
    p.line.coupling = Coupling::TwoWay;
    p.line.output = LineOutput::RollForce;
    p.line.output_gain = 1.0;
    let mut two = Line::new(&p).unwrap();
    for _ in 0..10 {
        two.step(&[10.0], 0.1).unwrap();
    }
    let mut y = [0.0];
    two.output(&mut y);
    let x = two.position();
    // Stall force of the motor through the screw: K_t (10 V / R_a) / h.
    let a = PlantParams::default().actuator;
    let stall = a.torque_constant_nm_per_a * (10.0 / a.resistance_ohm) / a.h();
    eprintln!(
        "two-way at 10 V after 1 s: position {x:.3e} m, roll force {:.1} N (stall force {stall:.1} N)",
        y[0]
    );
    assert!(x < 1e-4, "the roll pushes the load back: {x}");
    assert!(
        y[0] < 1.5 * stall,
        "roll force {} cannot exceed what the actuator delivers",
        y[0]
    );
    // One way, the same second of 10 V reaches a draft of about 3 cm/s * 1 s and MN forces (or the bite limit).
    p.line.coupling = Coupling::OneWay;
    let mut one = Line::new(&p).unwrap();
    for _ in 0..3 {
        one.step(&[10.0], 0.1).unwrap();
    }
    one.output(&mut y);
    assert!(y[0] > 1e5, "one-way roll force {}", y[0]);
}

#[test]
fn gap_closed_is_an_error() {
    let mut p = PlantParams::default();
    p.rolling.entry_thickness_m = 0.01;
    p.line.initial_position_m = 0.02;
    assert!(matches!(Line::new(&p), Err(PlantError::GapClosed { .. })));
}
