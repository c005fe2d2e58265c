//! Metrics against closed forms and step information against analytic second-order responses.

use cefas_control::metrics::{iae, ise, itae, metrics, step_info};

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
