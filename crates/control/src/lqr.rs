//! Linear-quadratic regulators: [`lqr`], [`dlqr`], [`lqrd`] and the integral-action design [`lqi`].
//!
//! Conventions follow MATLAB and python-control: the cost is `∫ x^T Q x + u^T R u + 2 x^T N u dt` (or the sum
//! over samples), the control law `u = -K x`, and `S` is the stabilizing solution of the Riccati equation
//! ([`cefas_lti::matrix_eq::care`] / [`cefas_lti::matrix_eq::dare`]).

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::{care, dare, RiccatiSolution};
use cefas_lti::{LtiError, Result, Ss, C64};

/// The result of an LQR design.
#[derive(Clone, Debug)]
pub struct LqrDesign {
    /// State-feedback gain (`u = -K x`), `m x n`.
    pub k: Mat,
    /// Stabilizing Riccati solution.
    pub s: Mat,
    /// Closed-loop eigenvalues `eig(A - B K)`.
    pub poles: Vec<C64>,
    /// Relative residual of the Riccati equation.
    pub residual: f64,
    /// Condition estimate of the Riccati equation.
    pub condition: f64,
}

impl From<RiccatiSolution> for LqrDesign {
    fn from(s: RiccatiSolution) -> Self {
        LqrDesign {
            k: s.gain,
            s: s.x,
            poles: s.closed_loop_poles,
            residual: s.residual,
            condition: s.condition,
        }
    }
}

/// Checks that a weight is symmetric positive semidefinite (eigenvalues down to `-sqrt(eps) * ||W||` are
/// rounding and accepted).
pub(crate) fn check_psd(what: &str, w: &Mat) -> Result<()> {
    let ev = linalg::sym_eigenvalues(w)?;
    let scale = ev.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    if let Some(&min) = ev.first() {
        if min < -f64::EPSILON.sqrt() * scale {
            return Err(LtiError::invalid(
                what,
                format!("must be positive semidefinite: smallest eigenvalue {min:.6e}"),
            ));
        }
    }
    Ok(())
}

fn dims(what: &str, m: &Mat, r: usize, c: usize) -> Result<()> {
    if m.nrows() != r || m.ncols() != c {
        return Err(LtiError::dim(
            what,
            format!("{r}x{c}"),
            format!("{}x{}", m.nrows(), m.ncols()),
        ));
    }
    Ok(())
}

/// Continuous LQR for `x' = A x + B u`: minimizes `∫ x^T Q x + u^T R u + 2 x^T N u`.
pub fn lqr_ab(a: &Mat, b: &Mat, q: &Mat, r: &Mat, n: Option<&Mat>) -> Result<LqrDesign> {
    let (nx, nu) = (a.nrows(), b.ncols());
    dims("Q", q, nx, nx)?;
    dims("R", r, nu, nu)?;
    check_psd("Q", q)?;
    Ok(care(a, b, q, r, n)?.into())
}

/// Continuous LQR of a continuous state-space model (python-control `lqr(sys, Q, R, N)`).
pub fn lqr(sys: &Ss, q: &Mat, r: &Mat, n: Option<&Mat>) -> Result<LqrDesign> {
    if sys.domain().is_discrete() {
        return Err(LtiError::invalid(
            "sys",
            "lqr needs a continuous-time model; use dlqr for a discrete one",
        ));
    }
    lqr_ab(sys.a(), sys.b(), q, r, n)
}

/// Discrete LQR for `x[k+1] = A x[k] + B u[k]`: minimizes `Σ x^T Q x + u^T R u + 2 x^T N u`.
pub fn dlqr_ab(a: &Mat, b: &Mat, q: &Mat, r: &Mat, n: Option<&Mat>) -> Result<LqrDesign> {
    let (nx, nu) = (a.nrows(), b.ncols());
    dims("Q", q, nx, nx)?;
    dims("R", r, nu, nu)?;
    check_psd("Q", q)?;
    check_psd("R", r)?;
    Ok(dare(a, b, q, r, n)?.into())
}

/// Discrete LQR of a discrete state-space model (python-control `dlqr(sys, Q, R, N)`).
pub fn dlqr(sys: &Ss, q: &Mat, r: &Mat, n: Option<&Mat>) -> Result<LqrDesign> {
    if sys.domain().is_continuous() {
        return Err(LtiError::invalid(
            "sys",
            "dlqr needs a discrete-time model; use lqrd for a continuous plant",
        ));
    }
    dlqr_ab(sys.a(), sys.b(), q, r, n)
}

