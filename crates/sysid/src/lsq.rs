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

/// Marquardt's column scaling of a Jacobian: the Euclidean norm of each column, floored at 1e-12.
pub fn marquardt_scaling(jac: &Mat) -> Vec<f64> {
    let (n_s, p) = (jac.nrows(), jac.ncols());
    (0..p)
        .map(|i| (0..n_s).map(|k| jac[(k, i)].powi(2)).sum::<f64>().sqrt().max(1e-12))
        .collect()
}

/// The one Levenberg-Marquardt step of the crate: `s = argmin ||J s - r||² + λ ||D s||²` with `D = diag(d)`
/// (Marquardt 1963; Nocedal & Wright, *Numerical Optimization*, sec. 10.3), solved as the least-squares
/// problem `[J; sqrt(λ) D] s = [r; 0]` by [`lstsq`] (no normal equations).
pub fn lm_step(what: &str, jac: &Mat, r: &[f64], d: &[f64], lambda: f64) -> Result<Vec<f64>> {
    let (n_s, p) = (jac.nrows(), jac.ncols());
    let sl = lambda.sqrt();
    let aug = Mat::from_fn(n_s + p, p, |i, c| {
        if i < n_s {
            jac[(i, c)]
        } else if i - n_s == c {
            sl * d[c]
        } else {
            0.0
        }
    });
    let mut rhs = r.to_vec();
    rhs.extend(std::iter::repeat_n(0.0, p));
    Ok(lstsq(what, &aug, &rhs)?.0)
}
