//! Two-way coupling: the force budget, a force step held by the actuator, the static limit.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{out, run_open_loop, DynamicInputSeries, SteadyTarget};
use cefas_plant::params::RollingParams;
use cefas_plant::{DynamicLine, PlantError, RollingModel};

#[test]
fn force_budget_fails_for_the_thesis_and_passes_for_the_default() {
    let thesis = DynamicLine::new(DynamicLineParams::thesis()).unwrap();
    let b = thesis.force_budget();
    println!("thesis: {b:#?}");
    assert!(!b.passed);
    assert!(b.required_current_a > b.current_limit_a);
    let e = b.require().unwrap_err();
    assert!(matches!(e, PlantError::ForceBudgetExceeded { .. }));
    println!("{e}");
    let line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let b = line.force_budget();
    println!("default: {b:#?}");
    assert!(b.passed, "{}", b.reason);
    b.require().unwrap();
    assert!(b.required_current_a <= b.budget_fraction * b.current_limit_a);
}

#[test]
fn a_force_step_is_held_within_the_current_limit() {
    let mut line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let ss = line.nominal_steady_state().unwrap().clone();
    let p = line.params().clone();
    let kt_h = p.actuator.torque_constant_nm_per_a / p.actuator.h();
    let v1 = ss.inputs[0] + 0.5;
    let mut u = ss.inputs;
    u[0] = v1;
    let s = DynamicInputSeries::constant(0.01, 3000, u);
    let run = run_open_loop(&mut line, &s).unwrap();
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    let f = &run.trajectory.column("roll_force").unwrap().values;
    let i = &run.trajectory.column("motor_current").unwrap().values;
    let i_max = i.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let f_end = *f.last().unwrap();
    let f_expect = p.mechanics.transmission_ratio * kt_h * v1 / p.actuator.resistance_ohm;
    println!(
        "force step {:.1} N -> {:.1} N (voltage {:.3} -> {:.3} V); held {f_end:.1} N, expected N_t K_t V/(h R_a) = \
         {f_expect:.1} N; peak motor current {i_max:.3} A (limit {} A)",
        f[0], f_end, ss.inputs[0], v1, p.mechanics.motor_current_limit_a
    );
    assert!(((f_end - f_expect) / f_expect).abs() < 1e-2);
    assert!(i_max <= p.mechanics.motor_current_limit_a);
    assert!(f_end > f[0] * 1.03);
}

#[test]
fn heating_off_thesis_law_matches_the_static_model() {
    let mut p = DynamicLineParams::thesis();
    p.numerics.friction_hill_panels = 64;
    let line = DynamicLine::new(p.clone()).unwrap();
    let coarse = DynamicLine::new(DynamicLineParams::thesis()).unwrap();
    let rp = RollingParams::default();
    let rolling = RollingModel::new(rp).unwrap();
    for draft in [1e-4, 1e-3, 5e-3] {
        let h_f = 0.05 - draft;
        let ss = line.steady_state(SteadyTarget::Gap(h_f), 1.0, 0.0).unwrap();
        let st = rolling.solve_exit(h_f).unwrap();
        let rel = (ss.force_n - st.force_integrated) / st.force_integrated;
        println!(
            "draft {draft:.0e} m: dynamic {:.6e} N, static {:.6e} N, rel {rel:.2e}, T_g {:.2} K",
            ss.force_n, st.force_integrated, ss.t_gap_k
        );
        assert!(rel.abs() < 1e-9);
        let c = coarse.steady_state(SteadyTarget::Gap(h_f), 1.0, 0.0).unwrap();
        let rel8 = (c.force_n - st.force_integrated) / st.force_integrated;
        println!("  default 8 panels: rel {rel8:.2e}");
        assert!(rel8.abs() < 1e-6);
    }
    // A steady state by voltage gives the force N_t K_t V/(h R_a), and the static model agrees at its gap.
    let ss = line.steady_state(SteadyTarget::Voltage(5.0), 1.0, 0.0).unwrap();
    let st = rolling.solve_exit(ss.gap_m).unwrap();
    println!(
        "5 V: {:.3} N at gap {:.9} m; static {:.3} N",
        ss.force_n, ss.gap_m, st.force_integrated
    );
    assert!(((ss.force_n - st.force_integrated) / st.force_integrated).abs() < 1e-6);
}

