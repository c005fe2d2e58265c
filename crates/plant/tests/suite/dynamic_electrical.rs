//! Electrical laws: resistivity and percolation figures, current versus power input, the through-gap path.

use cefas_plant::dynamic::electrical::Electrical;
use cefas_plant::dynamic::params::{CurrentPath, DynamicLineParams, HeatingInput};
use cefas_plant::dynamic::SteadyTarget;
use cefas_plant::DynamicLine;

#[test]
fn resistivity_percolation_and_contact_figures() {
    let p = DynamicLineParams::default();
    let el = Electrical::new(&p);
    let r300 = el.bulk(300.0);
    let s = el.percolation(0.6);
    println!(
        "r_304(300 K) = {r300:.4e} Ohm m, s(0.6) = {s:.4}, r_e = {:.4e}",
        el.compact(300.0, s)
    );
    assert!((r300 - 7.05e-7).abs() < 0.01e-7);
    assert!((s - 0.22).abs() < 0.005);
    assert_eq!(el.percolation(0.3), 0.0);
    let ce = el.contact_conductance(30e6, el.compact(1200.0, s));
    println!("C_E at 30 MPa, 1200 K: {ce:.4e} S/m^2");
    assert!(ce > 0.0 && el.contact_conductance(0.0, 1e-6) == 0.0);
}

#[test]
fn current_input_is_consistent_with_power_input() {
    let line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let nom = line.nominal_steady_state().unwrap().clone();
    let mut p = DynamicLineParams::default();
    p.electrical.input = HeatingInput::Current;
    p.nominal.heating = nom.supply_current_a;
    let cl = DynamicLine::new(p).unwrap();
    let target = SteadyTarget::Voltage(nom.inputs[0]);
    let a = cl.steady_state(target, 1.0, nom.supply_current_a).unwrap();
    println!(
        "current {:.2} A: P = {:.2} W, T_g = {:.4} K; power input {:.2} W: T_g = {:.4} K",
        nom.supply_current_a, a.heating_power_w, a.t_gap_k, nom.heating_power_w, nom.t_gap_k
    );
    assert!((a.heating_power_w - nom.heating_power_w).abs() < 1e-6 * nom.heating_power_w);
    assert!((a.t_gap_k - nom.t_gap_k).abs() < 1e-6 * nom.t_gap_k);
    // Current control: +5 % current heats more than +5 % power (positive feedback through r_e(T)).
    let b = cl.steady_state(target, 1.0, 1.05 * nom.supply_current_a).unwrap();
    let c = line.steady_state(target, 1.0, 1.05 * nom.heating_power_w).unwrap();
    println!(
        "+5 % current: T_g {:.2} K; +5 % power: T_g {:.2} K",
        b.t_gap_k, c.t_gap_k
    );
    assert!(b.t_gap_k > c.t_gap_k);
}

#[test]
fn through_gap_path_heats_in_the_gap() {
    let mut p = DynamicLineParams::default();
    p.electrical.path = CurrentPath::ThroughGap;
    let line = DynamicLine::new(p).unwrap();
    let h = 0.02 - 1.5e-3;
    let cold = line.steady_state(SteadyTarget::Gap(h), 1.0, 0.0).unwrap();
    let hot = line.steady_state(SteadyTarget::Gap(h), 1.0, 2.0e4).unwrap();
    println!(
        "path B, 20 kW: I = {:.1} A at {:.3} V, strip {:.1} W, rolls {:.1} W, T_N {:.1} K, T_g {:.1} -> {:.1} K, \
         F {:.0} -> {:.0} N",
        hot.supply_current_a,
        hot.supply_voltage_v,
        hot.through_gap_strip_w,
        hot.through_gap_roll_w,
        hot.t_heated_exit_k,
        cold.t_gap_k,
        hot.t_gap_k,
        cold.force_n,
        hot.force_n
    );
    assert!((hot.through_gap_strip_w + hot.through_gap_roll_w - hot.heating_power_w).abs() < 1e-6 * 2e4);
    assert!(hot.through_gap_roll_w > 0.0);
    assert!(hot.t_gap_k > cold.t_gap_k + 50.0);
    assert!(hot.force_n < cold.force_n);
    assert!((hot.t_heated_exit_k - cold.t_heated_exit_k).abs() < 1e-9);
}
