//! MIMO linearization at the nominal point: dimensions, names, equilibrium, DC gains against the physics and
//! against steady states.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{linearize_dynamic, out, SteadyTarget};
use cefas_plant::DynamicLine;

#[test]
fn linear_model_at_the_nominal_point() {
    let line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let nom = line.nominal_steady_state().unwrap().clone();
    let lin = linearize_dynamic(
        &line,
        SteadyTarget::Voltage(nom.inputs[0]),
        nom.inputs[1],
        nom.inputs[2],
    )
    .unwrap();
    let ss = &lin.ss;
    println!(
        "states {}, inputs {:?}, outputs {}, equilibrium residual {:.2e}",
        ss.n_states(),
        lin.inputs,
        lin.outputs.len(),
        lin.equilibrium_residual
    );
    assert_eq!(ss.n_inputs(), 3);
    assert_eq!(ss.n_outputs(), 15);
    assert_eq!(lin.state_names.len(), ss.n_states());
    assert!(lin.equilibrium_residual < 1e-6, "{}", lin.equilibrium_residual);
    let poles = ss.poles().unwrap();
    let max_re = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    println!("slowest/most unstable pole real part {max_re:.3e}");
    assert!(max_re < 0.0, "the line with the strip is stable: {max_re}");
    // DC gain voltage -> force: N_t K_t/(h R_a) exactly (the motor holds the force it is given).
    let (a, b, c, d) = (ss.a(), ss.b(), ss.c(), ss.d());
    let n = ss.n_states();
    let am = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let bm = faer::Mat::<f64>::from_fn(n, 3, |i, j| b[(i, j)]);
    let x = am.partial_piv_lu().solve(&bm);
    let dc = |i: usize, j: usize| -> f64 {
        let mut s = d[(i, j)];
        for k in 0..n {
            s -= c[(i, k)] * x[(k, j)];
        }
        s
    };
    let p = line.params();
    let expect = p.mechanics.transmission_ratio * p.actuator.torque_constant_nm_per_a
        / (p.actuator.h() * p.actuator.resistance_ohm);
    let g_vf = dc(out::FORCE, 0);
    println!("DC V -> F: {g_vf:.2} N/V, expected {expect:.2} N/V");
    assert!(((g_vf - expect) / expect).abs() < 1e-3);
    // DC heating -> gap temperature against a finite difference of steady states (same discretization
    // differences apart: the simulation's steady state integrates the heated line with RK4).
    let dp = 0.01 * nom.inputs[2];
    let s1 = line
        .steady_state(SteadyTarget::Voltage(nom.inputs[0]), nom.inputs[1], nom.inputs[2] + dp)
        .unwrap();
    let s0 = line
        .steady_state(SteadyTarget::Voltage(nom.inputs[0]), nom.inputs[1], nom.inputs[2] - dp)
        .unwrap();
    let fd = (s1.t_gap_k - s0.t_gap_k) / (2.0 * dp);
    let g_pt = dc(out::T_GAP, 2);
    println!("DC P -> T_g: linear {g_pt:.5e} K/W, steady states {fd:.5e} K/W");
    assert!(((g_pt - fd) / fd).abs() < 0.03);
    let fd_rho = (s1.density_exit - s0.density_exit) / (2.0 * dp);
    let g_prho = dc(out::DENSITY, 2);
    println!("DC P -> rho_sensor: linear {g_prho:.4e} 1/W, steady states {fd_rho:.4e} 1/W");
    assert!(((g_prho - fd_rho) / fd_rho).abs() < 0.05);
}
