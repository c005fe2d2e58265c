//! Automatic tuning: MATLAB's documented example, loop analysis against python-control, the thesis plants,
//! MIGO against a scipy optimum, SIMC against hand-computed rules.

use cefas_control::pidtune::{analyze_loop, find_stabilizing, half_rule, migo, simc, MigoOptions};
use cefas_control::sim::closed_loop_step_info;
use cefas_control::{pidtune, ControlError, PidGains, PidType, TuneOptions};
use cefas_lti::Tf;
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
    (a - b).abs() / b.abs()
}

/// MATLAB documentation, `pidtune` example "PI controller": `sys = zpk([],[-1 -1 -1],1); [C,info] =
/// pidtune(sys,'PI')` gives Kp = 1.14, Ki = 0.454, CrossoverFrequency = 0.5205, PhaseMargin = 60.
#[test]
fn matlab_documented_pi_example_within_2_percent() {
    let r = pidtune(&plant("matlab_example"), PidType::PI, &TuneOptions::default()).unwrap();
    assert!(rel(r.gains.kp, 1.14) < 0.02, "kp {}", r.gains.kp);
    assert!(rel(r.gains.ki, 0.454) < 0.02, "ki {}", r.gains.ki);
    assert!(rel(r.report.crossover, 0.5205) < 0.02, "wc {}", r.report.crossover);
    assert!(rel(r.report.phase_margin, 60.0) < 0.02, "pm {}", r.report.phase_margin);
    assert!(r.report.stable);
}

#[test]
fn loop_analysis_matches_python_control() {
    let f = fixture();
    for case in f["loops"].as_array().unwrap() {
        let name = case["plant"].as_str().unwrap();
        let g = vecf(&case["gains"]);
        let gains = PidGains::new(g[0], g[1], g[2], g[3]).unwrap();
        let rep = analyze_loop(&plant(name), &gains).unwrap();
        assert_eq!(rep.stable, case["stable"].as_bool().unwrap(), "{name}");
        let pm = case["pm"].as_f64().unwrap();
        assert!(
            (rep.phase_margin - pm).abs() < 0.05,
            "{name}: pm {} vs {pm}",
            rep.phase_margin
        );
        assert!(
            rel(rep.crossover, case["wcp"].as_f64().unwrap()) < 1e-4,
            "{name}: wc {}",
            rep.crossover
        );
        match case["gm"].as_f64() {
            Some(gm) if gm.is_finite() => assert!(
                rel(rep.gain_margin, gm) < 1e-3,
                "{name}: gm {} vs {gm}",
                rep.gain_margin
            ),
            _ => assert!(rep.gain_margin.is_infinite(), "{name}: gm {}", rep.gain_margin),
        }
        let ms = case["ms"].as_f64().unwrap();
        assert!(rel(rep.ms, ms) < 1e-3, "{name}: ms {} vs {ms}", rep.ms);
    }
}

fn thesis_settling(name: &str) -> f64 {
    fixture()["table52"][name]["step_info"]["SettlingTime"]
        .as_f64()
        .unwrap()
}

#[test]
fn tuned_thesis_plants_are_stable_with_60_degrees_and_settle_faster() {
    for name in ["tf71", "tf21_sys"] {
        let p = plant(name);
        for kind in [PidType::PI, PidType::PIDF] {
            let r = pidtune(&p, kind, &TuneOptions::default()).unwrap();
            assert!(r.report.stable, "{name} {kind:?}");
            assert!(
                r.report.phase_margin >= 59.5,
                "{name} {kind:?}: pm {}",
                r.report.phase_margin
            );
            let si = closed_loop_step_info(&p, &r.gains, 20001).unwrap().expect("stable");
            let ts = thesis_settling(name);
            assert!(
                si.settling_time < ts,
                "{name} {kind:?}: settles {} vs thesis {ts}",
                si.settling_time
            );
        }
    }
}

