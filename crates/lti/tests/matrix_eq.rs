//! Lyapunov equations.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::{dlyap, lyap};

#[test]
fn lyapunov_residuals_vanish() {
    let a = Mat::from_fn(3, 3, |i, j| {
        [[-1.0, 2.0, 0.0], [0.0, -3.0, 1.0], [0.5, 0.0, -2.0]][i][j]
    });
    let q = linalg::eye(3);
    let x = lyap(&a, &q).unwrap();
    let r = &(&(&a * &x) + &(&x * &linalg::transpose(&a))) + &q;
    assert!(linalg::norm_max(&r) < 1e-12);
    let ad = linalg::scale(&a, 0.2);
    let x = dlyap(&ad, &q).unwrap();
    let r = &(&(&(&ad * &x) * &linalg::transpose(&ad)) - &x) + &q;
    assert!(linalg::norm_max(&r) < 1e-12);
}
