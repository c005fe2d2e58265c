//! Matrix equations: Lyapunov, Sylvester, algebraic Riccati.
//!
//! Conventions (MATLAB's):
//! - [`lyap`]: `A X + X A^T + Q = 0`
//! - [`dlyap`]: `A X A^T - X + Q = 0`
//!
//! The present solvers vectorize the equation (`(I ⊗ A + A ⊗ I) vec X = -vec Q`) and solve the dense
//! `n^2 x n^2` system by LU: exact for small `n` (the models of the thesis have at most 7 states) but
//! `O(n^6)`. Riccati solvers and a Bartels-Stewart Lyapunov solver for large `n` are tracked in the Riccati issue.

use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};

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
    Ok(n)
}

/// Solves the continuous Lyapunov equation `A X + X A^T + Q = 0`.
pub fn lyap(a: &Mat, q: &Mat) -> Result<Mat> {
    let n = check(a, q)?;
    let mut k = Mat::zeros(n * n, n * n);
    // vec(A X) = (I ⊗ A) vec X ; vec(X A^T) = (A ⊗ I) vec X, column-major vec.
    for j in 0..n {
        for i in 0..n {
            let row = j * n + i;
            for l in 0..n {
                k[(row, j * n + l)] += a[(i, l)];
                k[(row, l * n + i)] += a[(j, l)];
            }
        }
    }
    let rhs = Mat::from_fn(n * n, 1, |r, _| -q[(r % n, r / n)]);
    let x = linalg::solve(&k, &rhs).map_err(|_| LtiError::NoSolution {
        reason: "Lyapunov operator is singular: A has eigenvalues lambda_i + lambda_j = 0".into(),
    })?;
    Ok(linalg::symmetrize_if(&Mat::from_fn(n, n, |i, j| x[(j * n + i, 0)]), q))
}

/// Solves the discrete Lyapunov (Stein) equation `A X A^T - X + Q = 0`.
pub fn dlyap(a: &Mat, q: &Mat) -> Result<Mat> {
    let n = check(a, q)?;
    let mut k = Mat::zeros(n * n, n * n);
    // vec(A X A^T) = (A ⊗ A) vec X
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
    let rhs = Mat::from_fn(n * n, 1, |r, _| -q[(r % n, r / n)]);
    let x = linalg::solve(&k, &rhs).map_err(|_| LtiError::NoSolution {
        reason: "Stein operator is singular: A has eigenvalues with lambda_i lambda_j = 1".into(),
    })?;
    Ok(linalg::symmetrize_if(&Mat::from_fn(n, n, |i, j| x[(j * n + i, 0)]), q))
}
