//! Step, impulse, initial and forced responses against python-control 0.10.1 (`step_response`,
//! `impulse_response`, `initial_response`, `forced_response`) and scipy 1.15.3 (`signal.lsim`, first- and
//! zero-order hold), on the shared fixture systems (tools/lti_systems.py via tools/gen_lti_response.py).

use cefas_lti::model_file::model_from_value;
use cefas_lti::response::time::{
    default_horizon, impulse, impulse_tf, initial, lsim, lsim_tf, step, step_tf, time_vector, Hold, ResponseKind,
};
use cefas_lti::{Model, Ss};
use serde_json::Value;

fn fixture() -> Value {
    let s = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/response_time.json"))
        .expect("fixture");
    serde_json::from_str(&s).expect("json")
}

fn v1(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("vector")
}

fn v2(v: &Value) -> Vec<Vec<f64>> {
    serde_json::from_value(v.clone()).expect("matrix")
}

fn v3(v: &Value) -> Vec<Vec<Vec<f64>>> {
    serde_json::from_value(v.clone()).expect("3-array")
}

/// Largest sample difference relative to the largest reference magnitude of the signal.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

fn model_ss(case: &Value) -> (Model, Ss) {
    let m = model_from_value(&case["model"]).expect("model");
    let ss = m.to_ss().expect("ss");
    (m, ss)
}

#[test]
fn step_and_impulse_match_python_control() {
    let fx = fixture();
    let cases = fx["cases"].as_array().unwrap();
    assert!(cases.len() >= 25);
    let mut worst = (0.0f64, String::new());
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let (_, ss) = model_ss(case);
        let t = v1(&case["t"]);
        let s = step(&ss, &t, false).unwrap();
        let i = impulse(&ss, &t, false).unwrap();
        for (got, key) in [(&s.y, "step"), (&i.y, "impulse")] {
            let reference = v3(&case[key]);
            for (o, row) in reference.iter().enumerate() {
                for (j, r) in row.iter().enumerate() {
                    let e = rel(&got[o][j], r);
                    if e > worst.0 {
                        worst = (e, format!("{name} {key} y{o}u{j}"));
                    }
                    assert!(e < 1e-8, "{name} {key} output {o} input {j}: relative error {e:.2e}");
                }
            }
        }
    }
    eprintln!("step/impulse: worst relative error {:.2e} ({})", worst.0, worst.1);
}

#[test]
fn transfer_function_variants_agree_with_state_space() {
    let fx = fixture();
    for case in fx["cases"].as_array().unwrap() {
        let (m, ss) = model_ss(case);
        if let Model::Tf(tf) = &m {
            let t = v1(&case["t"]);
            let a = step_tf(tf, &t).unwrap();
            let b = step(&ss, &t, false).unwrap();
            assert_eq!(a.y[0], b.y[0][0]);
            let a = impulse_tf(tf, &t).unwrap();
            let r = v3(&case["impulse"]);
            assert!(rel(&a.y[0], &r[0][0]) < 1e-8);
        }
    }
}

#[test]
fn lsim_matches_scipy_and_forced_response() {
    let fx = fixture();
    let mut n = 0;
    let mut worst = 0.0f64;
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let Some(ls) = case.get("lsim") else { continue };
        let (m, ss) = model_ss(case);
        let t = v1(&case["t"]);
        let u = v2(&ls["u"]);
        let x0 = ls.get("x0").map(v1);
        let is_tf = matches!(m, Model::Tf(_));
        let foh = if is_tf {
            let Model::Tf(tf) = &m else { unreachable!() };
            lsim_tf(tf, &u[0], &t, Hold::Foh).unwrap()
        } else {
            lsim(&ss, &u, &t, x0.as_deref(), Hold::Foh, false).unwrap()
        };
        let keys: &[&str] = if ss.ts().is_some() {
            &["y_foh"]
        } else {
            &["y_foh", "y_foh_control"]
        };
        for key in keys {
            for (o, r) in v2(&ls[*key]).iter().enumerate() {
                let e = rel(&foh.y[o], r);
                worst = worst.max(e);
                assert!(e < 1e-8, "{name} lsim {key} output {o}: {e:.2e}");
            }
        }
        if let Some(yz) = ls.get("y_zoh") {
            let zoh = lsim(&ss, &u, &t, x0.as_deref(), Hold::Zoh, true).unwrap();
            for (o, r) in v2(yz).iter().enumerate() {
                let e = rel(&zoh.y[o], r);
                worst = worst.max(e);
                assert!(e < 1e-8, "{name} lsim zoh output {o}: {e:.2e}");
            }
            assert_eq!(zoh.x.as_ref().unwrap().len(), ss.n_states());
        }
        n += 1;
    }
    assert!(n >= 20, "only {n} lsim cases");
    eprintln!("lsim: {n} cases, worst relative error {worst:.2e}");
}

