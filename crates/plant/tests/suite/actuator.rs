//! Actuator: transfer functions and poles vs python-control (tools/gen_plant.py), PBH, DC ramp slope,
//! end stops over a script-B.3 PRBS run, exactness vs the scipy zoh solution.

use cefas_lti::Plant;
use cefas_plant::actuator::{Actuator, ActuatorPlant};
use cefas_plant::params::ActuatorParams;
use cefas_plant::structure;
use cefas_plant::StopMode;
use rand::{Rng, SeedableRng};
use serde_json::Value;

fn fixture() -> Value {
    serde_json::from_str(include_str!("../data/actuator.json")).unwrap()
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn model(name: &str) -> Actuator {
    let p = ActuatorParams::default();
    if name == "actuator7" {
        Actuator::full(&p).unwrap()
    } else {
        Actuator::reduced(&p).unwrap()
    }
}

fn check_tf_and_poles(name: &str) {
    let f = &fixture()[name];
    let act = model(name);
    // The matrices are the script's.
    let a = act.a();
    for (i, row) in f["a"].as_array().unwrap().iter().enumerate() {
        for (j, v) in vecf(row).iter().enumerate() {
            assert!((a[(i, j)] - v).abs() <= 1e-12 * v.abs().max(1.0), "{name} A[{i},{j}]");
        }
    }
    let tf = act.tf(0).unwrap();
    let num_ref = vecf(&f["tf_num"]);
    let den_ref = vecf(&f["tf_den"]);
    let (num, den) = (tf.num().to_vec(), tf.den().to_vec());
    assert_eq!(num.len(), num_ref.len(), "{name} numerator degree: {num:?}");
    assert_eq!(den.len(), den_ref.len(), "{name} denominator degree");
    let lead = den[0];
    let mut worst: f64 = 0.0;
    for (x, r) in num.iter().zip(&num_ref) {
        worst = worst.max(rel(x / lead, *r));
    }
    let nd = den.len();
    for k in 0..nd - 1 {
        worst = worst.max(rel(den[k] / lead, den_ref[k]));
    }
    assert!(worst < 1e-8, "{name} tf coefficients: worst relative error {worst:.3e}");
    // The constant term is the rigid-body pole at 0: rounding noise in both.
    assert!(
        (den[nd - 1] / lead).abs() < 1e-8 * den_ref[nd - 2].abs(),
        "{name} constant term {}",
        den[nd - 1]
    );
    // Poles: each reference pole matched within 1e-8 relative (absolute 1e-8 for the zero pole).
    let poles = act.ss_position().unwrap().poles().unwrap();
    let mut used = vec![false; poles.len()];
    let mut worst_p: f64 = 0.0;
    for pr in f["poles"].as_array().unwrap() {
        let pr = vecf(pr);
        let (k, d) = poles
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, p)| (k, ((p.re - pr[0]).powi(2) + (p.im - pr[1]).powi(2)).sqrt()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[k] = true;
        let scale = (pr[0].powi(2) + pr[1].powi(2)).sqrt().max(1.0);
        worst_p = worst_p.max(d / scale);
    }
    assert!(worst_p < 1e-8, "{name} poles: worst relative error {worst_p:.3e}");
    let zeros = tf.zeros().unwrap();
    assert_eq!(zeros.len(), 1);
    assert!(
        rel(zeros[0].re, -150.0) < 1e-8 && zeros[0].im.abs() < 1e-8,
        "{name} zero {:?}",
        zeros[0]
    );
    eprintln!("{name}: tf coefficient error {worst:.2e}, pole error {worst_p:.2e}");
}

#[test]
fn full_model_tf_and_poles_match_python_control() {
    check_tf_and_poles("actuator7");
}

#[test]
fn reduced_model_tf_and_poles_match_python_control() {
    check_tf_and_poles("actuator5");
}

#[test]
fn pbh_says_the_full_model_is_minimal() {
    let act = model("actuator7");
    let s = structure::analyze(&act.ss_position().unwrap()).unwrap();
    let min_c = s
        .pbh
        .iter()
        .map(|m| m.controllability_margin)
        .fold(f64::INFINITY, f64::min);
    let min_o = s
        .pbh
        .iter()
        .map(|m| m.observability_margin)
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "naive ranks ctrb {} obsv {}; scaled ranks ctrb {} (cond {:.2e}) obsv {} (cond {:.2e}); PBH min margins \
         ctrb {min_c:.2e} obsv {min_o:.2e}",
        s.naive_controllability.rank,
        s.naive_observability.rank,
        s.scaled_controllability.rank,
        s.scaled_controllability.condition,
        s.scaled_observability.rank,
        s.scaled_observability.condition
    );
    assert_eq!(s.pbh.len(), 7);
    assert!(s.minimal, "PBH margins ctrb {min_c:.3e} obsv {min_o:.3e}");
    assert!(min_c > 1e-9 && min_o > 1e-9);
    // The LTI core's scaled PBH agrees.
    let r = cefas_lti::analysis::pbh(&act.ss_position().unwrap()).unwrap();
    eprintln!(
        "cefas_lti::analysis::pbh: min margins ctrb {:.2e} obsv {:.2e} (tol {:.0e})",
        r.min_ctrb_margin(),
        r.min_obsv_margin(),
        r.tol
    );
    assert!(r.controllable() && r.observable());
    // The transfer function confirms: 7 poles, 1 zero at -150, no pole there (no cancellation).
    let tf = act.tf(0).unwrap();
    let z = tf.zeros().unwrap()[0];
    for p in tf.poles().unwrap() {
        assert!((p - z).norm() > 1.0, "pole {p:?} cancels the zero");
    }
    // A PBH test on an unobservable realization finds the hidden mode.
    let ss = act.ss_position().unwrap();
    let n = ss.n_states();
    let mut a = cefas_lti::linalg::zeros(n + 1, n + 1);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = ss.a()[(i, j)];
        }
    }
    a[(n, n)] = -5.0;
    a[(n, 0)] = 1.0; // driven by the current, never seen at the output
    let mut b = cefas_lti::linalg::zeros(n + 1, 1);
    b[(0, 0)] = ss.b()[(0, 0)];
    let mut c = cefas_lti::linalg::zeros(1, n + 1);
    c[(0, n - 1)] = 1.0;
    let aug = cefas_lti::Ss::new(a, b, c, cefas_lti::linalg::zeros(1, 1)).unwrap();
    let s2 = structure::analyze(&aug).unwrap();
    assert!(!s2.minimal);
    let hidden = s2
        .pbh
        .iter()
        .map(|m| m.observability_margin)
        .fold(f64::INFINITY, f64::min);
    eprintln!("hidden-mode observability margin {hidden:.2e}");
    assert!(hidden < 1e-13 && min_o > 1e4 * hidden);
}

