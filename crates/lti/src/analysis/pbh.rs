//! The Popov-Belevitch-Hautus (PBH) test per mode, on a state-scaled model.
//!
//! A mode `lambda` (eigenvalue of `A`) is controllable iff `[A - lambda I, B]` has full row rank `n`, and
//! observable iff `[A - lambda I; C]` has full column rank `n` (Hautus 1969; Kailath, *Linear Systems*, 1980,
//! section 2.4.3). This is the "invariant subspace method" of the thesis: an uncontrollable mode is an
//! eigenvalue of `A` on an `A^T`-invariant subspace contained in `ker B^T`, i.e. it has a left eigenvector
//! `w` with `w^* A = lambda w^*` and `w^* B = 0` (dually for observability with right eigenvectors in `ker C`).
//!
//! The numerical version measures, for each computed eigenvalue, the **margin**
//!
//! ```text
//!     ctrb margin = sigma_min([A - lambda I, B]) / ||[A, B]||_2
//!     obsv margin = sigma_min([A - lambda I; C]) / ||[A; C]||_2
//! ```
//!
//! (the relative distance, in the 2-norm, of the pencil from one that loses rank at `lambda`), and declares the
//! mode controllable/observable when the margin exceeds the tolerance (default [`DEFAULT_PBH_TOL`]). The test is
//! run on the model balanced by [`crate::balance::ssbal`], so that a badly scaled model (the CEFAS actuator's
//! entries span 1e-5..1e7) is not judged by rounding errors of its largest entries; the margins are invariant
//! in exact arithmetic under the scaling only up to the norm normalization, and the eigenvalues are computed
//! from the better conditioned scaled matrix.

use crate::balance::{self, ScaledSs};
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::{Ss, C64};

/// Default relative tolerance of the PBH margins: `1e-10`.
///
/// A mode whose margin is below it is reported as uncontrollable (unobservable). In exact arithmetic an
/// uncontrollable mode has margin 0; computed, it is of the order of `eps` times the eigenvalue condition
/// number. Genuinely controllable modes of the fixture systems have margins above `1e-6`.
pub const DEFAULT_PBH_TOL: f64 = 1e-10;

/// The PBH result of one mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeTest {
    /// The eigenvalue of the scaled `A` (a pole of the model).
    pub eigenvalue: C64,
    /// `sigma_min([A - lambda I, B]) / ||[A, B]||_2` on the scaled model.
    pub ctrb_margin: f64,
    /// `sigma_min([A - lambda I; C]) / ||[A; C]||_2` on the scaled model.
    pub obsv_margin: f64,
    /// `ctrb_margin > tol`.
    pub controllable: bool,
    /// `obsv_margin > tol`.
    pub observable: bool,
}

/// The PBH test of every mode of a model.
#[derive(Debug, Clone)]
pub struct PbhReport {
    /// One entry per eigenvalue (with multiplicity), in the order of [`Ss::poles`] of the scaled model.
    pub modes: Vec<ModeTest>,
    /// The relative tolerance the margins were compared with.
    pub tol: f64,
    /// The scaled model and its scaling (with the eigenvector condition before and after).
    pub scaled: ScaledSs,
}

impl PbhReport {
    /// Whether every mode is controllable.
    pub fn controllable(&self) -> bool {
        self.modes.iter().all(|m| m.controllable)
    }
    /// Whether every mode is observable.
    pub fn observable(&self) -> bool {
        self.modes.iter().all(|m| m.observable)
    }
    /// The uncontrollable modes.
    pub fn uncontrollable_modes(&self) -> Vec<C64> {
        self.modes
            .iter()
            .filter(|m| !m.controllable)
            .map(|m| m.eigenvalue)
            .collect()
    }
    /// The unobservable modes.
    pub fn unobservable_modes(&self) -> Vec<C64> {
        self.modes
            .iter()
            .filter(|m| !m.observable)
            .map(|m| m.eigenvalue)
            .collect()
    }
    /// Smallest controllability margin (infinite for a model without states).
    pub fn min_ctrb_margin(&self) -> f64 {
        self.modes.iter().map(|m| m.ctrb_margin).fold(f64::INFINITY, f64::min)
    }
    /// Smallest observability margin (infinite for a model without states).
    pub fn min_obsv_margin(&self) -> f64 {
        self.modes.iter().map(|m| m.obsv_margin).fold(f64::INFINITY, f64::min)
    }
}

