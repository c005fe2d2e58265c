//! Dense linear least squares through faer's column-pivoted QR, with a conditioning figure.

use cefas_lti::Mat;
use faer::linalg::solvers::SolveLstsq;

use crate::error::{Result, SysidError};

/// Solves `min ||A x - b||_2`; returns `x` and the ratio `|r_min| / |r_max|` of the diagonal of `R` (a cheap
/// reciprocal condition estimate).
pub fn lstsq(what: &str, a: &Mat, b: &[f64]) -> Result<(Vec<f64>, f64)> {
    let (n, p) = (a.nrows(), a.ncols());
    if b.len() != n {
        return Err(SysidError::Dimension {
            what: format!("{what} right-hand side"),
            expected: n,
            found: b.len(),
        });
    }
    if n < p {
        return Err(SysidError::TooFewSamples {
            what: what.into(),
            needed: p,
            found: n,
        });
    }
    if p == 0 {
        return Ok((vec![], 1.0));
    }
    let qr = a.col_piv_qr();
    let r = qr.thin_R();
    let dmax = (0..p).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let dmin = (0..p).map(|i| r[(i, i)].abs()).fold(f64::INFINITY, f64::min);
    let rc = if dmax > 0.0 { dmin / dmax } else { 0.0 };
    if !(rc > 1e-14) {
        return Err(SysidError::numerical(
            what,
            format!("regression matrix {n}x{p} is rank deficient (R diagonal ratio {rc:.3e})"),
        ));
    }
    let rhs = Mat::from_fn(n, 1, |i, _| b[i]);
    let x = qr.solve_lstsq(&rhs);
    let out: Vec<f64> = (0..p).map(|i| x[(i, 0)]).collect();
    if out.iter().any(|v| !v.is_finite()) {
        return Err(SysidError::numerical(
            what,
            format!("non-finite solution (R diagonal ratio {rc:.3e})"),
        ));
    }
    Ok((out, rc))
}
