//! Matrix exponential and zoh discretization.

use cefas_lti::discretize::{c2d_zoh, expm};
use cefas_lti::linalg::{self, Mat};
use cefas_lti::Ss;

#[test]
fn expm_of_rotation_and_diagonal() {
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-1.0, 0.0]][i][j]);
    let e = expm(&a).unwrap();
    assert!((e[(0, 0)] - 1f64.cos()).abs() < 1e-14);
    assert!((e[(0, 1)] - 1f64.sin()).abs() < 1e-14);
    let d = linalg::diag(&[-50.0, 3.0]);
    let e = expm(&d).unwrap();
    assert!((e[(0, 0)] / (-50f64).exp() - 1.0).abs() < 1e-12);
    assert!((e[(1, 1)] / 3f64.exp() - 1.0).abs() < 1e-13);
}

#[test]
fn zoh_of_first_order_lag() {
    let sys = Ss::from_rows(&[vec![-2.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    let d = c2d_zoh(&sys, 0.1).unwrap();
    assert!((d.a()[(0, 0)] - (-0.2f64).exp()).abs() < 1e-15);
    assert!((d.b()[(0, 0)] - (1.0 - (-0.2f64).exp()) / 2.0).abs() < 1e-15);
}
