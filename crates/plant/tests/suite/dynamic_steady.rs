//! The nominal steady state: summary quantities and the simulation held there.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{run_open_loop, DynamicInputSeries, OUTPUTS};
use cefas_plant::DynamicLine;

#[test]
fn nominal_point_and_the_simulation_stays_there() {
    let mut line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let ss = line.nominal_steady_state().unwrap().clone();
    println!(
        "nominal: V {:.3} V, F {:.1} N, p {:.3} MPa, T_N {:.1} K, T_g {:.1} K, T_r {:.1} K, rho_f {:.4}, gap {:.5} m, \
         P {:.1} kW at {:.1} A / {:.2} V, P_def {:.1} W, m_dot {:.4} kg/s, losses {:.1} kW, x_L {:.4} m",
        ss.actuator_voltage_v,
        ss.force_n,
        ss.pressure_pa / 1e6,
        ss.t_heated_exit_k,
        ss.t_gap_k,
        ss.t_roll_k,
        ss.density_exit,
        ss.gap_m,
        ss.heating_power_w / 1e3,
        ss.supply_current_a,
        ss.supply_voltage_v,
        ss.deformation_power_w,
        ss.mass_flow_kg_per_s,
        ss.line_losses_w / 1e3,
        ss.load_position_m
    );
    assert!(ss.within_limits, "{:?}", ss.notes);
    assert!(ss.t_gap_k > 1100.0 && ss.t_gap_k < 1400.0);
    let s = DynamicInputSeries::constant(0.1, 600, ss.inputs);
    let run = run_open_loop(&mut line, &s).unwrap();
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    let mut y = [0.0; OUTPUTS.len()];
    line.outputs(&mut y);
    println!("after 60 s: {:?}", OUTPUTS.iter().zip(y).collect::<Vec<_>>());
    assert!(((y[0] - ss.force_n) / ss.force_n).abs() < 5e-3);
    assert!((y[2] - ss.t_gap_k).abs() < 1.0);
    assert!((y[3] - ss.density_exit).abs() < 1e-4);
    println!("warnings: {:#?}", run.warnings);
    // The 304 resistivity fit ends at 1029 K; the nominal line runs hotter and says so.
    let w = run
        .warnings
        .iter()
        .find(|w| w.law == "resistivity fit")
        .expect("resistivity warning");
    assert!(w.extreme_value > 1029.0 && w.max == 1029.0);
}
