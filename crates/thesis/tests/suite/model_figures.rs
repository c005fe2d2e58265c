//! The report's frequency and root-locus data (`report::model_figures`): the Nyquist curve of tf051 reaches its
//! true peak and the root-locus window holds every pole and zero (issue "The thesis as it was run", figures).

use cefas_lti::C64;
use cefas_plant::catalog;
use cefas_thesis::report::model_figures::{nyquist_data, nyquist_grid, rlocus_data};

/// `|G(jw)|` by Horner's rule on the polynomials (independent of the library's frequency response).
fn mag(num: &[f64], den: &[f64], w: f64) -> f64 {
    let s = C64::new(0.0, w);
    let horner = |p: &[f64]| p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * s + c);
    (horner(num) / horner(den)).norm()
}

/// The true peak of `|G(jw)|`: a dense log grid, then golden-section refinement around its best point.
fn true_peak(num: &[f64], den: &[f64]) -> f64 {
    let n = 400_000;
    let (lo, hi) = (-6.0f64, 4.0f64);
    let w = |k: usize| 10f64.powf(lo + (hi - lo) * k as f64 / n as f64);
    let k_best = (0..=n)
        .max_by(|a, b| mag(num, den, w(*a)).total_cmp(&mag(num, den, w(*b))))
        .unwrap();
    let (mut a, mut b) = (w(k_best.saturating_sub(1)), w((k_best + 1).min(n)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if mag(num, den, c) > mag(num, den, d) {
            b = d;
        } else {
            a = c;
        }
    }
    mag(num, den, 0.5 * (a + b))
}

#[test]
fn nyquist_data_of_tf051_reach_the_true_peak() {
    let tf = catalog::get("tf051").unwrap().tf_pa().unwrap();
    let peak = true_peak(tf.num(), tf.den());
    // the report's default (4000 points) and --quick (2000) grids
    for max_points in [4000, 2000] {
        let w = nyquist_grid(&tf, max_points).unwrap();
        assert!(w.len() <= max_points + 1, "{} points", w.len());
        let (re, im) = nyquist_data(&tf, &w).unwrap();
        let drawn = re.iter().zip(&im).map(|(x, y)| x.hypot(*y)).fold(0.0f64, f64::max);
        assert!(
            (drawn - peak).abs() <= 0.05 * peak,
            "max_points {max_points}: drawn peak {drawn:.4e} vs true {peak:.4e}"
        );
        // and out to the origin: the last point is far below the peak
        let last = re.last().unwrap().hypot(*im.last().unwrap());
        assert!(last < 1e-2 * peak, "curve ends at |L| = {last:.3e} (peak {peak:.3e})");
    }
}

#[test]
fn root_locus_windows_hold_every_pole_and_zero() {
    for name in catalog::names() {
        let tf = catalog::get(name).unwrap().tf_pa().unwrap();
        let rl = rlocus_data(&tf).unwrap();
        let ((x0, x1), (y0, y1)) = rl.view;
        for (x, y) in rl.poles.iter().chain(&rl.zeros) {
            assert!(
                *x >= x0 && *x <= x1 && *y >= y0 && *y <= y1,
                "{name}: ({x}, {y}) outside the window {:?}",
                rl.view
            );
        }
    }
}