#[test]
fn tf051_pi_is_stabilized_or_explained() {
    let p = plant("tf051");
    match pidtune(&p, PidType::PI, &TuneOptions::default()) {
        Ok(r) => {
            assert!(r.report.stable);
            assert!(r.report.phase_margin >= 59.5);
        }
        Err(ControlError::NoStabilizingController {
            open_loop_rhp_poles,
            reason,
            ..
        }) => {
            // tf051 as printed has a pole pair at +6.5e-6 +- 0.0754j
            assert_eq!(open_loop_rhp_poles, 2, "{reason}");
            assert!(reason.contains("unstable poles"), "{reason}");
        }
        Err(e) => panic!("unexpected error {e}"),
    }
    // a stabilizing PI exists when the margins are not required (tiny gains leave the resonance alone)
    let (g, rep) = find_stabilizing(&p, PidType::PI, (-13.0, -8.0), 11).unwrap();
    assert!(rep.stable && rep.encirclements == 2, "{g:?} {rep:?}");
    // and the thesis' PI is not one of them
    let thesis = PidGains::new(-8.8e-9, -1.9e-10, 0.0, 0.0).unwrap();
    let rep = analyze_loop(&p, &thesis).unwrap();
    assert!(!rep.stable);
}

#[test]
fn negative_nonminimum_phase_and_integrating_plants() {
    for (name, kind) in [
        ("negative", PidType::PI),
        ("negative", PidType::PIDF),
        ("nmp", PidType::PI),
        ("integrating", PidType::PI),
        ("integrating", PidType::PID),
        ("second_order", PidType::PD),
        ("second_order", PidType::P),
        ("second_order", PidType::I),
    ] {
        let r = pidtune(&plant(name), kind, &TuneOptions::default()).unwrap_or_else(|e| panic!("{name} {kind:?}: {e}"));
        assert!(r.report.stable, "{name} {kind:?}");
        assert!(
            r.report.phase_margin >= 59.5,
            "{name} {kind:?}: {}",
            r.report.phase_margin
        );
        if name == "negative" {
            assert!(r.gains.kp < 0.0 && r.gains.ki < 0.0, "{:?}", r.gains);
        }
    }
}

#[test]
fn fixed_crossover_is_honoured() {
    let o = TuneOptions {
        crossover: Some(0.3),
        ..Default::default()
    };
    let r = pidtune(&plant("matlab_example"), PidType::PI, &o).unwrap();
    assert!(rel(r.report.crossover, 0.3) < 1e-6);
    assert!((r.report.phase_margin - 60.0).abs() < 1e-6);
    let bad = TuneOptions {
        phase_margin: 95.0,
        ..Default::default()
    };
    assert!(pidtune(&plant("matlab_example"), PidType::PI, &bad).is_err());
}

#[test]
fn migo_matches_the_constrained_optimum() {
    let f = fixture();
    let m = &f["migo"];
    let r = migo(&plant("matlab_example"), PidType::PI, &MigoOptions::default()).unwrap();
    assert!(r.report.ms <= 1.4 + 1e-6, "ms {}", r.report.ms);
    assert!(
        rel(r.gains.ki, m["ki"].as_f64().unwrap()) < 0.02,
        "ki {} vs {}",
        r.gains.ki,
        m["ki"]
    );
    assert!(
        rel(r.gains.kp, m["kp"].as_f64().unwrap()) < 0.05,
        "kp {} vs {}",
        r.gains.kp,
        m["kp"]
    );
    let pid = migo(&plant("matlab_example"), PidType::PIDF, &MigoOptions::default()).unwrap();
    assert!(pid.report.ms <= 1.4 + 1e-6 && pid.report.stable);
    assert!(pid.gains.ki > r.gains.ki, "derivative action allows more integral gain");
}

#[test]
fn simc_from_the_half_rule() {
    let f = fixture();
    let s = &f["simc"];
    let p = Tf::new(&vecf(&s["plant"]["num"]), &vecf(&s["plant"]["den"])).unwrap();
    let m = half_rule(&p, false).unwrap();
    assert!(rel(m.tau1, s["tau1"].as_f64().unwrap()) < 1e-9);
    assert!(rel(m.theta, s["theta"].as_f64().unwrap()) < 1e-9);
    let g = simc(&m, None, false).unwrap();
    assert!(rel(g.kp, s["kp"].as_f64().unwrap()) < 1e-9);
    assert!(rel(g.ki, s["ki"].as_f64().unwrap()) < 1e-9);
    assert!(analyze_loop(&p, &g).unwrap().stable);
    // oscillatory plants are outside the half rule
    assert!(half_rule(&plant("tf71"), false).is_err());
}

fn pid_eval_fixture() -> Value {
    serde_json::from_str(include_str!("../data/pid_eval_margins.json")).unwrap()
}