#[test]
fn open_loop_step_ramps_at_the_dc_slope() {
    let f = fixture();
    for name in ["actuator7", "actuator5"] {
        let slope_ref = f[name]["ramp_slope"].as_f64().unwrap();
        let act = model(name);
        assert!(
            rel(act.ramp_slope(), slope_ref) < 1e-9,
            "physical DC slope vs tf: {}",
            act.ramp_slope()
        );
        let mut p = ActuatorPlant::new(act, 0.02).unwrap();
        let mut y = [0.0; 3];
        let mut xs = vec![];
        for _ in 0..70 {
            p.step(&[1.0], 0.1).unwrap();
            p.output(&mut y);
            xs.push(y[0]);
        }
        let slope = xs[69] - xs[59]; // metres over the last second, per volt
        assert!(
            rel(slope, slope_ref) < 1e-4,
            "{name}: simulated slope {slope:.6e} vs {slope_ref:.6e}"
        );
        assert!(rel(y[1], slope_ref) < 1e-4, "{name}: velocity {:.6e}", y[1]);
        assert_eq!(p.mode(), StopMode::Free);
    }
}

/// A maximal-length 7-bit LFSR (x^7 + x^6 + 1) PRBS, seeded, each bit held `hold` samples, levels +-amp.
fn prbs(rng: &mut impl Rng, n: usize, hold: usize, amp: f64) -> Vec<f64> {
    let mut reg: u8 = rng.random_range(1..128);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let bit = ((reg >> 6) ^ (reg >> 5)) & 1;
        reg = ((reg << 1) | bit) & 0x7f;
        for _ in 0..hold {
            if out.len() < n {
                out.push(if bit == 1 { amp } else { -amp });
            }
        }
    }
    out
}

