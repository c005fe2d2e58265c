//! LQG regulator and tracking LQG: the thesis check of script B.2 on -tf051 and tf71 (golden gains from
//! python-control, tools/gen_lq.py), steady-state error of the regulator and its removal by integral action.

use cefas_control::kalman::EstimatorForm;
use cefas_control::lqg::{close_loop, dc_gain, lqg, lqg_tracking, step_response};
use cefas_lti::convert::tf2ss;
use cefas_lti::discretize::c2d_zoh;
use cefas_lti::linalg::{self, Mat};
use cefas_lti::Tf;
use serde_json::Value;

use cefas_testkit::fixture_mat as mat;

use cefas_testkit::rel_fro as rel;

fn thesis_plants() -> Vec<(&'static str, cefas_lti::Ss)> {
    let tf051 = Tf::new(&[-7670.0, 1187.0], &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6]).unwrap();
    let tf71 = Tf::new(&[1625.0, -1295.0], &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]).unwrap();
    vec![("tf051", tf2ss(&tf051).unwrap()), ("tf71", tf2ss(&tf71).unwrap())]
}

fn b2_weights(n: usize) -> (Mat, Mat, Mat, Mat) {
    let mut q = linalg::eye(n);
    q[(3, 3)] = 50.0;
    q[(4, 4)] = 100.0;
    (q, linalg::diag(&[50.0]), linalg::eye(n), linalg::diag(&[0.01]))
}

#[test]
fn thesis_lqg_stabilizes_and_leaves_steady_state_error() {
    let p = format!("{}/tests/data/lq_fixtures.json", env!("CARGO_MANIFEST_DIR"));
    let f: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    for (name, plant) in thesis_plants() {
        let gold = &f["thesis"][name];
        // same realization as python-control's
        assert!(rel(plant.a(), &mat(&gold["a"])) < 1e-15, "{name}: A differs");
        assert!(rel(plant.c(), &mat(&gold["c"])) < 1e-15, "{name}: C differs");
        let n = plant.n_states();
        let (q, r, vd, vn) = b2_weights(n);
        let d = lqg(&plant, &q, &r, None, &vd, &vn, EstimatorForm::Predictor).unwrap();
        let ek = rel(&d.regulator.k, &mat(&gold["k"]));
        let el = rel(&d.filter.l, &mat(&gold["l"]));
        // python-control's lqe on -tf051 misses its Riccati equation by a relative residual of about 3e-7 (see
        // kalman.rs), so L is compared to 1e-6 there
        let ltol = if name == "tf051" { 1e-6 } else { 1e-8 };
        assert!(ek < 1e-8 && el < ltol, "{name}: K rel {ek:.3e}, L rel {el:.3e}");
        let cl = d.closed_loop().unwrap();
        let poles = cl.poles().unwrap();
        let worst = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        assert!(worst < 0.0, "{name}: closed loop unstable ({worst})");
        // separation principle: closed-loop poles = eig(A - B K) and eig(A - L C)
        let mut sep: Vec<f64> = d.regulator.poles.iter().chain(&d.filter.poles).map(|p| p.re).collect();
        let mut got: Vec<f64> = poles.iter().map(|p| p.re).collect();
        sep.sort_by(|a, b| a.partial_cmp(b).unwrap());
        got.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (x, y) in got.iter().zip(&sep) {
            // eigenvalues of the 2n x 2n closed loop are ill-conditioned here (||L|| ~ 1e4): a loose check
            assert!((x - y).abs() < 5e-3 * (1.0 + y.abs()), "{name}: {x} vs {y}");
        }
        // steady-state error: DC gain of r -> y differs from 1 (python-control: gold value)
        let dc = dc_gain(&cl).unwrap()[(0, 0)];
        let dc_gold = gold["closed_loop_dc_gain"].as_f64().unwrap();
        assert!((dc - dc_gold).abs() < 1e-8, "{name}: dc {dc} vs {dc_gold}");
        assert!((1.0 - dc).abs() > 1e-2, "{name}: no steady-state error? dc = {dc}");
        // the simulated step settles at that value
        let slowest = worst.abs();
        let t_end = 40.0 / slowest;
        let (_, y) = step_response(&cl, t_end, 0.05).unwrap();
        let y_end = y.last().unwrap()[0];
        assert!((y_end - dc).abs() < 1e-6, "{name}: y(T) {y_end} vs dc {dc}");
        println!(
            "{name}: LQG closed-loop step settles at {y_end:.6} (steady-state error {:.4})",
            1.0 - y_end
        );
    }
}

#[test]
fn tracking_lqg_removes_steady_state_error() {
    for (name, plant) in thesis_plants() {
        let n = plant.n_states();
        let (q, r, vd, vn) = b2_weights(n);
        let mut qa = Mat::zeros(n + 1, n + 1);
        for i in 0..n {
            qa[(i, i)] = q[(i, i)];
        }
        qa[(n, n)] = 1.0;
        let t = lqg_tracking(&plant, &qa, &r, None, &vd, &vn).unwrap();
        let cl = t.closed_loop().unwrap();
        // one input r
        assert_eq!(cl.n_inputs(), 1);
        let poles = cl.poles().unwrap();
        let worst = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        assert!(worst < 0.0, "{name}: tracking loop unstable ({worst})");
        let dc = dc_gain(&cl).unwrap()[(0, 0)];
        assert!((dc - 1.0).abs() < 1e-9, "{name}: dc {dc}");
        let t_end = 40.0 / worst.abs();
        let (_, y) = step_response(&cl, t_end, 0.05).unwrap();
        let err = (1.0 - y.last().unwrap()[0]).abs();
        println!("{name}: tracking LQG step error at t = {t_end:.0} s: {err:.2e}");
        assert!(err < 1e-6, "{name}: error {err:.3e}");
    }
}

#[test]
fn discrete_lqg_current_form_and_tracking() {
    let (_, plant) = thesis_plants().remove(1);
    let sd = c2d_zoh(&plant, 0.1).unwrap();
    let n = sd.n_states();
    let (q, r, vd, vn) = b2_weights(n);
    for form in [EstimatorForm::Predictor, EstimatorForm::Current] {
        let d = lqg(&sd, &q, &r, None, &vd, &vn, form).unwrap();
        let cl = d.closed_loop().unwrap();
        let rho = cl.poles().unwrap().iter().map(|p| p.norm()).fold(0.0, f64::max);
        assert!(rho < 1.0, "{form:?}: spectral radius {rho}");
    }
    let mut qa = Mat::zeros(n + 1, n + 1);
    for i in 0..n {
        qa[(i, i)] = q[(i, i)];
    }
    qa[(n, n)] = 1.0;
    let t = lqg_tracking(&sd, &qa, &r, None, &vd, &vn).unwrap();
    let cl = close_loop(&t.plant, &t.controller).unwrap();
    let dc = dc_gain(&cl).unwrap()[(0, 0)];
    assert!((dc - 1.0).abs() < 1e-9, "{dc}");
}
