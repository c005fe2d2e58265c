//! The closed-loop simulator and table 5.2 reproduced from the thesis' gains.

use cefas_control::reference::Reference;
use cefas_control::sim::{closed_loop, closed_loop_step_info, tf_step};
use cefas_control::{simulate, DiscretePid, DiscretePidParams, PidGains, SimOptions, SimResult};
use cefas_lti::{SsPlant, Tf};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

/// The one step-info of the workspace (the LTI core's) on samples from `y0` towards `y_final`.
fn step_info(
    t: &[f64],
    y: &[f64],
    y0: f64,
    y_final: f64,
) -> cefas_lti::Result<cefas_lti::response::stepinfo::StepInfo> {
    cefas_lti::response::stepinfo::stepinfo_data(t, y, y_final, y0, &Default::default())
}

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

/// Table 5.2 with the thesis' gains (parallel form, Tf = 1/N).
#[test]
fn table_5_2_reproduced_from_the_thesis_gains() {
    let f = fixture();
    // (plant, kp, ki, kd, N, rise ± tol, settling ± tol, overshoot ± tol) from the issue
    let rows = [
        (
            "tf21_sys",
            1.6e-7,
            3.2e-8,
            -6.1e-8,
            1.0,
            (1.44, 0.05),
            (12.4, 0.3),
            (13.2, 0.5),
        ),
        (
            "tf71",
            -2.3e-7,
            -2.2e-9,
            -1.3e-6,
            1.0,
            (154.0, 3.0),
            (574.0, 10.0),
            (7.9, 0.5),
        ),
    ];
    for (name, kp, ki, kd, n, rise, settle, os) in rows {
        let g = PidGains::with_n(kp, ki, kd, n).unwrap();
        let si = closed_loop_step_info(&plant(name), &g, 40001).unwrap().expect("stable");
        assert!((si.rise_time - rise.0).abs() <= rise.1, "{name}: rise {}", si.rise_time);
        assert!(
            (si.settling_time - settle.0).abs() <= settle.1,
            "{name}: settling {}",
            si.settling_time
        );
        assert!(
            (si.overshoot - os.0).abs() <= os.1,
            "{name}: overshoot {}",
            si.overshoot
        );
        // and against python-control's step_info on the same loop
        let pc = &f["table52"][name]["step_info"];
        assert!((si.rise_time - pc["RiseTime"].as_f64().unwrap()).abs() < 0.01 * si.rise_time);
        assert!((si.settling_time - pc["SettlingTime"].as_f64().unwrap()).abs() < 0.01 * si.settling_time);
        assert!((si.overshoot - pc["Overshoot"].as_f64().unwrap()).abs() < 0.05);
    }
    let pi = PidGains::with_n(-8.8e-9, -1.9e-10, 0.0, 0.0).unwrap();
    assert!(closed_loop_step_info(&plant("tf051"), &pi, 1001).unwrap().is_none());
    let t = closed_loop(&plant("tf051"), &pi).unwrap();
    let worst = t
        .poles()
        .unwrap()
        .iter()
        .map(|p| p.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let expect = f["table52"]["tf051"]["max_pole_real"].as_f64().unwrap();
    assert!(
        (worst - expect).abs() < 1e-6 * expect.abs().max(1e-3),
        "{worst} vs {expect}"
    );
}

#[test]
fn sampled_loop_matches_the_continuous_step_for_small_ts() {
    let p = plant("second_order");
    let g = PidGains::new(2.0, 1.5, 0.3, 0.05).unwrap();
    let (t, y) = tf_step(&closed_loop(&p, &g).unwrap(), 10.0, 1001).unwrap();
    let mut pl = SsPlant::new(cefas_lti::convert::tf2ss(&p).unwrap());
    let mut c = DiscretePid::new(DiscretePidParams::new(g, 0.001)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let res = simulate(
        &mut pl,
        &mut c,
        &[Reference::step(0.0, 1.0)],
        &SimOptions::new(10.0),
        &mut rng,
    )
    .unwrap();
    for k in 0..t.len() {
        assert!((res.y[0][k * 10] - y[k]).abs() < 5e-3, "t = {}", t[k]);
    }
    let si = res.step_info(0).unwrap();
    assert!(si.settling_time > 0.0 && si.overshoot >= 0.0);
    let m = res.error_integrals(0).unwrap();
    assert!(m.iae > 0.0 && m.ise > 0.0 && m.itae > 0.0 && m.effort_sq > 0.0);
}

#[test]
fn noise_is_seeded_and_disturbances_are_rejected() {
    let p = plant("second_order");
    let g = PidGains::new(2.0, 1.5, 0.0, 0.0).unwrap();
    let run = |seed: u64| {
        let mut pl = SsPlant::new(cefas_lti::convert::tf2ss(&p).unwrap());
        let mut c = DiscretePid::new(DiscretePidParams::new(g, 0.01)).unwrap();
        let mut o = SimOptions::new(30.0).limits(-5.0, 5.0);
        o.noise_std = vec![0.01];
        o.input_disturbance = vec![Reference::Step {
            t0: 15.0,
            from: 0.0,
            to: 0.5,
        }];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        simulate(&mut pl, &mut c, &[Reference::step(1.0, 1.0)], &o, &mut rng).unwrap()
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a, b);
    assert_ne!(a.y_meas, c.y_meas);
    // the integrator removes the load disturbance: mean of the last 2 s near the reference
    let n = a.t.len();
    let tail: f64 = a.y[0][n - 200..].iter().sum::<f64>() / 200.0;
    assert!((tail - 1.0).abs() < 0.01, "{tail}");
    assert!(a.u[0].iter().all(|u| *u <= 5.5 + 1e-12));
}

#[test]
fn reference_profiles() {
    let r = Reference::Ramp {
        t0: 1.0,
        start: 0.0,
        slope: 2.0,
        end: Some(3.0),
    };
    assert_eq!(r.value(0.5), 0.0);
    assert_eq!(r.value(2.0), 2.0);
    assert_eq!(r.value(10.0), 3.0);
    let s = Reference::Sequence {
        points: vec![(0.0, 1.0), (5.0, 2.0), (7.0, -1.0)],
    };
    assert_eq!(s.value(4.9), 1.0);
    assert_eq!(s.value(6.0), 2.0);
    assert_eq!(s.value(8.0), -1.0);
    let dir = std::env::temp_dir().join(format!("cefas-pid-ref-{}.csv", std::process::id()));
    std::fs::write(&dir, "t,pressure\n0,0\n1,10\n3,10\n").unwrap();
    let f = Reference::from_file(&dir).unwrap();
    assert_eq!(f.value(0.5), 5.0);
    assert_eq!(f.value(2.0), 10.0);
    assert_eq!(f.value(9.0), 10.0);
    std::fs::write(&dir, "0,0\n1,x\n").unwrap();
    let e = Reference::from_file(&dir).unwrap_err().to_string();
    assert!(e.contains("line 2"), "{e}");
    std::fs::remove_file(&dir).ok();
    assert!(Reference::Sequence {
        points: vec![(1.0, 0.0), (0.5, 1.0)]
    }
    .validate()
    .is_err());
}

#[test]
fn simulator_rejects_mismatched_options() {
    let p = plant("second_order");
    let mut pl = SsPlant::new(cefas_lti::convert::tf2ss(&p).unwrap());
    let mut c = DiscretePid::new(DiscretePidParams::new(PidGains::new(1.0, 0.0, 0.0, 0.0).unwrap(), 0.01)).unwrap();
    let mut o = SimOptions::new(1.0);
    o.noise_std = vec![0.1, 0.2];
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert!(simulate(&mut pl, &mut c, &[Reference::step(0.0, 1.0)], &o, &mut rng).is_err());
}

mod line {
    //! The nonlinear line (cefas-plant): voltage within ±10 V, stroke within the end stops, a 10 % pressure
    //! step, and anti-windup against a saturating step.
    //!
    //! Measured limitation: the linearized line is an integrator times a lightly damped actuator mode
    //! (9.4 rad/s, damping 0.23) and fast poles; with 60 degrees of phase margin the crossover stays near
    //! 2.5 rad/s and the 2 % settling time of a 10 % step is about 2 s, not under 1 s (see
    //! docs/parts/validation-pid.md).
    use super::*;
    use cefas_control::pidtune::pidtune;
    use cefas_control::{AntiWindup, PidType, TuneOptions};
    use cefas_plant::linearize::{linearize, trim};
    use cefas_plant::{Line, PlantParams};

    const P0: f64 = 50.0; // MPa
    const TS: f64 = 1e-3;

    fn setup(kind: PidType) -> (Line, Vec<f64>, PidGains, usize) {
        let line = Line::new(&PlantParams::default()).unwrap();
        let tr = trim(&line, P0).unwrap();
        let lin = cefas_lti::convert::ss2tf(&linearize(&line, &tr).unwrap()).unwrap();
        let opts = TuneOptions {
            max_crossover: Some(0.05 * std::f64::consts::PI / TS),
            ..Default::default()
        };
        let r = pidtune(&lin, kind, &opts).unwrap();
        assert!(r.report.stable && r.report.phase_margin >= 59.5);
        let pos = line.actuator().actuator().position_index();
        (line, tr.state, r.gains, pos)
    }

    fn run(line: &Line, x0: &[f64], g: &PidGains, step: f64, aw: AntiWindup, t_final: f64, lim: f64) -> SimResult {
        let mut l = line.clone();
        // the actuator limit is the simulator's; the controller learns the applied input through `applied`
        let mut c = DiscretePid::new(DiscretePidParams::new(*g, TS).anti_windup(aw)).unwrap();
        let mut o = SimOptions::new(t_final).limits(-lim, lim);
        o.x0 = Some(x0.to_vec());
        o.record_states = true;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        simulate(
            &mut l,
            &mut c,
            &[Reference::Step {
                t0: 0.0,
                from: P0,
                to: P0 + step,
            }],
            &o,
            &mut rng,
        )
        .unwrap()
    }

    #[test]
    fn tuned_pid_holds_the_limits_and_settles_a_10_percent_step() {
        let (line, x0, g, pos) = setup(PidType::PD);
        let res = run(
            &line,
            &x0,
            &g,
            0.1 * P0,
            AntiWindup::BackCalculation { tt: None },
            6.0,
            10.0,
        );
        let si = step_info(&res.t, &res.y[0], P0, 1.1 * P0).unwrap();
        eprintln!("nonlinear line, PD, 10 % step: {si:?}");
        assert!(si.settling_time < 3.0, "settling {} s", si.settling_time);
        assert!(si.overshoot < 5.0, "overshoot {}", si.overshoot);
        assert!(res.u[0].iter().all(|u| u.abs() <= 10.0));
        let stroke = 0.1524;
        assert!(res.x.iter().all(|x| (0.0..=stroke).contains(&x[pos])));
        // PIDF (the thesis' structure) also settles, with the overshoot of a type-2 loop
        let (_, _, g, _) = setup(PidType::PIDF);
        let res = run(
            &line,
            &x0,
            &g,
            0.1 * P0,
            AntiWindup::BackCalculation { tt: None },
            6.0,
            10.0,
        );
        let si = step_info(&res.t, &res.y[0], P0, 1.1 * P0).unwrap();
        eprintln!("nonlinear line, PIDF, 10 % step: {si:?}");
        assert!(si.settling_time.is_finite() && res.u[0].iter().all(|u| u.abs() <= 10.0));
    }

    /// The robust gains never reach 10 V on this line (a 10 % step needs about 0.02 V), so the saturated step
    /// uses a supply limit of 0.5 mV to make the integrator wind up.
    #[test]
    fn anti_windup_cuts_the_saturated_overshoot_threefold() {
        let (line, x0, g, _) = setup(PidType::PIDF);
        let step = 0.1 * P0;
        let lim = 5e-4;
        let none = run(&line, &x0, &g, step, AntiWindup::None, 6.0, lim);
        let bc = run(&line, &x0, &g, step, AntiWindup::BackCalculation { tt: None }, 6.0, lim);
        let cl = run(&line, &x0, &g, step, AntiWindup::Clamping, 6.0, lim);
        assert!(none.saturation_fraction() > 0.02, "the step must saturate the supply");
        let os = |r: &SimResult| step_info(&r.t, &r.y[0], P0, P0 + step).unwrap().overshoot;
        let (a, b, c) = (os(&none), os(&bc), os(&cl));
        eprintln!("saturated step overshoot: none {a} %, back-calculation {b} %, clamping {c} %");
        assert!(a >= 3.0 * b, "overshoot without {a} %, with back-calculation {b} %");
        assert!(a >= 3.0 * c, "overshoot without {a} %, with clamping {c} %");
    }
}

/// A plant's typed error (here the line's refused bite, with its figures) reaches the caller of the one loop
/// as the source of `LtiError::Plant`, not as a string.
#[test]
fn a_plant_error_reaches_the_caller_typed() {
    use cefas_control::{ControlError, Controller};
    use cefas_lti::LtiError;
    use cefas_plant::{params::PlantParams, Line, PlantError};
    struct Hold(f64);
    impl Controller for Hold {
        fn n_measurements(&self) -> usize {
            1
        }
        fn n_controls(&self) -> usize {
            1
        }
        fn sample_time(&self) -> f64 {
            0.01
        }
        fn reset(&mut self) {}
        fn update(&mut self, _t: f64, _r: &[f64], _y: &[f64], u: &mut [f64]) {
            u[0] = self.0;
        }
        fn name(&self) -> String {
            "hold".into()
        }
    }
    let mut line = Line::new(&PlantParams::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // 10 V drives the load down at about 31 mm/s: past the bite limit within a second
    let err = simulate(
        &mut line,
        &mut Hold(10.0),
        &[Reference::step(0.0, 0.0)],
        &SimOptions::new(5.0).limits(-10.0, 10.0),
        &mut rng,
    )
    .unwrap_err();
    let ControlError::Lti(LtiError::Plant(failure)) = &err else {
        panic!("expected a plant failure, got {err:?}")
    };
    match failure.error().downcast_ref::<PlantError>() {
        Some(PlantError::BiteRefused { draft, max_draft, .. }) => assert!(draft > max_draft),
        other => panic!("expected a refused bite, got {other:?}"),
    }
}
