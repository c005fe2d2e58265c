//! Matrix equations: Lyapunov, Stein, Sylvester, algebraic Riccati.
//!
//! Conventions (MATLAB's / python-control's):
//! - [`lyap`]: `A X + X A^T + Q = 0`
//! - [`dlyap`]: `A X A^T - X + Q = 0`
//! - [`sylvester`]: `A X + X B = C`
//! - [`care`]: `0 = A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q`; [`care_g`]: `0 = Q + A^T X + X A - X G X`
//! - [`dare`]: `0 = A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q`
//!
//! Lyapunov, Stein and Sylvester equations are solved by the Bartels-Stewart method on real Schur forms
//! (`O(n^3)`; for `n <= 4` the vectorized `n^2 x n^2` system is solved directly). The Riccati solvers use the
//! ordered real Schur form of the Hamiltonian matrix (CARE) or of the Cayley transform of the compressed
//! extended symplectic pencil (DARE), followed by Newton refinement; see [`riccati`].
//!
//! The real Schur form, with reordering, is implemented in [`schur`] because faer does not expose one.

pub mod riccati;
pub mod schur;
mod sylvester;

pub use riccati::{care, care_g, dare, RiccatiSolution};
pub use schur::{ordered_schur, real_schur, RealSchur};
pub use sylvester::sylvester;

use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use sylvester::SchurFactor;

fn check(a: &Mat, q: &Mat) -> Result<usize> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::dim(
            "A",
            "a square matrix",
            format!("{}x{}", a.nrows(), a.ncols()),
        ));
    }
    if q.nrows() != n || q.ncols() != n {
        return Err(LtiError::dim(
            "Q",
            format!("{n}x{n}"),
            format!("{}x{}", q.nrows(), q.ncols()),
        ));
    }
    for (what, m) in [("A", a), ("Q", q)] {
        for j in 0..n {
            for i in 0..n {
                if !m[(i, j)].is_finite() {
                    return Err(LtiError::NonFinite {
                        what: format!("{what}[{i}][{j}]"),
                        value: m[(i, j)],
                    });
                }
            }
        }
    }
    Ok(n)
}

/// Direct solve of the vectorized equation `K vec X = -vec Q` (tiny `n` only).
fn kron_solve(k: &Mat, q: &Mat, n: usize, reason: &str) -> Result<Mat> {
    let rhs = Mat::from_fn(n * n, 1, |r, _| -q[(r % n, r / n)]);
    let x = linalg::solve(k, &rhs).map_err(|_| LtiError::NoSolution { reason: reason.into() })?;
    Ok(Mat::from_fn(n, n, |i, j| x[(j * n + i, 0)]))
}

const LYAP_SINGULAR: &str = "Lyapunov operator is singular: A has eigenvalues with lambda_i + lambda_j = 0";
const STEIN_SINGULAR: &str = "Stein operator is singular: A has eigenvalues with lambda_i lambda_j = 1";

/// Solves the continuous Lyapunov equation `A X + X A^T + Q = 0`.
pub fn lyap(a: &Mat, q: &Mat) -> Result<Mat> {
    let n = check(a, q)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let x = if n <= 4 {
        let mut k = Mat::zeros(n * n, n * n);
        for j in 0..n {
            for i in 0..n {
                let row = j * n + i;
                for l in 0..n {
                    k[(row, j * n + l)] += a[(i, l)];
                    k[(row, l * n + i)] += a[(j, l)];
                }
            }
        }
        kron_solve(&k, q, n, LYAP_SINGULAR)?
    } else {
        let fac = SchurFactor::new(a)?;
        let (x, singular) = fac.lyap(&linalg::scale(q, -1.0));
        if singular || !linalg::all_finite(&x) {
            return Err(LtiError::NoSolution {
                reason: LYAP_SINGULAR.into(),
            });
        }
        x
    };
    Ok(linalg::symmetrize_if(&x, q))
}

/// Solves the discrete Lyapunov (Stein) equation `A X A^T - X + Q = 0`.
pub fn dlyap(a: &Mat, q: &Mat) -> Result<Mat> {
    let n = check(a, q)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let x = if n <= 4 {
        let mut k = Mat::zeros(n * n, n * n);
        for j in 0..n {
            for i in 0..n {
                let row = j * n + i;
                for l in 0..n {
                    for m in 0..n {
                        k[(row, m * n + l)] += a[(i, l)] * a[(j, m)];
                    }
                }
                k[(row, row)] -= 1.0;
            }
        }
        kron_solve(&k, q, n, STEIN_SINGULAR)?
    } else {
        let fac = SchurFactor::new(a)?;
        let (x, singular) = fac.stein(&linalg::scale(q, -1.0));
        if singular || !linalg::all_finite(&x) {
            return Err(LtiError::NoSolution {
                reason: STEIN_SINGULAR.into(),
            });
        }
        x
    };
    Ok(linalg::symmetrize_if(&x, q))
}
