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

/// A simulation-error least-squares problem for [`levenberg_marquardt`]: parameters `theta`, a simulated output
/// `yhat(theta)` of `n_samples` values, the measured output, and a projection onto the admissible set (stable
/// denominators, fixed entries).
pub(crate) trait SimulationErrorProblem {
    /// Number of output samples (all experiments and channels stacked).
    fn n_samples(&self) -> usize;
    /// The measured output, stacked as [`SimulationErrorProblem::simulate`] stacks the simulated one.
    fn measured(&self) -> Vec<f64>;
    /// Projects `theta` onto the admissible set in place.
    fn constrain(&self, theta: &mut [f64]);
    /// Simulates `theta` into `out`; `None` when the model cannot be simulated (non-finite, unstable filter).
    fn simulate(&self, theta: &[f64], out: &mut [f64]) -> Option<()>;
    /// The cost `sum (y - yhat)^2` (infinite when `simulate` fails), with `yhat` left in `out`.
    fn cost(&self, theta: &[f64], out: &mut [f64]) -> f64;
}

/// Forward-difference Jacobian of the simulated output, `J_ki = (yhat_k(theta + h_i e_i) - yhat_k(theta)) / h_i`,
/// `h_i = 1e-7 max(|theta_i|, 1e-3)`.
pub(crate) fn forward_difference_jacobian<P: SimulationErrorProblem + ?Sized>(
    p: &P,
    theta: &[f64],
    yhat: &[f64],
) -> Option<Mat> {
    let n_s = p.n_samples();
    let mut j = Mat::zeros(n_s, theta.len());
    let mut buf = vec![0.0; n_s];
    let mut th = theta.to_vec();
    for i in 0..theta.len() {
        let h = 1e-7 * theta[i].abs().max(1e-3);
        th[i] = theta[i] + h;
        p.simulate(&th, &mut buf)?;
        th[i] = theta[i];
        for k in 0..n_s {
            j[(k, i)] = (buf[k] - yhat[k]) / h;
        }
    }
    Some(j)
}

/// What [`levenberg_marquardt`] returns: the parameters, the cost, the iterations and whether it converged.
pub(crate) struct LmOutcome {
    pub theta: Vec<f64>,
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
}

/// The workspace's one Levenberg-Marquardt loop on a simulation error (Marquardt 1963; the scaling of
/// [`marquardt_scaling`], the step of [`lm_step`]): `lambda` starts at 1e-3, is divided by 0.3 after a step
/// that lowers the cost and multiplied by 10 after one that does not. It stops, converged, when the relative
/// decrease falls below `tolerance`, the step below 1e-10 of `|theta|`, the cost below `1e-28 n` (an exact fit),
/// or no descent direction is left (`lambda > 1e12`); not converged after `max_iterations` or when the
/// Jacobian cannot be formed. `tfest` and the multi-input `tfest` both run it.
pub(crate) fn levenberg_marquardt<P: SimulationErrorProblem + ?Sized>(
    p: &P,
    what: &str,
    theta0: &[f64],
    max_iterations: usize,
    tolerance: f64,
) -> LmOutcome {
    let n_s = p.n_samples();
    let y = p.measured();
    let mut theta = theta0.to_vec();
    p.constrain(&mut theta);
    let mut yhat = vec![0.0; n_s];
    let mut cost = p.cost(&theta, &mut yhat);
    if !cost.is_finite() {
        return LmOutcome {
            theta,
            cost,
            iterations: 0,
            converged: false,
        };
    }
    let (mut lambda, mut it, mut converged) = (1e-3_f64, 0, false);
    let mut buf = vec![0.0; n_s];
    'outer: while it < max_iterations {
        it += 1;
        let Some(jac) = forward_difference_jacobian(p, &theta, &yhat) else {
            break;
        };
        let d = marquardt_scaling(&jac);
        let r: Vec<f64> = (0..n_s).map(|k| y[k] - yhat[k]).collect();
        loop {
            let Ok(step) = lm_step(what, &jac, &r, &d, lambda) else {
                lambda *= 10.0;
                if lambda > 1e12 {
                    break 'outer;
                }
                continue;
            };
            let mut cand: Vec<f64> = theta.iter().zip(&step).map(|(a, b)| a + b).collect();
            p.constrain(&mut cand);
            let c = p.cost(&cand, &mut buf);
            if c < cost {
                let rel = (cost - c) / cost.max(1e-300);
                let step_rel = step.iter().map(|s| s * s).sum::<f64>().sqrt()
                    / theta.iter().map(|s| s * s).sum::<f64>().sqrt().max(1e-12);
                theta = cand;
                cost = c;
                std::mem::swap(&mut yhat, &mut buf);
                lambda = (lambda * 0.3).max(1e-12);
                if rel < tolerance || step_rel < 1e-10 || cost < 1e-28 * n_s as f64 {
                    converged = true;
                    break 'outer;
                }
                break;
            }
            lambda *= 10.0;
            if lambda > 1e12 {
                converged = true; // no descent direction left: a (local) minimum
                break 'outer;
            }
        }
    }
    LmOutcome {
        theta,
        cost,
        iterations: it,
        converged,
    }
}
