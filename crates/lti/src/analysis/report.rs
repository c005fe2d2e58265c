//! "Analyze everything": poles, zeros, DC gain, stability, structure, step characteristics and margins of a
//! model in one call, each part computed independently so that one that fails (with its reason) does not
//! sink the others.
//!
//! # Methods by size
//! - **Poles**: eigenvalues of `A` for state-space and zero-pole-gain models (never through the transfer
//!   function); for a transfer function the roots of the denominator (eigenvalues of the balanced companion
//!   matrix, what `numpy.roots` does: the coefficients are all there is).
//! - **Zeros**: invariant zeros of the Rosenbrock pencil ([`crate::analysis::zeros`], Emami-Naeini and Van
//!   Dooren 1982) for state-space models; numerator roots for transfer functions; given for zero-pole-gain.
//! - **Structure**: controllability and observability by the orthogonal staircase
//!   ([`crate::analysis::ctrb_staircase`], `O(n^3)`), never by the SVD of the Kalman matrix.
//! - **Margins**: the polynomial method (as python-control) for transfer functions of degree at most
//!   [`crate::response::margins::POLY_MARGIN_MAX_DEGREE`]; above, and for every state-space model, the
//!   frequency-grid method on the (balanced, Hessenberg) state-space realization. The method used is recorded.
//! - **Step characteristics**: [`crate::response::stepinfo`] on the balanced realization.
//!
//! What needs a realization (structure, step response) reports [`LtiError::Unsupported`] for an improper
//! transfer function, while poles, zeros, DC gain and margins are still computed.

use crate::balance;
use crate::convert::Model;
use crate::error::{LtiError, Result};
use crate::linalg::Mat;
use crate::response::margins::{self, Margins};
use crate::response::stepinfo::{self, StepInfo, StepInfoOptions};
use crate::{Domain, Ss, C64};

use super::StaircaseForm;

/// How a part of a [`ModelAnalysis`] was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalysisMethod {
    /// Roots of a polynomial (eigenvalues of the balanced companion matrix).
    PolynomialRoots,
    /// Eigenvalues of the state matrix `A`.
    StateEigenvalues,
    /// Finite generalized eigenvalues of the reduced Rosenbrock pencil.
    RosenbrockPencil,
    /// Taken from the zero-pole-gain data.
    Given,
    /// `G(0)` (or `G(1)`) by a linear solve or polynomial evaluation.
    Evaluation,
    /// Orthogonal controllability / observability staircase.
    Staircase,
    /// Routh-Hurwitz test on the denominator coefficients (continuous transfer functions).
    RouthHurwitz,
    /// Pole locations against the stability boundary.
    PoleLocations,
    /// Simulation of the balanced realization, exact at the samples.
    Simulation,
    /// Polynomial margin method (python-control's for transfer functions).
    PolynomialMargins,
    /// Dense frequency grid with Brent refinement on the frequency response.
    FrequencyGridMargins,
}

/// A computed value and how it was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Computed<T> {
    /// The value.
    pub value: T,
    /// The method used.
    pub method: AnalysisMethod,
}

/// One part of an analysis: the value with its method, or the reason it could not be computed.
pub type Part<T> = std::result::Result<Computed<T>, LtiError>;

/// Everything [`analyze_model`] computes. Each part is independent.
#[derive(Debug, Clone)]
pub struct ModelAnalysis {
    /// Number of states (order of a transfer function).
    pub n_states: usize,
    /// Number of inputs.
    pub n_inputs: usize,
    /// Number of outputs.
    pub n_outputs: usize,
    /// Sample time (None: continuous).
    pub ts: Option<f64>,
    /// Poles.
    pub poles: Part<Vec<C64>>,
    /// Zeros (invariant zeros of a state-space model).
    pub zeros: Part<Vec<C64>>,
    /// DC gain matrix (`p x m`), `+-inf` / NaN for a pole at the DC point (MATLAB's `dcgain`).
    pub dc_gain: Part<Mat>,
    /// Whether every pole is strictly inside the stability region.
    pub stable: Part<bool>,
    /// Controllability staircase (its `rank` is the dimension of the controllable subspace).
    pub controllability: Part<StaircaseForm>,
    /// Observability staircase.
    pub observability: Part<StaircaseForm>,
    /// Step characteristics of a SISO model (`Unsupported` for MIMO models).
    pub step_info: Part<StepInfo>,
    /// Minimum stability margins of a SISO model taken as the loop `L`, end points included
    /// ([`crate::response::margins::AllMargins::minimum_with_endpoints`]; `Unsupported` for MIMO models).
    pub margins: Part<Margins>,
}

impl ModelAnalysis {
    /// Whether every mode is controllable (None when the structure could not be computed).
    pub fn controllable(&self) -> Option<bool> {
        self.controllability.as_ref().ok().map(|c| c.value.is_full())
    }
    /// Whether every mode is observable (None when the structure could not be computed).
    pub fn observable(&self) -> Option<bool> {
        self.observability.as_ref().ok().map(|c| c.value.is_full())
    }
}

fn part<T>(r: Result<T>, method: AnalysisMethod) -> Part<T> {
    r.map(|value| Computed { value, method })
}