/// The discrete weights `(Qd, Rd, Nd)` equivalent to the continuous cost over one zero-order-hold sample
/// (MATLAB `lqrd`): `[[Qd, Nd], [Nd^T, Rd]] = ∫_0^Ts Φ(t)^T [[Q, N], [N^T, R]] Φ(t) dt`, `Φ(t) = e^{[[A, B],
/// [0, 0]] t}`, by Van Loan's block exponential on a short interval and doubling. Returns `[Ad, Bd, Qd, Rd, Nd]`.
pub fn lqrd_weights(a: &Mat, b: &Mat, q: &Mat, r: &Mat, n: Option<&Mat>, ts: f64) -> Result<[Mat; 5]> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(LtiError::invalid(
            "ts",
            format!("must be a positive sample time, got {ts}"),
        ));
    }
    let (nx, nu) = (a.nrows(), b.ncols());
    dims("Q", q, nx, nx)?;
    dims("R", r, nu, nu)?;
    let nn = match n {
        Some(n) => {
            dims("N", n, nx, nu)?;
            n.clone()
        }
        None => Mat::zeros(nx, nu),
    };
    let k = nx + nu;
    let f = linalg::block2(a, b, &Mat::zeros(nu, nx), &Mat::zeros(nu, nu));
    let w = linalg::block2(q, &nn, &linalg::transpose(&nn), r);
    // Van Loan on a short interval h = ts / 2^j (||F|| h <= 1/2, where the block exponential is accurate), then
    // doubling: I(2h) = I(h) + Phi(h)^T I(h) Phi(h), Phi(2h) = Phi(h)^2. The direct block exponential over ts
    // loses accuracy on stiff plants (the -F^T block grows like e^{||F|| ts}).
    let fnorm = linalg::norm1(&f);
    let mut j = 0u32;
    while fnorm * ts / 2f64.powi(j as i32) > 0.5 && j < 60 {
        j += 1;
    }
    let h = ts / 2f64.powi(j as i32);
    let big = linalg::block2(&linalg::scale(&linalg::transpose(&f), -1.0), &w, &Mat::zeros(k, k), &f);
    let e = cefas_lti::discretize::expm(&linalg::scale(&big, h))?;
    let m12 = linalg::sub(&e, 0, k, k, 2 * k);
    let mut phi = linalg::sub(&e, k, 2 * k, k, 2 * k);
    let mut wd = linalg::symmetrize(&(linalg::transpose(&phi) * &m12));
    for _ in 0..j {
        wd = linalg::symmetrize(&(&wd + &(linalg::transpose(&phi) * &wd * &phi)));
        phi = &phi * &phi;
    }
    let m22 = phi;
    let ad = linalg::sub(&m22, 0, nx, 0, nx);
    let bd = linalg::sub(&m22, 0, nx, nx, k);
    Ok([
        ad,
        bd,
        linalg::sub(&wd, 0, nx, 0, nx),
        linalg::sub(&wd, nx, k, nx, k),
        linalg::sub(&wd, 0, nx, nx, k),
    ])
}

/// Discrete LQR gain for a continuous plant sampled with a zero-order hold at `ts` (MATLAB `lqrd`): the
/// continuous cost is discretized exactly (see [`lqrd_weights`]) and [`dlqr_ab`] is solved for `(Ad, Bd)`.
pub fn lqrd(sys: &Ss, q: &Mat, r: &Mat, n: Option<&Mat>, ts: f64) -> Result<LqrDesign> {
    if sys.domain().is_discrete() {
        return Err(LtiError::invalid("sys", "lqrd needs a continuous-time plant"));
    }
    check_psd("Q", q)?;
    let [ad, bd, qd, rd, nd] = lqrd_weights(sys.a(), sys.b(), q, r, n, ts)?;
    Ok(dare(&ad, &bd, &qd, &rd, Some(&nd))?.into())
}

/// The plant augmented with integrators of the tracking error (MATLAB `lqi`): continuous
/// `xi' = r - y = -C x - D u`; discrete (forward Euler) `xi[k+1] = xi[k] + Ts (r[k] - y[k])`. Returns `(Aa, Ba)`.
pub fn integral_augmentation(sys: &Ss) -> (Mat, Mat) {
    let (n, p) = (sys.n_states(), sys.n_outputs());
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    match sys.ts() {
        None => (
            linalg::block2(a, &Mat::zeros(n, p), &linalg::scale(c, -1.0), &Mat::zeros(p, p)),
            linalg::vcat(b, &linalg::scale(d, -1.0)),
        ),
        Some(ts) => (
            linalg::block2(a, &Mat::zeros(n, p), &linalg::scale(c, -ts), &linalg::eye(p)),
            linalg::vcat(b, &linalg::scale(d, -ts)),
        ),
    }
}

/// LQR with integral action (MATLAB `lqi`): `u = -K [x; xi]` on the augmented plant of
/// [`integral_augmentation`]; `Q` is `(n + p) x (n + p)`. Continuous or discrete after the model's domain.
pub fn lqi(sys: &Ss, q: &Mat, r: &Mat, n: Option<&Mat>) -> Result<LqrDesign> {
    let (aa, ba) = integral_augmentation(sys);
    let k = aa.nrows();
    dims("Q", q, k, k)?;
    if sys.ts().is_some() {
        dlqr_ab(&aa, &ba, q, r, n)
    } else {
        lqr_ab(&aa, &ba, q, r, n)
    }
}
