//! The thermal line: energy balance, the closed form with losses off, the transit delay, melting.

use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{out, DynamicInputSeries, OUTPUTS};
use cefas_plant::{dynamic::run_open_loop, DynamicLine, PlantError};

fn lossless() -> DynamicLineParams {
    DynamicLineParams::from_toml_str(
        "[thermal]\nradiation = false\nconvection = false\nroll_contact = false\nconstant_properties = true\n\
         [nominal]\nheating = 6.0e4\n",
    )
    .unwrap()
}

/// Time at which material that entered at t = 0 reaches the end of the heated length, from the recorded
/// strip speed `v_in = rho_f h_f v_r / (rho_in h_in)` (mass conservation).
fn transit_from(run: &cefas_plant::dynamic::DynamicRun, line: &DynamicLine) -> f64 {
    let tr = &run.trajectory;
    let (rho, gap, w) = (
        &tr.column("exit_density_at_gap").unwrap().values,
        &tr.column("gap").unwrap().values,
        &tr.column("roll_speed").unwrap().values,
    );
    let p = line.params();
    let lh = p.electrical.heated_length_m;
    let k = p.rolls.radius_m / (p.strip.entry_density * p.strip.entry_thickness_m);
    let mut x = 0.0;
    for i in 1..tr.time_s.len() {
        let dt = tr.time_s[i] - tr.time_s[i - 1];
        let v = k * rho[i] * gap[i] * w[i];
        if x + v * dt >= lh {
            return tr.time_s[i - 1] + (lh - x) / v;
        }
        x += v * dt;
    }
    f64::NAN
}

fn nominal_u(line: &DynamicLine) -> [f64; 3] {
    line.nominal_steady_state().expect("nominal steady state").inputs
}

#[test]
fn energy_balance_closes_over_a_run_with_varying_inputs() {
    let mut line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let u0 = nominal_u(&line);
    println!("nominal inputs {u0:?}");
    let n = 3000; // 300 s at 0.1 s
    let mut s = DynamicInputSeries::constant(0.1, n, u0);
    for i in 0..n {
        let t = i as f64 * 0.1;
        s.columns[0][i] = u0[0] + if (t / 7.0) as usize % 2 == 0 { 0.5 } else { -0.5 };
        s.columns[1][i] = if t < 100.0 {
            1.0
        } else if t < 200.0 {
            1.25
        } else {
            0.8
        };
        s.columns[2][i] = u0[2] * if t < 150.0 { 1.0 } else { 1.08 };
    }
    let run = run_open_loop(&mut line, &s).unwrap();
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    let e = run.energy;
    println!("{e:#?}");
    println!("wall {:.3} s for {:.0} s simulated", run.wall_time_s, run.simulated_s);
    assert!(e.relative_residual < 1e-3, "relative residual {}", e.relative_residual);
    assert!(e.heating_j > 0.0 && e.deformation_j > 0.0 && e.losses_j > 0.0);
}

#[test]
fn losses_off_constant_properties_match_the_closed_form() {
    let mut line = DynamicLine::new(lossless()).unwrap();
    let ss = line.nominal_steady_state().unwrap().clone();
    let cp = ss.cp_j_per_kg_k.unwrap();
    let closed = ss.t_in_k + (ss.heating_power_w + ss.deformation_power_w) / (ss.mass_flow_kg_per_s * cp);
    println!(
        "steady: T_g = {:.3} K, closed form {:.3} K (P = {:.1} W, P_def = {:.1} W, m_dot = {:.5} kg/s)",
        ss.t_gap_k, closed, ss.heating_power_w, ss.deformation_power_w, ss.mass_flow_kg_per_s
    );
    assert!(((ss.t_gap_k - closed) / closed).abs() < 5e-3);
    // The simulation held at the inputs stays there and matches the closed form with its own powers.
    let s = DynamicInputSeries::constant(0.1, 2000, ss.inputs);
    let run = run_open_loop(&mut line, &s).unwrap();
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    let mut y = [0.0; OUTPUTS.len()];
    line.outputs(&mut y);
    let gs = *line.gap_state();
    let m_dot = 7900.0 * 0.6 * 0.08 * 0.02 * gs.entry_speed_m_per_s;
    let p_def = 0.95 * gs.plastic_power_w;
    let closed_sim = 300.0 + (y[out::SUPPLY_POWER] + p_def) / (m_dot * cp);
    println!(
        "simulated after 200 s: T_g = {:.3} K, closed form {:.3} K, relative residual {:.2e}",
        y[out::T_GAP],
        closed_sim,
        run.energy.relative_residual
    );
    assert!(((y[out::T_GAP] - closed_sim) / closed_sim).abs() < 5e-3);
    assert!(run.energy.relative_residual < 1e-3);
}

