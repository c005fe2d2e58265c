//! Structure tests for the plant models: naive and scaled rank of the controllability and observability
//! matrices, and the per-mode Popov-Belevitch-Hautus (PBH) test.
//!
//! The thesis (section 4.1) reports the actuator unobservable. Its entries span 1e-5..1e7 and its modes
//! 0..~2 krad/s, so the Krylov matrices `[B AB .. A^{n-1}B]` span dozens of decades and a rank test with the
//! usual tolerance (`max(n, m) eps sigma_max`) fails on rounding alone. Here:
//! - **naive**: the rank of the unscaled matrices (what MATLAB's `rank(obsv(A, C))` gives);
//! - **scaled**: the state is balanced first (Osborne / LAPACK `gebal` diagonal scaling by powers of two), time
//!   is rescaled by the spectral radius, and every column (row) of the Krylov matrix is normalized; the rank
//!   and the condition number `sigma_max/sigma_min` are reported;
//! - **PBH**: for every eigenvalue `lambda` of the balanced `A`, the smallest singular value of
//!   `[A - lambda I, B]` and of `[A - lambda I; C]`, relative to `||[A B]||` and `||[A; C]||`. A mode is
//!   uncontrollable (unobservable) exactly when its margin is zero; margins far above `1e-10` mean the
//!   realization is minimal.

use cefas_lti::analysis::{pbh_margin, PbhSide};
use cefas_lti::{linalg, Mat, Ss, C64};
use serde::Serialize;

use crate::error::Result;

/// PBH margins of one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PbhMode {
    /// The eigenvalue `[re, im]`.
    pub eigenvalue: [f64; 2],
    /// `sigma_min([A - lambda I, B]) / ||[A B]||_2` (balanced coordinates).
    pub controllability_margin: f64,
    /// `sigma_min([A - lambda I; C]) / ||[A; C]||_2` (balanced coordinates).
    pub observability_margin: f64,
}

/// A rank test with its figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankTest {
    /// Numerical rank.
    pub rank: usize,
    /// Tolerance used.
    pub tol: f64,
    /// `sigma_max / sigma_min` (infinite if singular).
    pub condition: f64,
}

/// The structure report of a model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Structure {
    /// Number of states.
    pub n_states: usize,
    /// Naive (unscaled) controllability rank.
    pub naive_controllability: RankTest,
    /// Naive (unscaled) observability rank.
    pub naive_observability: RankTest,
    /// Rank of the balanced, time-scaled, column-normalized controllability matrix.
    pub scaled_controllability: RankTest,
    /// Rank of the balanced, time-scaled, row-normalized observability matrix.
    pub scaled_observability: RankTest,
    /// The balancing scale of each state (`x = D x_balanced`).
    pub state_scaling: Vec<f64>,
    /// PBH margins per mode.
    pub pbh: Vec<PbhMode>,
    /// Threshold on the PBH margins.
    pub pbh_tol: f64,
    /// Whether every PBH margin exceeds `pbh_tol` (controllable and observable: minimal).
    pub minimal: bool,
}

/// Threshold on the relative PBH margins.
pub const PBH_TOL: f64 = 1e-10;

fn rank_test(m: &Mat) -> Result<RankTest> {
    let (rank, tol, sv) = linalg::rank(m, None)?;
    let smax = sv.first().copied().unwrap_or(0.0);
    let smin = sv
        .iter()
        .copied()
        .take(m.nrows().min(m.ncols()))
        .fold(f64::INFINITY, f64::min);
    Ok(RankTest {
        rank,
        tol,
        condition: if smin > 0.0 { smax / smin } else { f64::INFINITY },
    })
}

fn ctrb(a: &Mat, b: &Mat, normalize: bool) -> Mat {
    let n = a.nrows();
    let m = b.ncols();
    let mut k = Mat::zeros(n, n * m);
    let mut v = b.clone();
    for blk in 0..n {
        for j in 0..m {
            let norm = (0..n).map(|i| v[(i, j)] * v[(i, j)]).sum::<f64>().sqrt();
            let s = if normalize && norm > 0.0 { 1.0 / norm } else { 1.0 };
            for i in 0..n {
                k[(i, blk * m + j)] = v[(i, j)] * s;
            }
        }
        v = a * &v;
    }
    k
}

/// Diagonal balancing of `A` (LAPACK `gebal` scaling step, powers of two): returns `d` with
/// `D^{-1} A D` balanced. A thin adapter over the LTI core's one balancing kernel
/// ([`cefas_lti::poly::balance_in_place`]).
pub fn balance_diag(a: &Mat) -> Vec<f64> {
    let mut m = a.clone();
    cefas_lti::poly::balance_in_place(&mut m)
}

/// Full structure report of a model.
pub fn analyze(sys: &Ss) -> Result<Structure> {
    let n = sys.n_states();
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let naive_c = rank_test(&ctrb(a, b, false))?;
    let naive_o = rank_test(&linalg::transpose(&ctrb(
        &linalg::transpose(a),
        &linalg::transpose(c),
        false,
    )))?;
    let d = balance_diag(a);
    let dm = linalg::diag(&d);
    let dinv = linalg::diag(&d.iter().map(|v| 1.0 / v).collect::<Vec<_>>());
    let ab = &(&dinv * a) * &dm;
    let bb = &dinv * b;
    let cb = c * &dm;
    let eig: Vec<C64> = linalg::eigenvalues(&ab)?;
    let rho = eig.iter().map(|e| e.norm()).fold(0.0f64, f64::max).max(1e-300);
    let at = linalg::scale(&ab, 1.0 / rho);
    let scaled_c = rank_test(&ctrb(&at, &bb, true))?;
    let scaled_o = rank_test(&linalg::transpose(&ctrb(
        &linalg::transpose(&at),
        &linalg::transpose(&cb),
        true,
    )))?;
    let norm_ab = linalg::singular_values(&linalg::hcat(&ab, &bb))?
        .first()
        .copied()
        .unwrap_or(1.0);
    let norm_ac = linalg::singular_values(&linalg::vcat(&ab, &cb))?
        .first()
        .copied()
        .unwrap_or(1.0);
    let mut pbh = Vec::with_capacity(n);
    for e in &eig {
        let cm = pbh_margin(&ab, &bb, *e, PbhSide::Controllability)?;
        let om = pbh_margin(&ab, &cb, *e, PbhSide::Observability)?;
        pbh.push(PbhMode {
            eigenvalue: [e.re, e.im],
            controllability_margin: cm / norm_ab,
            observability_margin: om / norm_ac,
        });
    }
    let minimal = pbh
        .iter()
        .all(|m| m.controllability_margin > PBH_TOL && m.observability_margin > PBH_TOL);
    Ok(Structure {
        n_states: n,
        naive_controllability: naive_c,
        naive_observability: naive_o,
        scaled_controllability: scaled_c,
        scaled_observability: scaled_o,
        state_scaling: d,
        pbh,
        pbh_tol: PBH_TOL,
        minimal,
    })
}
