//! Gramians, Hankel singular values, balanced realization and balanced truncation.
//!
//! For a stable model the controllability and observability Gramians solve
//!
//! ```text
//!     continuous:  A W_c + W_c A^T + B B^T = 0,        A^T W_o + W_o A + C^T C = 0
//!     discrete:    A W_c A^T - W_c + B B^T = 0,        A^T W_o A - W_o + C^T C = 0
//! ```
//!
//! ([`crate::matrix_eq::lyap`] / [`crate::matrix_eq::dlyap`]). The Hankel singular values are
//! `sigma_i = sqrt(lambda_i(W_c W_o))`, computed stably as the singular values of `L_o^T L_c` where
//! `W_c = L_c L_c^T`, `W_o = L_o L_o^T` are eigen-factorizations (`L = V diag(sqrt(max(w, 0)))`, robust where a
//! Gramian is only semidefinite, unlike Cholesky).
//!
//! **Balanced realization** (square-root method: A. J. Laub, M. T. Heath, C. C. Paige, R. C. Ward,
//! "Computation of system balancing transformations", IEEE TAC 32, 1987; M. S. Tombs and I. Postlethwaite,
//! "Truncated balanced realization of a stable non-minimal state-space system", Int. J. Control 46, 1987):
//! with `L_o^T L_c = U S V^T`, `T = L_c V S^{-1/2}` and `T^{-1} = S^{-1/2} U^T L_o^T` give
//! `(T^-1 A T, T^-1 B, C T, D)` whose Gramians both equal `S`.
//!
//! **Balanced truncation** keeps the first `r` balanced states (Moore 1981); for continuous and discrete models
//! the reduced model is stable and `||G - G_r||_inf <= 2 sum_{i > r} sigma_i` (Enns 1984; Glover 1984;
//! Al-Saggaf and Franklin 1987 for discrete time).

use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::matrix_eq;
use crate::Ss;

/// Which Gramian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramKind {
    /// `W_c`, from `(A, B)`.
    Controllability,
    /// `W_o`, from `(A, C)`.
    Observability,
}

fn require_stable(sys: &Ss, what: &str) -> Result<()> {
    if sys.is_stable()? {
        return Ok(());
    }
    let tol = sys.stability_tolerance();
    let bad: Vec<_> = sys
        .poles()?
        .into_iter()
        .filter(|p| !sys.domain().is_stable_pole_tol(*p, tol))
        .collect();
    if let Some(p) = bad.first() {
        return Err(LtiError::invalid(
            "sys",
            format!(
                "{what} needs a stable model; it has {} pole(s) outside the stability region (margin {tol:.1e}), e.g. {p}",
                bad.len()
            ),
        ));
    }
    Ok(())
}

/// A Gramian of a stable model (error for an unstable one, naming a pole).
pub fn gram(sys: &Ss, kind: GramKind) -> Result<Mat> {
    require_stable(sys, "a Gramian")?;
    let (a, q) = match kind {
        GramKind::Controllability => (sys.a().clone(), sys.b() * &linalg::transpose(sys.b())),
        GramKind::Observability => (linalg::transpose(sys.a()), &linalg::transpose(sys.c()) * sys.c()),
    };
    let x = if sys.domain().is_continuous() {
        matrix_eq::lyap(&a, &q)?
    } else {
        matrix_eq::dlyap(&a, &q)?
    };
    Ok(linalg::symmetrize(&x))
}

/// Eigen-factor `L` with `W = L L^T` of a symmetric positive semidefinite matrix.
fn psd_factor(w: &Mat) -> Result<Mat> {
    let (vals, v) = linalg::sym_eigen(w)?;
    let n = w.nrows();
    Ok(Mat::from_fn(n, n, |i, j| v[(i, j)] * vals[j].max(0.0).sqrt()))
}

struct Factors {
    hsv: Vec<f64>,
    lc: Mat,
    lo: Mat,
    u: Mat,
    v: Mat,
}

fn factors(sys: &Ss) -> Result<Factors> {
    let wc = gram(sys, GramKind::Controllability)?;
    let wo = gram(sys, GramKind::Observability)?;
    let lc = psd_factor(&wc)?;
    let lo = psd_factor(&wo)?;
    let (u, hsv, v) = linalg::svd(&(&linalg::transpose(&lo) * &lc))?;
    Ok(Factors { hsv, lc, lo, u, v })
}