/// `analyze_loop` takes its margins from the one margin routine of cefas-lti: on a filtered PD loop with two
/// gain crossovers (tools/gen_lti_gaps.py) the phase margin is python-control's (the crossover of smallest
/// |PM|, 101.4 deg at 13.3 rad/s), not the signed minimum of the wrapped margins (-124.9 deg at 0.579 rad/s,
/// what the loop analysis reported before), and every crossover is listed with its margin.
#[test]
fn loop_margins_are_those_of_python_control() {
    let fx = pid_eval_fixture();
    let p = &fx["pid"];
    let plant = Tf::new(&vecf(&p["plant_num"]), &vecf(&p["plant_den"])).unwrap();
    let g = PidGains::new(
        p["kp"].as_f64().unwrap(),
        p["ki"].as_f64().unwrap(),
        p["kd"].as_f64().unwrap(),
        p["tf"].as_f64().unwrap(),
    )
    .unwrap();
    let rep = analyze_loop(&plant, &g).unwrap();
    let e = &p["entry"];
    assert!(rep.stable);
    assert!(
        rel(rep.phase_margin, e["min"]["pm"].as_f64().unwrap()) < 1e-6,
        "{rep:?}"
    );
    assert!(rel(rep.crossover, e["min"]["wpm"].as_f64().unwrap()) < 1e-6, "{rep:?}");
    let (wpm, pm) = (vecf(&e["all"]["wpm"]), vecf(&e["all"]["pm"]));
    assert_eq!(rep.gain_crossovers.len(), wpm.len());
    for k in 0..wpm.len() {
        assert!(
            rel(rep.gain_crossovers[k], wpm[k]) < 1e-6 && rel(rep.phase_margins[k], pm[k]) < 1e-6,
            "{rep:?}"
        );
    }
    let signed = rep.phase_margins.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(rel(signed, p["signed_min_pm"].as_f64().unwrap()) < 1e-6);
    assert!(rep.gain_margin.is_infinite());
}

/// At a fixed crossover where the target cannot be met (PI on 1/(s+1)^3 at 1 rad/s: the plant's phase is
/// -135 deg, so a PI reaches at most 45 deg), the best design is returned with a warning carrying the margin
/// achieved, as MATLAB does; the design meets every crossover with that margin.
#[test]
fn unmet_target_at_a_fixed_crossover_returns_the_best_design() {
    let o = TuneOptions {
        crossover: Some(1.0),
        phase_margin: 60.0,
        ..Default::default()
    };
    let r = pidtune(&plant("matlab_example"), PidType::PI, &o).unwrap();
    let w = r.warnings();
    assert_eq!(w.len(), 1, "{:?}", r.notes);
    assert!(
        w[0].contains("cannot be met") && w[0].contains(&format!("{:.3}", r.report.phase_margin)),
        "{w:?}"
    );
    assert!(r.report.stable);
    assert!(
        r.report.phase_margin < 45.0 && r.report.phase_margin > 40.0,
        "{:?}",
        r.report
    );
    assert!(rel(r.report.crossover, 1.0) < 1e-6, "{:?}", r.report);
}

/// PIDF at a fixed crossover of 1 rad/s on 1/(s+1)^3 (the MATLAB documentation's `pidtune(sys,'PIDF',1.0)`,
/// which documents Tf = 0.00875): cefas keeps the filter divisor N = Td/Tf fixed (10 by default), so its Tf is
/// Td/10; with `filter_divisor` raised the design approaches a smaller Tf with the same 60-degree margin at
/// 1 rad/s. The figures are printed for docs/validation.md.
#[test]
fn pidf_at_unit_crossover_keeps_the_filter_divisor() {
    for n in [10.0, 56.0] {
        let o = TuneOptions {
            crossover: Some(1.0),
            filter_divisor: n,
            ..Default::default()
        };
        let r = pidtune(&plant("matlab_example"), PidType::PIDF, &o).unwrap();
        let g = r.gains;
        eprintln!(
            "PIDF wc 1, N {n}: Kp {:.4} Ki {:.4} Kd {:.4} Tf {:.5}, PM {:.3} deg at {:.4} rad/s, Ms {:.4}",
            g.kp, g.ki, g.kd, g.tf, r.report.phase_margin, r.report.crossover, r.report.ms
        );
        assert!(rel(g.tf, g.kd / g.kp / n) < 1e-9, "{g:?}");
        assert!(
            (r.report.phase_margin - 60.0).abs() < 0.5 && rel(r.report.crossover, 1.0) < 1e-6,
            "{:?}",
            r.report
        );
        assert!(r.warnings().is_empty());
    }
}
