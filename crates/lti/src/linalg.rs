//! A thin facade over faer for the dense linear algebra the LTI core needs.
//!
//! All matrices are `faer::Mat<f64>` ([`Mat`]). The functions here return typed errors instead of panicking and
//! hide faer's generic signatures from the rest of the workspace. Products and sums use faer's operators
//! (`&a * &b`, `&a + &b`).

use faer::linalg::solvers::{DenseSolveCore, Solve};

use crate::error::{LtiError, Result};
use crate::C64;

/// Dense real matrix.
pub type Mat = faer::Mat<f64>;

/// Matrix from rows (`rows[i][j]` is entry `(i, j)`); every row must have the same length.
pub fn from_rows(what: &str, rows: &[Vec<f64>]) -> Result<Mat> {
    let n = rows.len();
    let m = rows.first().map_or(0, |r| r.len());
    for (i, r) in rows.iter().enumerate() {
        if r.len() != m {
            return Err(LtiError::dim(
                format!("{what} row {i}"),
                format!("{m} columns"),
                format!("{} columns", r.len()),
            ));
        }
        for (j, v) in r.iter().enumerate() {
            if !v.is_finite() {
                return Err(LtiError::NonFinite {
                    what: format!("{what}[{i}][{j}]"),
                    value: *v,
                });
            }
        }
    }
    Ok(Mat::from_fn(n, m, |i, j| rows[i][j]))
}

/// Rows of a matrix (`out[i][j]` is entry `(i, j)`).
pub fn to_rows(a: &Mat) -> Vec<Vec<f64>> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)]).collect())
        .collect()
}

/// Column vector from a slice.
pub fn col_vec(v: &[f64]) -> Mat {
    Mat::from_fn(v.len(), 1, |i, _| v[i])
}

/// Row vector from a slice.
pub fn row_vec(v: &[f64]) -> Mat {
    Mat::from_fn(1, v.len(), |_, j| v[j])
}

/// The `n x n` identity.
pub fn eye(n: usize) -> Mat {
    Mat::identity(n, n)
}

/// The `r x c` zero matrix.
pub fn zeros(r: usize, c: usize) -> Mat {
    Mat::zeros(r, c)
}

/// Diagonal matrix.
pub fn diag(d: &[f64]) -> Mat {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

/// Transpose (owned).
pub fn transpose(a: &Mat) -> Mat {
    a.transpose().to_owned()
}

/// Block matrix `[[a, b], [c, d]]`; blocks of a row share their row count, blocks of a column their column count.
pub fn block2(a: &Mat, b: &Mat, c: &Mat, d: &Mat) -> Mat {
    let (r1, c1) = (a.nrows(), a.ncols());
    let r = r1 + c.nrows();
    let cc = c1 + b.ncols();
    Mat::from_fn(r, cc, |i, j| match (i < r1, j < c1) {
        (true, true) => a[(i, j)],
        (true, false) => b[(i, j - c1)],
        (false, true) => c[(i - r1, j)],
        (false, false) => d[(i - r1, j - c1)],
    })
}

/// Horizontal concatenation `[a b]` (same row count).
pub fn hcat(a: &Mat, b: &Mat) -> Mat {
    let ca = a.ncols();
    Mat::from_fn(a.nrows(), ca + b.ncols(), |i, j| {
        if j < ca {
            a[(i, j)]
        } else {
            b[(i, j - ca)]
        }
    })
}

/// Vertical concatenation `[a; b]` (same column count).
pub fn vcat(a: &Mat, b: &Mat) -> Mat {
    let ra = a.nrows();
    Mat::from_fn(ra + b.nrows(), a.ncols(), |i, j| {
        if i < ra {
            a[(i, j)]
        } else {
            b[(i - ra, j)]
        }
    })
}

/// Sub-matrix copy of rows `r0..r1` and columns `c0..c1`.
pub fn sub(a: &Mat, r0: usize, r1: usize, c0: usize, c1: usize) -> Mat {
    Mat::from_fn(r1 - r0, c1 - c0, |i, j| a[(r0 + i, c0 + j)])
}

/// Scales a matrix.
pub fn scale(a: &Mat, s: f64) -> Mat {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| s * a[(i, j)])
}

