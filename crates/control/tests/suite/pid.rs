//! PID forms, LTI model and the discrete runtime, against python-control fixtures (tools/gen_pid.py).

use cefas_control::pid::{SeriesPid, StandardPid};
use cefas_control::{AntiWindup, Controller, DiscretePid, DiscretePidParams, Discretization, PidGains};
use cefas_lti::{Plant, SsPlant, Tf};
use serde_json::Value;

fn fixture() -> Value {
    serde_json::from_str(include_str!("../data/pid.json")).unwrap()
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn plant(name: &str) -> Tf {
    let f = fixture();
    let p = &f["plants"][name];
    Tf::new(&vecf(&p["num"]), &vecf(&p["den"])).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn forms_match_textbook_conversions() {
    let f = fixture();
    for case in f["forms"].as_array().unwrap() {
        let g = vecf(&case["gains"]);
        let p = PidGains::new(g[0], g[1], g[2], g[3]).unwrap();
        let st = p.to_standard().unwrap();
        let exp = &case["standard"];
        assert!(rel(st.ti, exp[1].as_f64().unwrap()) < 1e-12);
        if g[2] != 0.0 {
            assert!(rel(st.td, exp[2].as_f64().unwrap()) < 1e-12);
            assert!(rel(st.n, exp[3].as_f64().unwrap()) < 1e-12);
        }
        let back = PidGains::from_standard(&st).unwrap();
        for (a, b) in [(back.kp, p.kp), (back.ki, p.ki), (back.kd, p.kd), (back.tf, p.tf)] {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
        if g[2] != 0.0 {
            let se = p.to_series().unwrap();
            let e = vecf(&case["series"]);
            assert!(rel(se.k, e[0]) < 1e-12 && rel(se.ti, e[1]) < 1e-12 && rel(se.td, e[2]) < 1e-12);
            let back = PidGains::from_series(&se).unwrap();
            assert!(rel(back.kp, p.kp) < 1e-12 && rel(back.ki, p.ki) < 1e-12 && rel(back.kd, p.kd) < 1e-12);
        }
        // transfer function equals python-control's (normalize by the leading denominator coefficient)
        let tf = p.to_tf().unwrap();
        let (en, ed) = (vecf(&case["tf"]["num"]), vecf(&case["tf"]["den"]));
        for w in [0.01, 0.3, 1.0, 7.0, 100.0] {
            let s = cefas_lti::C64::new(0.0, w);
            let expect = cefas_lti::poly::eval_c(&en, s) / cefas_lti::poly::eval_c(&ed, s);
            assert!((tf.freq_eval(w) - expect).norm() < 1e-10 * expect.norm(), "w = {w}");
        }
    }
}

#[test]
fn series_form_needs_real_zeros_and_bad_values_are_errors() {
    let p = PidGains::new(1.0, 1.0, 1.0, 0.0).unwrap(); // kp^2 = 1 < 4 ki kd = 4
    assert!(p.to_series().is_err());
    assert!(PidGains::new(f64::NAN, 0.0, 0.0, 0.0).is_err());
    assert!(PidGains::new(1.0, 0.0, 0.0, -1.0).is_err());
    assert!(PidGains::with_n(1.0, 0.0, 1.0, -2.0).is_err());
    assert!(PidGains::with_n(1.0, 0.0, 1.0, 0.0).is_err());
    assert!(PidGains::from_standard(&StandardPid {
        kp: 1.0,
        ti: 0.0,
        td: 0.0,
        n: 10.0
    })
    .is_err());
    assert!(PidGains::from_series(&SeriesPid {
        k: 1.0,
        ti: 0.0,
        td: 0.0,
        tf: 0.0
    })
    .is_err());
    let pi = PidGains::with_n(-8.8e-9, -1.9e-10, 0.0, 0.0).unwrap(); // table 5.2 writes N = 0 for the PI
    assert_eq!(pi.tf, 0.0);
    assert!(pi.is_proper());
}

#[test]
fn state_space_and_two_dof_models() {
    let p = PidGains::new(2.0, 1.5, 0.3, 0.05).unwrap();
    let ss = p.to_ss().unwrap();
    let tf = p.to_tf().unwrap();
    let two = p.to_ss_2dof(0.5, 0.0).unwrap();
    let sstf = cefas_lti::convert::ss2tf(&ss).unwrap();
    for w in [0.01, 0.5, 3.0, 40.0] {
        assert!((sstf.freq_eval(w) - tf.freq_eval(w)).norm() < 1e-9 * tf.freq_eval(w).norm());
        // y channel of the 2-DOF model is -C(s)
        let ty = cefas_lti::convert::ss2tf_channel(&two, 0, 1).unwrap().model;
        assert!((ty.freq_eval(w) + tf.freq_eval(w)).norm() < 1e-9 * tf.freq_eval(w).norm());
        // r channel: 0.5 Kp + Ki/s (c = 0: no derivative on r)
        let tr = cefas_lti::convert::ss2tf_channel(&two, 0, 0).unwrap().model;
        let s = cefas_lti::C64::new(0.0, w);
        let expect = 0.5 * 2.0 + 1.5 / s;
        assert!((tr.freq_eval(w) - expect).norm() < 1e-9 * expect.norm());
    }
    let ideal = PidGains::new(1.0, 1.0, 1.0, 0.0).unwrap();
    assert!(ideal.to_ss().is_err());
}

/// Runs a discrete PID on the fixture plant and returns the largest output error against the continuous
/// closed-loop step response (python-control) on the fixture's grid.
fn conv_error(h: f64, method: Discretization) -> f64 {
    let f = fixture();
    let c = &f["convergence"];
    let g = vecf(&c["gains"]);
    let t = vecf(&c["t"]);
    let y = vecf(&c["y"]);
    let p = plant("second_order");
    let mut pl = SsPlant::new(cefas_lti::convert::tf2ss(&p).unwrap());
    let gains = PidGains::new(g[0], g[1], g[2], g[3]).unwrap();
    let mut pid = DiscretePid::new(DiscretePidParams::new(gains, h).method(method)).unwrap();
    let per = ((t[1] - t[0]) / h).round() as usize;
    let mut yk = [0.0];
    let mut u = [0.0];
    let mut err = 0.0f64;
    let steps = (t.len() - 1) * per;
    for k in 0..=steps {
        pl.output(&mut yk);
        if k % per == 0 {
            err = err.max((yk[0] - y[k / per]).abs());
        }
        pid.update(k as f64 * h, &[1.0], &yk, &mut u);
        if k < steps {
            pl.step(&u, h).unwrap();
        }
    }
    err
}

#[test]
fn discrete_runtime_converges_to_the_continuous_loop_first_order() {
    for method in [
        Discretization::BackwardEuler,
        Discretization::Tustin,
        Discretization::ForwardEuler,
    ] {
        let hs = [0.01, 0.005, 0.0025, 0.00125];
        let errs: Vec<f64> = hs.iter().map(|&h| conv_error(h, method)).collect();
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        // the sample-and-hold delays the loop by h/2: first-order convergence for every rule
        for o in &orders {
            assert!((0.8..1.4).contains(o), "{method:?}: errors {errs:?}, orders {orders:?}");
        }
        assert!(errs[3] < 5e-3, "{method:?}: {errs:?}");
    }
}

#[test]
fn forward_euler_and_tustin_reject_unstable_derivative_settings() {
    let g = PidGains::new(1.0, 0.0, 1.0, 0.01).unwrap();
    let fe = DiscretePidParams::new(g, 0.05).method(Discretization::ForwardEuler);
    assert!(DiscretePid::new(fe).is_err());
    let ideal = PidGains::new(1.0, 0.0, 1.0, 0.0).unwrap();
    assert!(DiscretePid::new(DiscretePidParams::new(ideal, 0.01).method(Discretization::Tustin)).is_err());
    assert!(DiscretePid::new(DiscretePidParams::new(g, -1.0)).is_err());
    assert!(DiscretePid::new(DiscretePidParams::new(g, 0.001).limits(1.0, -1.0)).is_err());
}

/// Overshoot of a saturated PI loop on `1/(s+1)` for a step to 1 with |u| <= 1.2.
fn saturated_overshoot(aw: AntiWindup) -> f64 {
    let p = Tf::new(&[1.0], &[1.0, 1.0]).unwrap();
    let mut pl = SsPlant::new(cefas_lti::convert::tf2ss(&p).unwrap());
    let g = PidGains::new(4.0, 8.0, 0.0, 0.0).unwrap();
    let h = 0.01;
    let mut pid = DiscretePid::new(DiscretePidParams::new(g, h).limits(-1.2, 1.2).anti_windup(aw)).unwrap();
    let (mut y, mut u) = ([0.0], [0.0]);
    let mut peak = 0.0f64;
    for k in 0..2000 {
        pl.output(&mut y);
        peak = peak.max(y[0]);
        pid.update(k as f64 * h, &[1.0], &y, &mut u);
        pid.applied(&u);
        pl.step(&u, h).unwrap();
    }
    assert!((y[0] - 1.0).abs() < 1e-3, "steady state {}", y[0]);
    100.0 * (peak - 1.0).max(0.0)
}

#[test]
fn anti_windup_reduces_overshoot() {
    let none = saturated_overshoot(AntiWindup::None);
    let bc = saturated_overshoot(AntiWindup::BackCalculation { tt: None });
    let cl = saturated_overshoot(AntiWindup::Clamping);
    assert!(none > 10.0, "no anti-windup overshoot {none}");
    assert!(bc * 3.0 < none, "back-calculation {bc} vs {none}");
    assert!(cl * 3.0 < none, "clamping {cl} vs {none}");
}

#[test]
fn gain_changes_are_bumpless() {
    let g = PidGains::new(2.0, 1.0, 0.5, 0.1).unwrap();
    let mut pid = DiscretePid::new(DiscretePidParams::new(g, 0.01)).unwrap();
    let mut u_prev = 0.0;
    for k in 0..100 {
        u_prev = pid.step(1.0, 0.3 + 0.001 * k as f64);
    }
    pid.set_gains(PidGains::new(5.0, 0.2, 0.0, 0.0).unwrap()).unwrap();
    // same r, y as the last sample: the output moves only by one integration increment (0.2 * 0.01 * e)
    let u_next = pid.step(1.0, 0.3 + 0.001 * 99.0);
    assert!(
        (u_next - u_prev).abs() < 0.2 * 0.01 * 1.0 + 1e-12,
        "{u_prev} -> {u_next}"
    );
    // the same change without the bumpless reset would jump by about (5 - 2) * e
    assert_eq!(pid.name(), "PI");
    pid.reset();
    assert_eq!(pid.integral(), 0.0);
}

#[test]
fn setpoint_weights_change_the_reference_response_only() {
    let g = PidGains::new(2.0, 1.0, 0.5, 0.1).unwrap();
    let mut one = DiscretePid::new(DiscretePidParams::new(g, 0.01)).unwrap();
    let mut two = DiscretePid::new(DiscretePidParams::new(g, 0.01).weights(0.0, 0.0)).unwrap();
    // a measurement change with constant reference 0: identical outputs
    for k in 0..50 {
        let y = (k as f64 * 0.1).sin();
        assert!((one.step(0.0, y) - two.step(0.0, y)).abs() < 1e-12);
    }
    one.reset();
    two.reset();
    // a reference step: b = c = 0 gives no proportional or derivative kick
    let u1 = one.step(1.0, 0.0);
    let u2 = two.step(1.0, 0.0);
    assert!(u1 > 2.0 && (u2 - 1.0 * 0.01).abs() < 1e-12, "{u1} {u2}");
}