#[test]
fn heating_step_transit_is_the_heated_length_over_the_speed() {
    let mut line = DynamicLine::new(lossless()).unwrap();
    let ss = line.nominal_steady_state().unwrap().clone();
    assert!(line.force_budget().passed, "{:?}", line.force_budget());
    let mut u = ss.inputs;
    u[2] *= 1.1;
    let dt = 0.1;
    let s = DynamicInputSeries::constant(dt, 1600, u);
    let run = run_open_loop(&mut line, &s).unwrap();
    assert!(run.stopped.is_none(), "{:?}", run.stopped);
    let tn = &run.trajectory.column("heated_exit_temperature").unwrap().values;
    let t = &run.trajectory.time_s;
    let (t0, t_end) = (tn[0], *tn.last().unwrap());
    let rise = t_end - t0;
    // The ramp ends when the first material heated at the new power for its whole residence arrives: the
    // slope of T_N drops from the ramp's to (nearly) zero there.
    let slope0 = (tn[10] - tn[0]) / (t[10] - t[0]);
    let k_end = (1..tn.len())
        .find(|&i| (tn[i] - tn[i - 1]) / dt < 0.5 * slope0)
        .unwrap();
    let first = t[k_end - 1];
    let transit = transit_from(&run, &line);
    let nominal = line.params().electrical.heated_length_m / ss.entry_speed_m_per_s;
    println!(
        "heating +10 %: T_N {t0:.2} -> {t_end:.2} K, ramp ends at {first:.2} s; transit L_h/v_in = {transit:.2} s \
         (with the initial speed {nominal:.2} s)"
    );
    assert!((first - transit).abs() <= dt + 1e-9, "{first} vs {transit}");
    // The response is a ramp: half way in time, half way in temperature.
    let mid = tn[(0.5 * transit / dt).round() as usize];
    let ramp = tn[k_end - 1] - t0;
    println!(
        "half way: {:.3} of the ramp's rise {ramp:.2} K (total rise {rise:.2} K)",
        (mid - t0) / ramp
    );
    assert!(((mid - t0) / ramp - 0.5).abs() < 0.02);
    // An entry-temperature step is a pure delay of the same transit: against the undisturbed run, nothing
    // changes at the heated-line exit until the new material arrives.
    let s = DynamicInputSeries::constant(dt, 1300, ss.inputs);
    let mut line = DynamicLine::new(lossless()).unwrap();
    let base = run_open_loop(&mut line, &s).unwrap();
    let mut line = DynamicLine::new(lossless()).unwrap();
    let mut d = *line.disturbances();
    d.entry_temperature_k += 20.0;
    line.set_disturbances(d).unwrap();
    let run = run_open_loop(&mut line, &s).unwrap();
    let tn = &run.trajectory.column("heated_exit_temperature").unwrap().values;
    let tb = &base.trajectory.column("heated_exit_temperature").unwrap().values;
    let t = &run.trajectory.time_s;
    let k = (0..tn.len()).find(|&i| (tn[i] - tb[i]).abs() > 1e-6).unwrap();
    let start = t[k];
    let transit = transit_from(&run, &line);
    let jump = tn[k + 2] - tb[k + 2];
    println!(
        "entry +20 K: first seen at the heated-line exit after {start:.2} s (L_h/v_in = {transit:.2} s), \
         +{jump:.3} K two samples later, +{:.3} K at the end",
        tn.last().unwrap() - tb.last().unwrap()
    );
    assert!((start - transit).abs() <= dt + 1e-9);
    assert!((jump - 20.0).abs() < 1.0);
}

#[test]
fn a_run_that_melts_the_strip_stops_with_time_and_temperature() {
    let mut line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let mut u = nominal_u(&line);
    u[2] *= 3.0;
    let s = DynamicInputSeries::constant(0.1, 3000, u);
    let run = run_open_loop(&mut line, &s).unwrap();
    let e = run.stopped.expect("must melt");
    println!("{e}");
    match e {
        PlantError::StripMelted {
            time_s,
            temperature_k,
            solidus_k,
            ..
        } => {
            assert!(time_s > 0.0 && temperature_k >= solidus_k);
        }
        other => panic!("expected StripMelted, got {other}"),
    }
}

#[test]
fn heated_line_alone_transports_exactly() {
    use cefas_plant::dynamic::electrical::Electrical;
    use cefas_plant::dynamic::thermal::{HeatedLine, ThermalProps};
    let p = lossless();
    let props = ThermalProps::new(&p);
    let el = Electrical::new(&p);
    let mut hl = HeatedLine::new(&p);
    let s = el.percolation(0.6);
    let (v, dt) = (0.0186, 0.1);
    hl.fill(&props, v * dt, 0.6, 0.02, s, |_| 300.0);
    let r = hl.resistance(&el);
    let mut t_exit = Vec::new();
    for _ in 0..1500 {
        hl.resistance(&el);
        hl.step(&props, dt, 4000.0, v * dt, 300.0, 0.6, 0.02, s);
        t_exit.push(hl.exit_temperature());
    }
    let transit = hl.length_m / v;
    let end = *t_exit.last().unwrap();
    let k = t_exit.iter().position(|x| (end - x).abs() < 1e-9 * end).unwrap();
    let settled = (k + 1) as f64 * dt;
    let expect = 300.0 + 4000.0f64.powi(2) * r / (500.0 * 7900.0 * 0.6 * 0.08 * 0.02 * v);
    println!("heated line alone: settled at {settled:.2} s, L_h/v = {transit:.2} s, T_exit {end:.3} K (closed form {expect:.3} K)");
    assert!((settled - transit).abs() <= dt + 1e-9);
    // Exact to one thermal step of heating (the exit sample is the temperature of the cell at L_h).
    assert!((end - expect).abs() <= (expect - 300.0) * dt / transit + 1e-9);
}