/// Hankel singular values of a stable model, descending.
pub fn hsvd(sys: &Ss) -> Result<Vec<f64>> {
    if sys.n_states() == 0 {
        return Ok(vec![]);
    }
    Ok(factors(sys)?.hsv)
}

/// A balanced realization with its transformation.
#[derive(Debug, Clone)]
pub struct BalancedRealization {
    /// The balanced model (both Gramians equal `diag(hsv)`).
    pub sys: Ss,
    /// Hankel singular values of the original model, descending (all of them, also the ones dropped).
    pub hsv: Vec<f64>,
    /// `T` (`n x r`): original state `x = T z`.
    pub t: Mat,
    /// `T^{-1}` (`r x n`): `z = T^{-1} x`.
    pub tinv: Mat,
}

/// Balanced truncation of order `r` from the square-root factors.
fn truncate(sys: &Ss, f: &Factors, r: usize) -> Result<BalancedRealization> {
    let n = sys.n_states();
    let mut sis = Vec::with_capacity(r);
    for i in 0..r {
        if f.hsv[i] <= 0.0 {
            return Err(LtiError::invalid(
                "order",
                format!("Hankel singular value {} of the requested order {r} is zero", i + 1),
            ));
        }
        sis.push(1.0 / f.hsv[i].sqrt());
    }
    let vr = linalg::sub(&f.v, 0, n, 0, r);
    let ur = linalg::sub(&f.u, 0, n, 0, r);
    let t = Mat::from_fn(n, r, |i, j| (&f.lc * &vr)[(i, j)] * sis[j]);
    let uo = &linalg::transpose(&ur) * &linalg::transpose(&f.lo);
    let tinv = Mat::from_fn(r, n, |i, j| uo[(i, j)] * sis[i]);
    let a = &(&tinv * sys.a()) * &t;
    let b = &tinv * sys.b();
    let c = sys.c() * &t;
    let red = Ss::with_domain(a, b, c, sys.d().clone(), sys.domain())?;
    Ok(BalancedRealization {
        sys: red,
        hsv: f.hsv.clone(),
        t,
        tinv,
    })
}

/// Balanced realization of a stable model (square-root method). States whose Hankel singular value is
/// negligible (`sigma_i <= n * 1e3 * eps * sigma_1`: uncontrollable or unobservable states, for which
/// balancing is undefined) are removed, so the result has as many states as the model's numerical McMillan
/// degree.
pub fn balreal(sys: &Ss) -> Result<BalancedRealization> {
    let n = sys.n_states();
    if n == 0 {
        return Ok(BalancedRealization {
            sys: sys.clone(),
            hsv: vec![],
            t: Mat::zeros(0, 0),
            tinv: Mat::zeros(0, 0),
        });
    }
    let f = factors(sys)?;
    let thr = n as f64 * 1e3 * f64::EPSILON * f.hsv[0];
    let r = f.hsv.iter().filter(|&&s| s > thr).count();
    truncate(sys, &f, r)
}

/// The result of [`balred`].
#[derive(Debug, Clone)]
pub struct BalredResult {
    /// The reduced model of the requested order.
    pub sys: Ss,
    /// Hankel singular values of the full model, descending.
    pub hsv: Vec<f64>,
    /// The a-priori bound `2 sum_{i > r} sigma_i` on `||G - G_r||_inf`.
    pub error_bound: f64,
}

/// Balanced truncation to `order` states (stable models; `order <= n`, and the kept Hankel singular values
/// must be nonzero).
pub fn balred(sys: &Ss, order: usize) -> Result<BalredResult> {
    let n = sys.n_states();
    if order > n {
        return Err(LtiError::invalid(
            "order",
            format!("reduced order {order} exceeds the model order {n}"),
        ));
    }
    if n == 0 {
        return Ok(BalredResult {
            sys: sys.clone(),
            hsv: vec![],
            error_bound: 0.0,
        });
    }
    let f = factors(sys)?;
    let error_bound = 2.0 * f.hsv[order..].iter().sum::<f64>();
    let br = truncate(sys, &f, order)?;
    Ok(BalredResult {
        sys: br.sys,
        hsv: f.hsv,
        error_bound,
    })
}
