//! `report::figure`: the zoom panel that makes a small captioned feature visible (figs. 4.9/4.10, 5.6).

use cefas_thesis::report::figure::{Panel, Series};

#[test]
fn a_zoomed_panel_fits_the_data_of_its_window() {
    let t: Vec<f64> = (0..=100).map(|k| k as f64).collect();
    // a step to 1 that settles at 0.97 (a 3 % steady-state error), and a reference line
    let y: Vec<f64> = t.iter().map(|x| 0.97 * (1.0 - (-x / 5.0f64).exp())).collect();
    let p = Panel::new("step", "time (s)", "y")
        .with(Series::new("y", t.clone(), y))
        .with(Series::new("reference", vec![0.0, 100.0], vec![1.0, 1.0]));
    let z = p.zoomed("second half", 50.0, 100.0);
    assert_eq!(z.x_range, Some((50.0, 100.0)));
    let (lo, hi) = z.y_range.unwrap();
    // the window's data span 0.97 * (1 - e^-10) .. 0.97 * (1 - e^-20): a range of about 4.4e-5, padded by 5 %
    let (a, b) = (0.97 * (1.0 - (-10.0f64).exp()), 0.97 * (1.0 - (-20.0f64).exp()));
    assert!(
        (lo - (a - 0.05 * (b - a))).abs() < 1e-12 && (hi - (b + 0.05 * (b - a))).abs() < 1e-12,
        "{lo} {hi}"
    );
    assert_eq!(z.series.len(), 2);
}
