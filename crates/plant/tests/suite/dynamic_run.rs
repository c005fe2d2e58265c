//! Open-loop runs: columns, names and units, determinism, the stop on a refused bite, the Plant contract.

use cefas_lti::Plant;
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{run_open_loop, DynamicInputSeries};
use cefas_plant::{DynamicLine, PlantError};

#[test]
fn trajectory_columns_determinism_and_plant_contract() {
    let mut line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let u0 = line.nominal_steady_state().unwrap().inputs;
    let mut s = DynamicInputSeries::constant(0.1, 200, u0);
    for i in 0..200 {
        s.columns[0][i] += if (i / 13) % 2 == 0 { 1.0 } else { -1.0 };
    }
    let a = run_open_loop(&mut line, &s).unwrap();
    line.reset(None).unwrap();
    let b = run_open_loop(&mut line, &s).unwrap();
    assert_eq!(a.trajectory, b.trajectory, "deterministic");
    let names: Vec<_> = a
        .trajectory
        .columns
        .iter()
        .map(|c| (c.name.as_str(), c.unit.as_str()))
        .collect();
    println!("{names:?}");
    assert_eq!(names[0], ("actuator_voltage", "V"));
    assert_eq!(names[1], ("roll_speed_reference", "rpm"));
    assert_eq!(names[2], ("heating_power", "W"));
    assert_eq!(names[3], ("roll_force", "N"));
    assert_eq!(a.trajectory.time_s.len(), 201);
    assert!(a.trajectory.columns.iter().all(|c| c.values.len() == 201));
    println!(
        "wall {:.4} s for {:.1} s; energy {:?}",
        a.wall_time_s, a.simulated_s, a.energy
    );
    // Plant contract: dimensions, state round trip through reset(Some(x)).
    assert_eq!(line.n_inputs(), 3);
    assert_eq!(line.n_outputs(), 15);
    let x = line.state().to_vec();
    assert_eq!(x.len(), line.n_states());
    assert_eq!(line.state_names().len(), x.len());
    line.reset(Some(&x)).unwrap();
    let mut y = vec![0.0; 15];
    line.output(&mut y);
    assert!(y.iter().all(|v| v.is_finite()));
    assert!(line.step(&[0.0, 1.0], 0.1).is_err());
    assert!(line.step(&[0.0, 1.0, f64::NAN], 0.1).is_err());
}

#[test]
fn driving_the_gap_shut_stops_with_the_time() {
    // A soft strip (thesis law with k = 0.1 MPa): the stalled actuator (1.44 kN) pushes past the bite limit.
    let mut p = DynamicLineParams::thesis();
    p.flow.thesis_strength_coefficient_pa = 1e5;
    let mut line = DynamicLine::new(p).unwrap();
    let s = DynamicInputSeries::constant(0.1, 600, [10.0, 1.0, 0.0]);
    let run = run_open_loop(&mut line, &s).unwrap();
    let e = run.stopped.expect("the bite limit stops the run");
    println!("{e}");
    assert!(matches!(e, PlantError::Stopped { time_s, .. } if time_s > 0.0));
    assert!(run.trajectory.time_s.len() > 1);
}
