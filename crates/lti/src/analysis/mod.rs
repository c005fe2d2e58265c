//! Structural analysis of LTI models: controllability and observability (Kalman rank and PBH tests),
//! invariant zeros, DC gain, Gramians, Hankel singular values, balanced realization and truncation, and the
//! H2 and H-infinity norms.
//!
//! # Rank tests and their limits
//! [`ctrb`] and [`obsv`] build the Kalman matrices `[B, AB, .., A^{n-1}B]` and `[C; CA; ..; CA^{n-1}]`.
//! [`ctrb_rank`] / [`obsv_rank`] take their numerical rank exactly as MATLAB's `rank(ctrb(A, B))`:
//! singular values above `max(rows, cols) * eps * sigma_max`. On a badly scaled model (the CEFAS actuator spans
//! 1e-5..1e7) the powers `A^k` lose the small singular values in rounding and the naive test reports a
//! rank deficiency that is not there. The structural predicates [`is_controllable`] / [`is_observable`]
//! therefore use the Popov-Belevitch-Hautus test per mode on a state-scaled model ([`pbh`]).
//!
//! References: T. Kailath, *Linear Systems*, Prentice-Hall 1980 (sections 2.4, 6.2);
//! P. Van Dooren, "The generalized eigenstructure problem in linear system theory", IEEE TAC 26 (1981).

mod gram;
mod norms;
mod pbh;
mod report;
mod staircase;
mod zeros;

pub use gram::{balreal, balred, gram, hsvd, BalancedRealization, BalredResult, GramKind};
pub use norms::{freq_eval, h2norm, hinfnorm, HinfNorm};
pub use pbh::{pbh, pbh_margin, pbh_with_tol, ModeTest, PbhReport, PbhSide, DEFAULT_PBH_TOL};
pub use report::{analyze_model, AnalysisMethod, Computed, ModelAnalysis, Part};
pub use staircase::{ctrb_staircase, obsv_staircase, HessenbergSs, StaircaseForm, DEFAULT_STAIRCASE_RTOL_FACTOR};
pub use zeros::zeros;

use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::{Ss, C64};

/// Controllability matrix `[B, A B, A^2 B, .., A^{n-1} B]` (`n x n m`).
///
/// # Panics
/// Never for consistent input; `a` must be square and `b` must have as many rows as `a` (an inconsistent pair
/// gives an empty result instead of a panic).
pub fn ctrb(a: &Mat, b: &Mat) -> Mat {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n {
        return Mat::zeros(0, 0);
    }
    let mut out = Mat::zeros(n, n * m);
    let mut blk = b.clone();
    for k in 0..n {
        for i in 0..n {
            for j in 0..m {
                out[(i, k * m + j)] = blk[(i, j)];
            }
        }
        if k + 1 < n {
            blk = a * &blk;
        }
    }
    out
}

/// Observability matrix `[C; C A; C A^2; ..; C A^{n-1}]` (`n p x n`).
///
/// An inconsistent pair (`c` without as many columns as `a`) gives an empty matrix.
pub fn obsv(a: &Mat, c: &Mat) -> Mat {
    let n = a.nrows();
    let p = c.nrows();
    if a.ncols() != n || c.ncols() != n {
        return Mat::zeros(0, 0);
    }
    let mut out = Mat::zeros(n * p, n);
    let mut blk = c.clone();
    for k in 0..n {
        for i in 0..p {
            for j in 0..n {
                out[(k * p + i, j)] = blk[(i, j)];
            }
        }
        if k + 1 < n {
            blk = &blk * a;
        }
    }
    out
}

/// A numerical rank with the tolerance that decided it.
#[derive(Debug, Clone, PartialEq)]
pub struct RankInfo {
    /// Number of singular values above `tol`.
    pub rank: usize,
    /// The full rank the test is compared with (number of states).
    pub n: usize,
    /// The tolerance used.
    pub tol: f64,
    /// Singular values of the tested matrix, descending.
    pub singular_values: Vec<f64>,
}

impl RankInfo {
    /// Whether the rank is full (`rank == n`).
    pub fn is_full(&self) -> bool {
        self.rank == self.n
    }
}

fn rank_info(m: &Mat, n: usize, tol: Option<f64>) -> Result<RankInfo> {
    if let Some(t) = tol {
        if !(t.is_finite() && t >= 0.0) {
            return Err(LtiError::invalid(
                "tol",
                format!("rank tolerance must be finite and >= 0, got {t}"),
            ));
        }
    }
    if n == 0 {
        return Ok(RankInfo {
            rank: 0,
            n: 0,
            tol: tol.unwrap_or(0.0),
            singular_values: vec![],
        });
    }
    let (rank, tol, singular_values) = linalg::rank(m, tol)?;
    Ok(RankInfo {
        rank,
        n,
        tol,
        singular_values,
    })
}