/// Largest absolute entry.
pub fn norm_max(a: &Mat) -> f64 {
    let mut m = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max(a[(i, j)].abs());
        }
    }
    m
}

/// Frobenius norm: the plain sum of squares where it neither overflows nor underflows (small matrices are
/// dominated by call overhead otherwise), faer's scaled norm where it would.
pub fn norm_fro(a: &Mat) -> f64 {
    let mut s = 0.0f64;
    for j in 0..a.ncols() {
        s += a.col_as_slice(j).iter().map(|v| v * v).sum::<f64>();
    }
    if s.is_finite() && (s > 1e-280 || s == 0.0 && a.norm_max() == 0.0) {
        s.sqrt()
    } else {
        a.norm_l2()
    }
}

/// 1-norm (largest absolute column sum).
pub fn norm1(a: &Mat) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Symmetric part `(a + a^T) / 2`.
pub fn symmetrize(a: &Mat) -> Mat {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// Whether every entry is finite.
pub fn all_finite(a: &Mat) -> bool {
    (0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite()))
}

fn check_square(what: &str, a: &Mat) -> Result<()> {
    if a.nrows() != a.ncols() {
        return Err(LtiError::dim(
            what,
            "a square matrix",
            format!("{}x{}", a.nrows(), a.ncols()),
        ));
    }
    Ok(())
}

/// Eigenvalues of a real square matrix (unordered).
pub fn eigenvalues(a: &Mat) -> Result<Vec<C64>> {
    check_square("eigenvalues", a)?;
    if a.nrows() == 0 {
        return Ok(vec![]);
    }
    if !all_finite(a) {
        return Err(LtiError::NonFinite {
            what: "matrix passed to eigenvalues".into(),
            value: f64::NAN,
        });
    }
    a.eigenvalues()
        .map_err(|e| LtiError::LinAlg(format!("eigenvalues: {e:?}")))
}

/// Eigen-decomposition `A V = V diag(w)` with complex eigenvectors (columns of `V`, unit 2-norm).
pub fn eigen(a: &Mat) -> Result<(Vec<C64>, faer::Mat<C64>)> {
    check_square("eigen", a)?;
    if a.nrows() == 0 {
        return Ok((vec![], faer::Mat::zeros(0, 0)));
    }
    let e = a.eigen().map_err(|e| LtiError::LinAlg(format!("eigen: {e:?}")))?;
    let s = e.S();
    let w: Vec<C64> = (0..a.nrows()).map(|i| s.column_vector()[i]).collect();
    Ok((w, e.U().to_owned()))
}

/// Eigenvalues of a symmetric matrix, ascending (the lower triangle is used after symmetrizing).
pub fn sym_eigenvalues(a: &Mat) -> Result<Vec<f64>> {
    check_square("sym_eigenvalues", a)?;
    if a.nrows() == 0 {
        return Ok(vec![]);
    }
    symmetrize(a)
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map_err(|e| LtiError::LinAlg(format!("symmetric eigenvalues: {e:?}")))
}

/// Symmetric eigen-decomposition `A = V diag(w) V^T`, `w` ascending.
pub fn sym_eigen(a: &Mat) -> Result<(Vec<f64>, Mat)> {
    check_square("sym_eigen", a)?;
    if a.nrows() == 0 {
        return Ok((vec![], zeros(0, 0)));
    }
    let e = symmetrize(a)
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|e| LtiError::LinAlg(format!("symmetric eigen: {e:?}")))?;
    let w = (0..a.nrows()).map(|i| e.S().column_vector()[i]).collect();
    Ok((w, e.U().to_owned()))
}