#[test]
fn steady_trends_speed_heating_draft() {
    let line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let ss = line.nominal_steady_state().unwrap().clone();
    let (v, heat) = (ss.inputs[0], ss.inputs[2]);
    // Roll speed up at constant power: a lower gap temperature.
    let a = line.steady_state(SteadyTarget::Voltage(v), 1.0, heat).unwrap();
    let b = line.steady_state(SteadyTarget::Voltage(v), 1.25, heat).unwrap();
    println!("1 rpm: T_g {:.2} K; 1.25 rpm: T_g {:.2} K", a.t_gap_k, b.t_gap_k);
    assert!(b.t_gap_k < a.t_gap_k - 10.0);
    // Heating up at the same gap: a lower force.
    let h = ss.gap_m;
    let c = line.steady_state(SteadyTarget::Gap(h), 1.0, heat).unwrap();
    let d = line.steady_state(SteadyTarget::Gap(h), 1.0, 1.1 * heat).unwrap();
    println!(
        "gap {h:.5} m: {:.1} N at {:.1} K, {:.1} N at {:.1} K (+10 % heating)",
        c.force_n, c.t_gap_k, d.force_n, d.t_gap_k
    );
    assert!(d.force_n < c.force_n && d.t_gap_k > c.t_gap_k);
    // A larger draft: a higher exit density.
    let e = line.steady_state(SteadyTarget::Gap(0.02 - 1e-3), 1.0, heat).unwrap();
    let f = line.steady_state(SteadyTarget::Gap(0.02 - 3e-3), 1.0, heat).unwrap();
    println!("draft 1 mm: rho_f {:.4}; 3 mm: {:.4}", e.density_exit, f.density_exit);
    assert!(f.density_exit > e.density_exit + 0.01);
    let mut y = [0.0; 15];
    line.outputs(&mut y);
    assert!((y[out::FORCE] - ss.force_n).abs() < 1e-3 * ss.force_n);
}

/// Rolls opened and closed by a ±10 V square wave: as the gap opens past the entry thickness the contact
/// length `sqrt(R (h_in - h))` goes to zero while the fast gap's tangent force is still a few hundred newtons for
/// a sample; the mean pressure `F / (w l)` takes the gap model's smallest contact length there instead of
/// dividing by 1e-12 m (which reported 1.1e16 Pa at t = 7.48 s of this run). Every pressure stays finite and
/// within the force over the smallest contact area.
#[test]
fn the_mean_pressure_stays_bounded_while_the_rolls_open() {
    use cefas_lti::Plant;
    let mut line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let nom = line.nominal_steady_state().unwrap().clone();
    let p = line.params().clone();
    let (mut y, mut p_max, mut p_nominal) = (vec![0.0; cefas_plant::dynamic::OUTPUTS.len()], 0.0f64, 0.0);
    line.reset(None).unwrap();
    line.output(&mut y);
    p_nominal += y[out::PRESSURE];
    for k in 0..400 {
        let v = if (k / 25) % 2 == 0 { -10.0 } else { 10.0 };
        line.step(&[v, nom.inputs[1], nom.inputs[2]], 0.02).unwrap();
        line.output(&mut y);
        let (f, pr) = (y[out::FORCE], y[out::PRESSURE]);
        assert!(pr.is_finite() && pr >= 0.0, "sample {k}: pressure {pr}");
        let bound = f / (p.strip.width_m * p.thermal.min_contact_length_m);
        assert!(
            pr <= bound * (1.0 + 1e-12),
            "sample {k}: pressure {pr:.3e} Pa above F/(w l_min) = {bound:.3e}"
        );
        p_max = p_max.max(pr);
    }
    println!("largest mean pressure {p_max:.4e} Pa (nominal {p_nominal:.4e} Pa)");
    assert!(p_max < 3.0 * p_nominal, "{p_max:.3e}");
}
