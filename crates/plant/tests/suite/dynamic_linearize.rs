//! MIMO linearization at the nominal point: dimensions, names, equilibrium, DC gains against the physics and
//! against steady states.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{linearize_dynamic, out, SteadyTarget};
use cefas_plant::DynamicLine;
use faer::prelude::Solve;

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
    // DC heating -> gap temperature and sensor density against a finite difference of the steady states of
    // the same discretization (upwind cells), and against the simulation's (RK4 along the line): the
    // difference of the two is the 20-cell discretization of the linear model.
    let dp = 0.01 * nom.inputs[2];
    let v = SteadyTarget::Voltage(nom.inputs[0]);
    let l1 = linearize_dynamic(&line, v, nom.inputs[1], nom.inputs[2] + dp)
        .unwrap()
        .steady;
    let l0 = linearize_dynamic(&line, v, nom.inputs[1], nom.inputs[2] - dp)
        .unwrap()
        .steady;
    let s1 = line.steady_state(v, nom.inputs[1], nom.inputs[2] + dp).unwrap();
    let s0 = line.steady_state(v, nom.inputs[1], nom.inputs[2] - dp).unwrap();
    for (name, k, fd_lin, fd_sim) in [
        (
            "T_g",
            out::T_GAP,
            (l1.t_gap_k - l0.t_gap_k) / (2.0 * dp),
            (s1.t_gap_k - s0.t_gap_k) / (2.0 * dp),
        ),
        (
            "rho_sensor",
            out::DENSITY,
            (l1.density_exit - l0.density_exit) / (2.0 * dp),
            (s1.density_exit - s0.density_exit) / (2.0 * dp),
        ),
    ] {
        let g = dc(k, 2);
        println!(
            "DC P -> {name}: linear model {g:.5e} per W; steady states, same discretization {fd_lin:.5e} \
             ({:.2e} rel), simulation's {fd_sim:.5e} ({:.2e} rel)",
            (g - fd_lin) / fd_lin,
            (g - fd_sim) / fd_sim
        );
        assert!(((g - fd_lin) / fd_lin).abs() < 1e-3);
        assert!(((g - fd_sim) / fd_sim).abs() < 0.1);
    }
}