/// Generalized eigenvalues of the pencil `(A, B)` as pairs `(alpha, beta)`; `lambda = alpha / beta`,
/// infinite where `beta = 0`.
pub fn generalized_eigenvalues(a: &Mat, b: &Mat) -> Result<Vec<(C64, C64)>> {
    check_square("generalized_eigenvalues A", a)?;
    if b.nrows() != a.nrows() || b.ncols() != a.ncols() {
        return Err(LtiError::dim(
            "generalized_eigenvalues B",
            format!("{}x{}", a.nrows(), a.ncols()),
            format!("{}x{}", b.nrows(), b.ncols()),
        ));
    }
    if a.nrows() == 0 {
        return Ok(vec![]);
    }
    // faer's QZ has been seen to panic on a workspace-size assertion for some pencils; report it as an error.
    let g = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| a.generalized_eigen(b)))
        .map_err(|_| LtiError::LinAlg("generalized eigen: the QZ backend panicked".into()))?
        .map_err(|e| LtiError::LinAlg(format!("generalized eigen: {e:?}")))?;
    let sa = g.S_a();
    let sb = g.S_b();
    Ok((0..a.nrows())
        .map(|i| (sa.column_vector()[i], sb.column_vector()[i]))
        .collect())
}

/// Thin singular value decomposition `A = U diag(s) V^T`, `s` descending.
pub fn svd(a: &Mat) -> Result<(Mat, Vec<f64>, Mat)> {
    let k = a.nrows().min(a.ncols());
    if k == 0 {
        return Ok((zeros(a.nrows(), 0), vec![], zeros(a.ncols(), 0)));
    }
    let s = a.thin_svd().map_err(|e| LtiError::LinAlg(format!("svd: {e:?}")))?;
    let sv = (0..k).map(|i| s.S().column_vector()[i]).collect();
    Ok((s.U().to_owned(), sv, s.V().to_owned()))
}

/// Full singular value decomposition (square `U` and `V`).
pub fn svd_full(a: &Mat) -> Result<(Mat, Vec<f64>, Mat)> {
    let k = a.nrows().min(a.ncols());
    if k == 0 {
        return Ok((eye(a.nrows()), vec![], eye(a.ncols())));
    }
    let s = a.svd().map_err(|e| LtiError::LinAlg(format!("svd: {e:?}")))?;
    let sv = (0..k).map(|i| s.S().column_vector()[i]).collect();
    Ok((s.U().to_owned(), sv, s.V().to_owned()))
}

/// Singular values, descending.
pub fn singular_values(a: &Mat) -> Result<Vec<f64>> {
    if a.nrows().min(a.ncols()) == 0 {
        return Ok(vec![]);
    }
    a.singular_values()
        .map_err(|e| LtiError::LinAlg(format!("singular values: {e:?}")))
}

/// Default rank tolerance, as MATLAB's `rank`: `max(m, n) * eps * sigma_max`.
pub fn default_rank_tol(a: &Mat, sv: &[f64]) -> f64 {
    a.nrows().max(a.ncols()) as f64 * f64::EPSILON * sv.first().copied().unwrap_or(0.0)
}

/// Numerical rank with tolerance `tol` (`None`: [`default_rank_tol`]); returns `(rank, tol used, singular values)`.
pub fn rank(a: &Mat, tol: Option<f64>) -> Result<(usize, f64, Vec<f64>)> {
    let sv = singular_values(a)?;
    let t = tol.unwrap_or_else(|| default_rank_tol(a, &sv));
    Ok((sv.iter().filter(|&&s| s > t).count(), t, sv))
}

/// Reciprocal 2-norm condition number `sigma_min / sigma_max` of a square matrix (0 if singular).
pub fn rcond(a: &Mat) -> Result<f64> {
    let sv = singular_values(a)?;
    let max = sv.first().copied().unwrap_or(0.0);
    let min = sv.last().copied().unwrap_or(0.0);
    Ok(if max == 0.0 { 0.0 } else { min / max })
}

/// Cheap reciprocal condition estimate from an LU factorization: `1 / (||A||_1 ||A^-1||_1)`.
fn rcond_from_inverse(a: &Mat, inv: &Mat) -> f64 {
    let r = 1.0 / (norm1(a) * norm1(inv));
    if r.is_finite() {
        r
    } else {
        0.0
    }
}

