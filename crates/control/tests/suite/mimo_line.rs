//! The MIMO pieces on the dynamic CEFAS line's linearization (cefas_plant::dynamic, nominal point): the 2x2
//! model actuator voltage and heating power -> mean pressure and gap temperature; its steady-state RGA and
//! pairing, and the MIMO LQI tracking a +10 % pressure step and a +50 K temperature step with zero
//! steady-state error (both outputs), through `cefas_control::simulate` on the exact (zoh) linear model.

use cefas_control::decouple::{rga, suggest_pairing};
use cefas_control::lqg::{dc_gain, MimoLqiController, MimoLqiWeights};
use cefas_control::{simulate, Reference, SimOptions};
use cefas_lti::system::SsPlant;
use cefas_lti::{Mat, Ss};
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{linearize_dynamic, SteadyTarget};
use cefas_plant::DynamicLine;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Inputs [V_a, P_h] -> outputs [mean pressure (MPa), gap temperature (K)], deviations; and (p0, T0).
fn line_2x2() -> (Ss, f64, f64) {
    let line = DynamicLine::new(DynamicLineParams::default()).unwrap();
    let nom = line.nominal_steady_state().unwrap().clone();
    let lin = linearize_dynamic(
        &line,
        SteadyTarget::Voltage(nom.inputs[0]),
        nom.inputs[1],
        nom.inputs[2],
    )
    .unwrap();
    let (ip, it) = (
        lin.outputs.iter().position(|o| o.0 == "mean_pressure").unwrap(),
        lin.outputs.iter().position(|o| o.0 == "gap_temperature").unwrap(),
    );
    let ss = &lin.ss;
    let n = ss.n_states();
    let (ins, outs, gain) = ([0usize, 2], [ip, it], [1e-6, 1.0]);
    let b = Mat::from_fn(n, 2, |i, j| ss.b()[(i, ins[j])]);
    let c = Mat::from_fn(2, n, |i, j| gain[i] * ss.c()[(outs[i], j)]);
    let d = Mat::from_fn(2, 2, |i, j| gain[i] * ss.d()[(outs[i], ins[j])]);
    let sys = Ss::new(ss.a().clone(), b, c, d).unwrap();
    (sys, lin.y0[ip] * 1e-6, lin.y0[it])
}

#[test]
fn lqi_tracks_pressure_and_temperature_steps_on_the_line_linearization() {
    let (sys, p0, _t0) = line_2x2();
    let g0 = dc_gain(&sys).unwrap();
    let lam = rga(&g0).unwrap();
    let pairing = suggest_pairing(&lam).unwrap();
    println!("G(0) = {g0:?}\nRGA = {lam:?}\npairing {:?}", pairing.input_of_output);
    // voltage pairs with pressure, heating with temperature
    assert_eq!(pairing.input_of_output, vec![0, 1]);
    let ts = 0.01;
    let dp = 0.1 * p0;
    let w = MimoLqiWeights {
        q_y: vec![1.0 / (dp * dp), 1.0 / 25.0],
        q_x: 1e-9,
        q_i: vec![100.0 / (dp * dp), 1.0 / 25.0],
        r: vec![1.0, 1e-8],
        qn: vec![1.0, 1e6],
        rn: vec![1e-6 * dp * dp, 1e-2],
    };
    let mut ctrl = MimoLqiController::design(&sys, ts, &w, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let mut plant = SsPlant::new(sys.clone());
    let refs = vec![Reference::step(0.5, dp), Reference::step(30.0, 50.0)];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let res = simulate(&mut plant, &mut ctrl, &refs, &SimOptions::new(120.0), &mut rng).unwrap();
    let k = res.t.len() - 1;
    let e_p = (res.y[0][k] - dp).abs() / dp;
    let e_t = (res.y[1][k] - 50.0).abs() / 50.0;
    println!("final errors: pressure {e_p:.2e}, temperature {e_t:.2e}");
    assert!(e_p < 1e-3 && e_t < 1e-3, "pressure {e_p:.2e}, temperature {e_t:.2e}");
    // before the temperature step, pressure has settled and the temperature is back near its reference
    let k29 = res.t.iter().position(|&t| t >= 29.9).unwrap();
    assert!((res.y[0][k29] - dp).abs() < 1e-3 * dp, "{}", res.y[0][k29]);
    assert!(res.y[1][k29].abs() < 0.5, "{}", res.y[1][k29]);
}

#[test]
fn decoupled_decentralized_pi_settles_on_the_line_linearization() {
    use cefas_control::decouple::{static_decoupler, DecentralizedPid, Decoupler, StaticDecoupler};
    use cefas_control::{AntiWindup, DiscretePidParams, PidGains};
    let (sys, p0, _t0) = line_2x2();
    let g0 = dc_gain(&sys).unwrap();
    let ts = 0.01;
    // PI loops shaped on the diagonal channels' frequency responses (G11: 2.1 MPa/V with a lag near 0.35 rad/s
    // and a stand resonance near 8 rad/s, where pidtune finds no 60-degree design; G22: 6.5e-3 K/W with a lag
    // near 0.03 rad/s): crossovers near 1 and 0.1 rad/s, integral times 2.9 s and 12 s
    let gains = [(1.37, 1.37 / 2.9), (740.0, 740.0 / 12.0)];
    for (i, (kp, _)) in gains.iter().enumerate() {
        let h = cefas_lti::response::freq::freqresp(&sys, &[[1.0, 0.1][i]]).unwrap().h[i][i][0];
        assert!(
            (kp * h.norm() - 1.0).abs() < 0.6,
            "loop {i}: |kp G_ii(j wc)| = {}",
            kp * h.norm()
        );
    }
    let loops: Vec<DiscretePidParams> = gains
        .iter()
        .map(|&(kp, ki)| {
            DiscretePidParams::new(PidGains::new(kp, ki, 0.0, 0.0).unwrap(), ts)
                .anti_windup(AntiWindup::BackCalculation { tt: None })
        })
        .collect();
    let w = static_decoupler(&g0, StaticDecoupler::Normalized).unwrap();
    let dp = 0.1 * p0;
    let refs = vec![Reference::step(0.5, dp), Reference::step(30.0, 50.0)];
    for (name, dec) in [("none", Decoupler::None), ("static", Decoupler::Static(w))] {
        let mut ctrl = DecentralizedPid::new(loops.clone(), None, dec).unwrap();
        let mut plant = SsPlant::new(sys.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let res = simulate(&mut plant, &mut ctrl, &refs, &SimOptions::new(400.0), &mut rng).unwrap();
        let k = res.t.len() - 1;
        let e_p = (res.y[0][k] - dp).abs() / dp;
        let e_t = (res.y[1][k] - 50.0).abs() / 50.0;
        println!("{name}: final errors pressure {e_p:.2e}, temperature {e_t:.2e}");
        // within 1 % after 370 s: a slow pole-zero pair near 1e-3 rad/s (|G11| 2.09 -> 2.23 MPa/V between
        // 1e-3 and 0.05 rad/s) leaves a slow tail under PI control (measured: below 0.4 %)
        assert!(
            e_p < 1e-2 && e_t < 1e-2,
            "{name}: pressure {e_p:.2e}, temperature {e_t:.2e}"
        );
    }
}