#[test]
fn initial_matches_python_control() {
    let fx = fixture();
    let mut n = 0;
    for case in fx["cases"].as_array().unwrap() {
        let Some(ini) = case.get("initial") else { continue };
        let (_, ss) = model_ss(case);
        let t = v1(&case["t"]);
        let r = initial(&ss, &v1(&ini["x0"]), &t, false).unwrap();
        for (o, y) in v2(&ini["y"]).iter().enumerate() {
            let e = rel(&r.y[o], y);
            assert!(e < 1e-8, "{} initial output {o}: {e:.2e}", case["name"]);
        }
        n += 1;
    }
    assert!(n >= 8);
}

#[test]
fn automatic_horizon_is_close_to_python_control() {
    // Same modal rules as python-control's _ideal_tfinal_and_dt; the relevance test depends on eigenvector
    // normalization and balancing, so the horizon is compared within a factor 2 and must agree exactly
    // (to 1e-6) for most systems.
    let fx = fixture();
    let mut exact = 0;
    let mut total = 0;
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let (_, ss) = model_ss(case);
        let t = time_vector(&ss, None, None, ResponseKind::Step).unwrap();
        let ours = *t.last().unwrap();
        if ss.ts().is_some() {
            // python-control 0.10.1 classifies every discrete pole with Re z < 1 as an integrator (the test
            // `p.real - 1 < sqrt_eps` lacks an abs) and so always multiplies by 5; we use the continuous rules on
            // s = ln(z)/T instead and only check the 0.1 % decay of the slowest pole is covered.
            let slow = ss
                .poles()
                .unwrap()
                .iter()
                .map(|z| (z.norm().ln() / ss.ts().unwrap()).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(ours >= 1000f64.ln() / slow * 0.999, "{name}: {ours}");
            continue;
        }
        let reference = case["default_tfinal"].as_f64().unwrap();
        if (ours / reference - 1.0).abs() > 1e-6 {
            eprintln!("{name}: t_final {ours} vs python-control {reference}");
        }
        let ratio = ours / reference;
        assert!(
            (0.5..=2.0).contains(&ratio),
            "{name}: t_final {ours} vs python-control {reference}"
        );
        if (ratio - 1.0).abs() < 1e-6 {
            exact += 1;
        }
        total += 1;
        assert!(t.len() >= 20 && t.len() <= 5000);
        let (tf, h) = default_horizon(&ss, ResponseKind::Impulse).unwrap();
        assert!(tf > 0.0 && h > 0.0);
    }
    eprintln!("automatic horizon: {exact}/{total} equal to python-control's");
    assert!(
        exact * 4 >= total * 3,
        "only {exact}/{total} horizons equal python-control's"
    );
}

#[test]
fn nonuniform_grid_equals_uniform_pieces() {
    let ss = Ss::from_rows(
        &[vec![0.0, 1.0], vec![-2.0, -0.3]],
        &[vec![0.0], vec![1.0]],
        &[vec![1.0, 0.0]],
        &[vec![0.0]],
    )
    .unwrap();
    let t: Vec<f64> = (0..50).map(|k| (k as f64 * 0.1).powf(1.3)).collect();
    let u: Vec<f64> = t.iter().map(|x| (2.0 * x).sin()).collect();
    let r = lsim(&ss, std::slice::from_ref(&u), &t, None, Hold::Foh, false).unwrap();
    // Interval by interval with one-step uniform grids.
    let mut x = vec![0.0, 0.0];
    for k in 0..t.len() - 1 {
        let seg = lsim(
            &ss,
            &[vec![u[k], u[k + 1]]],
            &[t[k], t[k + 1]],
            Some(&x),
            Hold::Foh,
            true,
        )
        .unwrap();
        let xs = seg.x.unwrap();
        x = vec![xs[0][1], xs[1][1]];
        assert!((r.y[0][k + 1] - x[0]).abs() < 1e-12);
    }
}

#[test]
fn bad_inputs_are_errors() {
    let ss = Ss::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    assert!(step(&ss, &[], false).is_err());
    assert!(step(&ss, &[0.0, 0.2, 0.1], false)
        .unwrap_err()
        .to_string()
        .contains("increasing"));
    assert!(lsim(&ss, &[vec![0.0; 3]], &[0.0, 0.1], None, Hold::Zoh, false)
        .unwrap_err()
        .to_string()
        .contains("u[0]"));
    assert!(lsim(&ss, &[vec![0.0, f64::NAN]], &[0.0, 0.1], None, Hold::Zoh, false).is_err());
    assert!(initial(&ss, &[1.0, 2.0], &[0.0, 0.1], false).is_err());
    assert!(time_vector(&ss, Some(-1.0), None, ResponseKind::Step).is_err());
    let sd = Ss::discrete(ss.a().clone(), ss.b().clone(), ss.c().clone(), ss.d().clone(), 0.1).unwrap();
    assert!(step(&sd, &[0.0, 0.2, 0.4], false)
        .unwrap_err()
        .to_string()
        .contains("sample time"));
}