/// Solves `A X = B` by LU with partial pivoting; errors if `A` is singular to working precision.
pub fn solve(a: &Mat, b: &Mat) -> Result<Mat> {
    check_square("solve A", a)?;
    if b.nrows() != a.nrows() {
        return Err(LtiError::dim("solve B rows", a.nrows(), b.nrows()));
    }
    if a.nrows() == 0 {
        return Ok(zeros(0, b.ncols()));
    }
    let lu = a.partial_piv_lu();
    let x = lu.solve(b);
    if !all_finite(&x) {
        return Err(LtiError::Singular {
            what: "matrix in solve".into(),
            rcond: 0.0,
        });
    }
    let inv_est = lu.inverse();
    let rc = rcond_from_inverse(a, &inv_est);
    if rc < f64::EPSILON {
        return Err(LtiError::Singular {
            what: "matrix in solve".into(),
            rcond: rc,
        });
    }
    Ok(x)
}

/// Solves `X A = B` (i.e. `A^T X^T = B^T`).
pub fn solve_right(a: &Mat, b: &Mat) -> Result<Mat> {
    Ok(transpose(&solve(&transpose(a), &transpose(b))?))
}

/// Inverse with its reciprocal 1-norm condition estimate; errors below `eps`.
pub fn inverse_with_rcond(a: &Mat) -> Result<(Mat, f64)> {
    check_square("inverse", a)?;
    if a.nrows() == 0 {
        return Ok((zeros(0, 0), 1.0));
    }
    let inv = a.partial_piv_lu().inverse();
    if !all_finite(&inv) {
        return Err(LtiError::Singular {
            what: "matrix to invert".into(),
            rcond: 0.0,
        });
    }
    let rc = rcond_from_inverse(a, &inv);
    if rc < f64::EPSILON {
        return Err(LtiError::Singular {
            what: "matrix to invert".into(),
            rcond: rc,
        });
    }
    Ok((inv, rc))
}

/// Inverse; errors if singular to working precision.
pub fn inverse(a: &Mat) -> Result<Mat> {
    inverse_with_rcond(a).map(|(i, _)| i)
}

/// Determinant via LU.
pub fn det(a: &Mat) -> Result<f64> {
    check_square("det", a)?;
    if a.nrows() == 0 {
        return Ok(1.0);
    }
    Ok(a.determinant())
}

/// Orthonormal basis of the column space from a thin SVD, keeping singular values above `tol` (relative to the
/// largest when `tol` is `None`, as [`rank`]).
pub fn orth(a: &Mat, tol: Option<f64>) -> Result<Mat> {
    let (u, s, _) = svd(a)?;
    let t = tol.unwrap_or_else(|| default_rank_tol(a, &s));
    let r = s.iter().filter(|&&x| x > t).count();
    Ok(sub(&u, 0, a.nrows(), 0, r))
}

/// Orthonormal basis of the null space of `a` (right singular vectors of singular values at most `tol`).
pub fn null_space(a: &Mat, tol: Option<f64>) -> Result<Mat> {
    let (_, s, v) = svd_full(a)?;
    let t = tol.unwrap_or_else(|| default_rank_tol(a, &s));
    let r = s.iter().filter(|&&x| x > t).count();
    Ok(sub(&v, 0, a.ncols(), r, a.ncols()))
}

/// Matrix trace.
pub fn trace(a: &Mat) -> f64 {
    (0..a.nrows().min(a.ncols())).map(|i| a[(i, i)]).sum()
}

/// Symmetrizes `x` when `q` is symmetric (to remove rounding asymmetry of solvers), else returns a copy.
pub fn symmetrize_if(x: &Mat, q: &Mat) -> Mat {
    let n = q.nrows();
    let sym = (0..n).all(|i| (0..n).all(|j| q[(i, j)] == q[(j, i)]));
    if sym && x.nrows() == x.ncols() {
        symmetrize(x)
    } else {
        x.clone()
    }
}
