//! Metrics against closed forms and step information against analytic second-order responses.

use cefas_control::metrics::{error_integrals as metrics, iae, ise, itae, tracking_metrics};
use cefas_control::SimResult;
use cefas_lti::response::stepinfo::{stepinfo_data, StepInfo, StepInfoOptions};

/// The one step-info of the workspace (the LTI core's) on samples from `y0` towards `y_final`.
fn step_info(t: &[f64], y: &[f64], y0: f64, y_final: f64) -> cefas_lti::Result<StepInfo> {
    stepinfo_data(t, y, y_final, y0, &StepInfoOptions::default())
}

fn grid(n: usize, tf: f64) -> Vec<f64> {
    (0..n).map(|k| tf * k as f64 / (n - 1) as f64).collect()
}

#[test]
fn integral_criteria_of_an_exponential() {
    let t = grid(200001, 40.0);
    let e: Vec<f64> = t.iter().map(|t| (-t).exp()).collect();
    assert!((iae(&t, &e).unwrap() - 1.0).abs() < 1e-6);
    assert!((ise(&t, &e).unwrap() - 0.5).abs() < 1e-6);
    assert!((itae(&t, &e).unwrap() - 1.0).abs() < 1e-6);
    let r = vec![1.0; t.len()];
    let y: Vec<f64> = e.iter().map(|e| 1.0 - e).collect();
    let u: Vec<f64> = t.iter().map(|t| 2.0 * (-t).exp()).collect();
    let m = metrics(&t, &r, &y, &u).unwrap();
    assert!((m.iae - 1.0).abs() < 1e-6);
    assert!((m.effort_sq - 2.0).abs() < 1e-5); // ∫ 4 e^{-2t}
    assert!((m.effort_abs - 2.0).abs() < 1e-5);
    assert!((m.total_variation - 2.0).abs() < 1e-6);
    assert!(iae(&t, &e[1..]).is_err());
}

#[test]
fn step_info_of_an_underdamped_second_order_system() {
    // y = 1 - e^{-z w t} (cos(wd t) + z/sqrt(1-z^2) sin(wd t)), w = 1
    let (z, w) = (0.3f64, 1.0f64);
    let wd = w * (1.0 - z * z).sqrt();
    let t = grid(400001, 60.0);
    let y: Vec<f64> = t
        .iter()
        .map(|&t| 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin()))
        .collect();
    let si = step_info(&t, &y, 0.0, 1.0).unwrap();
    let os = 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
    assert!((si.overshoot - os).abs() < 1e-3, "{} vs {os}", si.overshoot);
    assert!((si.peak_time - std::f64::consts::PI / wd).abs() < 1e-3);
    // 10-90 % rise and 2 % settling: bisection on the closed form
    let f = |t: f64| 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
    let cross = |level: f64| {
        let (mut a, mut b) = (0.0, std::f64::consts::PI / wd);
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if f(m) < level {
                a = m
            } else {
                b = m
            }
        }
        0.5 * (a + b)
    };
    assert!(
        (si.rise_time - (cross(0.9) - cross(0.1))).abs() < 1e-4,
        "{}",
        si.rise_time
    );
    // settling: last time |y - 1| = 0.02, found by scanning the closed form finely backwards
    let mut ts = 0.0;
    let mut tt = 60.0;
    while tt > 0.0 {
        if (f(tt) - 1.0).abs() > 0.02 {
            ts = tt;
            break;
        }
        tt -= 1e-5;
    }
    assert!((si.settling_time - ts).abs() < 1e-3, "{} vs {ts}", si.settling_time);
    assert_eq!(si.undershoot, 0.0);
}

#[test]
fn step_info_of_an_unsettled_response_is_nan() {
    let t = grid(101, 10.0);
    let y: Vec<f64> = t.iter().map(|t| t / 10.0 * 0.5).collect();
    let si = step_info(&t, &y, 0.0, 1.0).unwrap();
    assert!(si.settling_time.is_nan() && si.rise_time.is_nan());
}

/// The tracking figures of `cefas evaluate`, the RL evaluation and the report, on a hand-made run (moved here
/// from `cefas-rl`'s evaluation tests when the figures moved into the one closed loop: the IAE is now the
/// trapezoidal one of [`iae`] (was the rectangle sum 6.5) and the settling time the LTI core's `stepinfo`,
/// located between samples (was the first sample inside the band, 4.0)).
#[test]
fn tracking_metrics_of_a_known_run() {
    // 0, 5, 11, 10.5, 10, 10, ... at r = 10, Ts = 1, horizon 20
    let mut y = vec![0.0, 5.0, 11.0, 10.5];
    y.extend(std::iter::repeat_n(10.0, 17));
    let n = y.len();
    let run = SimResult {
        t: (0..n).map(|k| k as f64).collect(),
        r: vec![vec![10.0; n]],
        y: vec![y.clone()],
        y_meas: vec![y],
        u_cmd: vec![vec![0.0; n]],
        u: vec![vec![0.0; n]],
        saturated: vec![false; n],
        x: vec![],
        terminated: false,
        horizon: 20,
    };
    let m = tracking_metrics(&run, 0).unwrap();
    // trapezoid: (10 + 5)/2 + (5 + 1)/2 + (1 + 0.5)/2 + (0.5 + 0)/2
    assert!((m.iae - 11.5).abs() < 1e-12, "{}", m.iae);
    assert!((m.overshoot_pct - 10.0).abs() < 1e-9, "{}", m.overshoot_pct);
    // |e| falls from 0.5 at t = 3 to 0 at t = 4 and crosses the 2 % band (0.2) at t = 3.6
    assert!((m.settling_time.unwrap() - 3.6).abs() < 1e-9, "{:?}", m.settling_time);
    assert_eq!(m.steady_state_error, 0.0);
    let mut t2 = run.clone();
    t2.terminated = true;
    let m2 = tracking_metrics(&t2, 0).unwrap();
    assert!(m2.terminated && m2.settling_time.is_none() && m2.steady_state_error_pct.is_infinite());
    let s = cefas_control::metrics::summarize(&[m, m2]);
    assert_eq!((s.n, s.terminations, s.settled), (2, 1, 1));
}