fn improper(what: &str, order: usize, num_degree: usize) -> LtiError {
    LtiError::Unsupported(format!(
        "{what} needs a state-space realization, and an improper transfer function (numerator degree \
         {num_degree} > denominator degree {order}) has none"
    ))
}

fn siso_only(what: &str, p: usize, m: usize) -> LtiError {
    LtiError::Unsupported(format!("{what} of a {p}x{m} model (SISO only)"))
}

/// A realization for the parts that need one, state-scaled (exact powers of two) so that companion forms of
/// high degree are well scaled.
fn balanced_realization(model: &Model) -> Result<Ss> {
    balance::ssbal_model(&model.to_ss()?)
}

/// Analyzes a model: every part of [`ModelAnalysis`], each with its method or its own error. See the module
/// documentation for the methods.
pub fn analyze_model(model: &Model) -> ModelAnalysis {
    let domain = model.domain();
    let real = balanced_realization(model);
    let (n_states, n_inputs, n_outputs) = match (model, &real) {
        (Model::Tf(t), _) => (t.order(), 1, 1),
        (_, Ok(s)) => (s.n_states(), s.n_inputs(), s.n_outputs()),
        (Model::Zpk(z), Err(_)) => (z.poles().len(), 1, 1),
        (Model::Ss(s), Err(_)) => (s.n_states(), s.n_inputs(), s.n_outputs()),
    };
    let needs_real = |what: &str| -> std::result::Result<&Ss, LtiError> {
        match (&real, model) {
            (Ok(s), _) => Ok(s),
            (Err(_), Model::Tf(t)) if !t.is_proper() => Err(improper(what, t.order(), crate::poly::degree(t.num()))),
            (Err(e), _) => Err(e.clone()),
        }
    };
    let (poles, zeros, dc_gain) = match model {
        Model::Tf(t) => (
            part(t.poles(), AnalysisMethod::PolynomialRoots),
            part(t.zeros(), AnalysisMethod::PolynomialRoots),
            part(Ok(Mat::from_fn(1, 1, |_, _| t.dc_gain())), AnalysisMethod::Evaluation),
        ),
        Model::Zpk(z) => (
            part(Ok(z.poles().to_vec()), AnalysisMethod::Given),
            part(Ok(z.zeros().to_vec()), AnalysisMethod::Given),
            part(
                needs_real("DC gain").and_then(super::dc_gain),
                AnalysisMethod::Evaluation,
            ),
        ),
        Model::Ss(s) => (
            part(s.poles(), AnalysisMethod::StateEigenvalues),
            part(super::zeros(s), AnalysisMethod::RosenbrockPencil),
            part(super::dc_gain(s), AnalysisMethod::Evaluation),
        ),
    };
    let stable = match model {
        Model::Tf(t) if domain == Domain::Continuous => match margins::routh_hurwitz_decision(t.den()) {
            Some(s) => part(Ok(s), AnalysisMethod::RouthHurwitz),
            None => stable_from_poles(&poles, domain),
        },
        _ => stable_from_poles(&poles, domain),
    };
    let controllability = part(
        needs_real("controllability").and_then(|s| super::ctrb_staircase(s, None)),
        AnalysisMethod::Staircase,
    );
    let observability = part(
        needs_real("observability").and_then(|s| super::obsv_staircase(s, None)),
        AnalysisMethod::Staircase,
    );
    let siso = n_inputs == 1 && n_outputs == 1;
    let step_info = if !siso {
        Err(siso_only("step characteristics", n_outputs, n_inputs))
    } else {
        let known_stable = stable.as_ref().ok().map(|s| s.value);
        part(
            needs_real("step characteristics").and_then(|s| {
                stepinfo::stepinfo_known_stability(s, &StepInfoOptions::default(), known_stable).map(|v| v[0][0])
            }),
            AnalysisMethod::Simulation,
        )
    };
    let margins = if !siso {
        Err(siso_only("margins", n_outputs, n_inputs))
    } else {
        let r = match model {
            Model::Tf(t) => margins::all_margins_tf(t),
            Model::Ss(s) => margins::all_margins(s),
            Model::Zpk(_) => needs_real("margins").and_then(margins::all_margins),
        };
        r.map(|all| {
            // MATLAB's choice, end points included (w = 0, the Nyquist frequency).
            let m = all.minimum_with_endpoints();
            Computed {
                value: m,
                method: match m.method {
                    margins::MarginMethod::Polynomial => AnalysisMethod::PolynomialMargins,
                    margins::MarginMethod::FrequencyGrid => AnalysisMethod::FrequencyGridMargins,
                },
            }
        })
    };
    ModelAnalysis {
        n_states,
        n_inputs,
        n_outputs,
        ts: domain.ts(),
        poles,
        zeros,
        dc_gain,
        stable,
        controllability,
        observability,
        step_info,
        margins,
    }
}

fn stable_from_poles(poles: &Part<Vec<C64>>, domain: Domain) -> Part<bool> {
    match poles {
        Ok(p) => {
            let tol = 1e3 * f64::EPSILON * p.value.iter().map(|z| z.norm()).fold(1.0, f64::max);
            Ok(Computed {
                value: p.value.iter().all(|&z| domain.is_stable_pole_tol(z, tol)),
                method: AnalysisMethod::PoleLocations,
            })
        }
        Err(e) => Err(e.clone()),
    }
}