fn sigma_min_c(m: &faer::Mat<C64>) -> Result<f64> {
    let sv = m
        .singular_values()
        .map_err(|e| LtiError::LinAlg(format!("PBH singular values: {e:?}")))?;
    Ok(sv.last().copied().unwrap_or(0.0))
}

fn norm2(m: &Mat) -> Result<f64> {
    Ok(linalg::singular_values(m)?.first().copied().unwrap_or(0.0))
}

/// Which PBH pencil [`pbh_margin`] measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PbhSide {
    /// `[A - lambda I, B]` (`bc` is `B`, `n x m`).
    Controllability,
    /// `[A - lambda I; C]` (`bc` is `C`, `p x n`), through its conjugate transpose.
    Observability,
}

/// The workspace's one PBH kernel: `sigma_min([A - lambda I, B])` or `sigma_min([A - lambda I; C])`
/// (unnormalized). A mode `lambda` is uncontrollable (unobservable) exactly when it is zero (Hautus 1969).
/// Used by [`pbh_with_tol`], the Riccati solvers' diagnosis of a missing stabilizing solution and the plant
/// crate's structure report.
pub fn pbh_margin(a: &Mat, bc: &Mat, lambda: C64, side: PbhSide) -> Result<f64> {
    let n = a.nrows();
    let zero = C64::new(0.0, 0.0);
    let pencil = match side {
        PbhSide::Controllability => {
            if bc.nrows() != n {
                return Err(LtiError::dim("B rows", n, bc.nrows()));
            }
            faer::Mat::<C64>::from_fn(n, n + bc.ncols(), |i, j| {
                if j < n {
                    C64::new(a[(i, j)], 0.0) - if i == j { lambda } else { zero }
                } else {
                    C64::new(bc[(i, j - n)], 0.0)
                }
            })
        }
        // sigma_min of the tall [A - lambda I; C] through its conjugate transpose (n x (n + p)).
        PbhSide::Observability => {
            if bc.ncols() != n {
                return Err(LtiError::dim("C columns", n, bc.ncols()));
            }
            faer::Mat::<C64>::from_fn(n, n + bc.nrows(), |i, j| {
                if j < n {
                    C64::new(a[(j, i)], 0.0) - if i == j { lambda.conj() } else { zero }
                } else {
                    C64::new(bc[(j - n, i)], 0.0)
                }
            })
        }
    };
    sigma_min_c(&pencil)
}

/// PBH test of every mode with the default tolerance [`DEFAULT_PBH_TOL`]; see the module documentation.
pub fn pbh(sys: &Ss) -> Result<PbhReport> {
    pbh_with_tol(sys, DEFAULT_PBH_TOL)
}

/// PBH test of every mode with a given relative tolerance.
pub fn pbh_with_tol(sys: &Ss, tol: f64) -> Result<PbhReport> {
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(LtiError::invalid(
            "tol",
            format!("PBH tolerance must be finite and >= 0, got {tol}"),
        ));
    }
    let scaled = balance::ssbal(sys)?;
    let s = &scaled.sys;
    let n = s.n_states();
    let nb = norm2(&linalg::hcat(s.a(), s.b()))?.max(f64::MIN_POSITIVE);
    let nc = norm2(&linalg::vcat(s.a(), s.c()))?.max(f64::MIN_POSITIVE);
    let mut modes = Vec::with_capacity(n);
    for lambda in s.poles()? {
        let cm = pbh_margin(s.a(), s.b(), lambda, PbhSide::Controllability)? / nb;
        let om = pbh_margin(s.a(), s.c(), lambda, PbhSide::Observability)? / nc;
        modes.push(ModeTest {
            eigenvalue: lambda,
            ctrb_margin: cm,
            obsv_margin: om,
            controllable: cm > tol,
            observable: om > tol,
        });
    }
    Ok(PbhReport { modes, tol, scaled })
}