/// Numerical rank of the (unscaled) controllability matrix, as MATLAB's `rank(ctrb(A, B))`: the number of
/// singular values above `tol` (default `max(n, n m) * eps * sigma_max`).
pub fn ctrb_rank(sys: &Ss, tol: Option<f64>) -> Result<RankInfo> {
    rank_info(&ctrb(sys.a(), sys.b()), sys.n_states(), tol)
}

/// Numerical rank of the (unscaled) observability matrix, as MATLAB's `rank(obsv(A, C))`.
pub fn obsv_rank(sys: &Ss, tol: Option<f64>) -> Result<RankInfo> {
    rank_info(&obsv(sys.a(), sys.c()), sys.n_states(), tol)
}

/// Whether every mode is controllable by the scaled PBH test ([`pbh`] with [`DEFAULT_PBH_TOL`]).
pub fn is_controllable(sys: &Ss) -> Result<bool> {
    Ok(pbh(sys)?.controllable())
}

/// Whether every mode is observable by the scaled PBH test ([`pbh`] with [`DEFAULT_PBH_TOL`]).
pub fn is_observable(sys: &Ss) -> Result<bool> {
    Ok(pbh(sys)?.observable())
}

/// Whether the realization is minimal (controllable and observable by PBH).
pub fn is_minimal(sys: &Ss) -> Result<bool> {
    let r = pbh(sys)?;
    Ok(r.controllable() && r.observable())
}

/// DC gain matrix (`p x m`): `G(0) = D - C A^{-1} B` in continuous time, `G(1) = D + C (I - A)^{-1} B` in
/// discrete time.
///
/// Where `A` (or `I - A`) is singular to working precision (a pole at `s = 0` or `z = 1`), each channel is
/// reduced to its minimal part ([`crate::connect::minreal_ss`]); a channel that still has the pole gets
/// `+-inf` (the sign of `G` just right of the pole, `s -> 0+` or `z -> 1+`), or `NaN` when it cannot be decided,
/// and a channel where the pole cancels gets its finite value. This is MATLAB's `dcgain` convention.
pub fn dc_gain(sys: &Ss) -> Result<Mat> {
    let (p, m, n) = (sys.n_outputs(), sys.n_inputs(), sys.n_states());
    let shifted = shifted_a(sys);
    if n == 0 {
        return Ok(sys.d().clone());
    }
    if let Ok((inv, rc)) = linalg::inverse_with_rcond(&shifted) {
        if rc > 1e3 * f64::EPSILON {
            // G = D - C M^{-1} B with M = A (continuous) or A - I (discrete).
            let x = &inv * sys.b();
            let cx = sys.c() * &x;
            return Ok(Mat::from_fn(p, m, |i, j| sys.d()[(i, j)] - cx[(i, j)]));
        }
    }
    let mut out = Mat::zeros(p, m);
    for i in 0..p {
        for j in 0..m {
            let ch = sys.channel(i, j)?;
            let red = crate::connect::minreal_ss(&ch, None)?;
            out[(i, j)] = channel_dc(&red)?;
        }
    }
    Ok(out)
}

fn shifted_a(sys: &Ss) -> Mat {
    let n = sys.n_states();
    if sys.domain().is_continuous() {
        sys.a().clone()
    } else {
        Mat::from_fn(n, n, |i, j| sys.a()[(i, j)] - if i == j { 1.0 } else { 0.0 })
    }
}

fn channel_dc(ch: &Ss) -> Result<f64> {
    let n = ch.n_states();
    let d = ch.d()[(0, 0)];
    if n == 0 {
        return Ok(d);
    }
    let shifted = shifted_a(ch);
    if let Ok((inv, rc)) = linalg::inverse_with_rcond(&shifted) {
        if rc > 1e3 * f64::EPSILON {
            let x = &inv * ch.b();
            return Ok(d - (ch.c() * &x)[(0, 0)]);
        }
    }
    // A pole at the DC point survives the minimal reduction: the gain is infinite. Its sign is that of G just
    // to the right of the pole on the real axis.
    let x0 = if ch.domain().is_continuous() { 0.0 } else { 1.0 };
    let scale = linalg::norm_max(ch.a()).max(1.0);
    let probe = freq_eval_at(ch, C64::new(x0 + 1e-6 * scale, 0.0))?;
    let v = probe[(0, 0)].re;
    Ok(if v > 0.0 {
        f64::INFINITY
    } else if v < 0.0 {
        f64::NEG_INFINITY
    } else {
        f64::NAN
    })
}

/// `G(x) = C (x I - A)^{-1} B + D` at a complex point `x` (`s` or `z`); errors if `x` is a pole.
pub fn freq_eval_at(sys: &Ss, x: C64) -> Result<faer::Mat<C64>> {
    norms::eval_point(sys, x)
}