#[test]
fn limits_hold_over_a_script_b3_prbs_run() {
    // Script B.3: +-10 V, Ts = 0.1 s, 100 s (N = 1001 samples), the sequence flipped (u_in_re).
    for (name, amp) in [("actuator7", 10.0), ("actuator5", 10.0), ("actuator7", 15.0)] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(33);
        let u: Vec<f64> = prbs(&mut rng, 1001, 3, amp).into_iter().map(|v| -v).collect();
        let act = model(name);
        let stroke = act.params().stroke_m;
        let mut p = ActuatorPlant::new(act, 0.0).unwrap();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut at_stop = 0;
        for &uk in &u {
            p.step(&[uk], 0.1).unwrap();
            let v = p.applied_voltage();
            assert!(v.abs() <= 10.0, "applied voltage {v}");
            let x = p.position();
            lo = lo.min(x);
            hi = hi.max(x);
            assert!((0.0..=stroke).contains(&x), "position {x} left the stroke");
            if p.mode() != StopMode::Free {
                at_stop += 1;
                let vel = p.state()[p.actuator().velocity_index()];
                assert_eq!(vel, 0.0, "velocity on the stop");
            }
        }
        eprintln!(
            "{name} amp {amp}: position {lo:.6}..{hi:.6} m, {at_stop} samples on a stop, {} events",
            p.events()
        );
        assert!(p.events() > 0 && at_stop > 0, "the run must exercise the stops");
    }
}

#[test]
fn upper_stop_holds_and_releases() {
    let act = model("actuator7");
    let stroke = act.params().stroke_m;
    let mut p = ActuatorPlant::new(act, 0.1).unwrap();
    for _ in 0..50 {
        p.step(&[10.0], 0.1).unwrap();
    }
    assert_eq!(p.mode(), StopMode::AtUpper);
    assert_eq!(p.position(), stroke);
    // Reverse: the load leaves the stop and moves down.
    for _ in 0..20 {
        p.step(&[-10.0], 0.1).unwrap();
    }
    assert_eq!(p.mode(), StopMode::Free);
    assert!(p.position() < stroke - 0.01);
}

#[test]
fn without_limits_the_simulation_is_the_exact_zoh_solution() {
    let f = fixture();
    for name in ["actuator7", "actuator5"] {
        let z = &f[name]["zoh"];
        let x0 = vecf(&z["x0"]);
        let u = vecf(&z["u"]);
        let xr: Vec<Vec<f64>> = z["x"].as_array().unwrap().iter().map(vecf).collect();
        let act = model(name);
        let n = act.n_states();
        let mut p = ActuatorPlant::new(act, 0.07).unwrap();
        p.reset(Some(&x0)).unwrap();
        let scale: Vec<f64> = (0..n)
            .map(|i| xr.iter().map(|x| x[i].abs()).fold(0.0, f64::max))
            .collect();
        let mut worst: f64 = 0.0;
        for (k, &uk) in u.iter().enumerate() {
            p.step(&[uk], 0.1).unwrap();
            assert_eq!(p.mode(), StopMode::Free);
            for i in 0..n {
                worst = worst.max((p.state()[i] - xr[k + 1][i]).abs() / scale[i]);
            }
        }
        eprintln!("{name}: worst relative state error vs scipy zoh {worst:.2e}");
        assert!(worst < 1e-9, "{name}: {worst:.3e}");
    }
}

#[test]
fn bad_inputs_are_errors() {
    let act = model("actuator7");
    assert!(ActuatorPlant::new(act.clone(), -0.01).is_err());
    assert!(ActuatorPlant::new(act.clone(), 0.2).is_err());
    let mut p = ActuatorPlant::new(act, 0.05).unwrap();
    assert!(p.step(&[f64::NAN], 0.1).is_err());
    assert!(p.step(&[1.0], 0.0).is_err());
    assert!(p.step(&[1.0, 2.0], 0.1).is_err());
    assert!(p.set_load_force(f64::INFINITY).is_err());
}
