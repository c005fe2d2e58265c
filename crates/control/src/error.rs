//! Errors of `cefas-control`.
//!
//! Every fallible function returns [`Result<T>`](crate::error::Result). Variants carry the field and value that
//! were rejected, or the figures of a numerical failure.

use cefas_lti::LtiError;
use thiserror::Error;

/// Everything that can go wrong in `cefas-control`.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// A parameter is outside its admissible range.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidParameter {
        /// Which field or argument.
        field: String,
        /// The rejected value, as written.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A vector or model has the wrong size.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument.
        what: String,
        /// Expected size.
        expected: usize,
        /// Found size.
        found: usize,
    },
    /// A form conversion does not exist for these gains (e.g. a series form needs real controller zeros).
    #[error("cannot convert to the {form} form: {reason}")]
    NoConversion {
        /// The target form.
        form: String,
        /// Why, with the figures.
        reason: String,
    },
    /// No stabilizing controller of the requested type was found.
    #[error(
        "no stabilizing {controller} controller found: {reason} (open-loop RHP poles {open_loop_rhp_poles}, \
         best candidate: {best_closed_loop_rhp_poles} closed-loop RHP poles, {encirclements} net \
         counter-clockwise encirclements of -1)"
    )]
    NoStabilizingController {
        /// The controller type (P, PI, ...).
        controller: String,
        /// Explanation in words with figures.
        reason: String,
        /// Number of open-loop poles in the closed right half-plane (Nyquist's P).
        open_loop_rhp_poles: usize,
        /// Closed-loop RHP poles of the best candidate examined (Nyquist's Z).
        best_closed_loop_rhp_poles: usize,
        /// Net counter-clockwise encirclements of -1 by the best candidate's Nyquist curve (N = P - Z).
        encirclements: i64,
    },
    /// A numerical method failed to converge.
    #[error("{method} did not converge after {iterations} iterations (residual {residual:.3e})")]
    NotConverged {
        /// The method.
        method: String,
        /// Iterations done.
        iterations: usize,
        /// Final residual.
        residual: f64,
    },
    /// A reference profile file could not be read or parsed.
    #[error("reference profile {path}: {reason}")]
    Profile {
        /// The file.
        path: String,
        /// What is wrong (line number included where known).
        reason: String,
    },
    /// A discrete model's sample time differs from the one asked of the controller (MPC).
    #[error("the model's sample time {model} s differs from the controller's {requested} s")]
    SampleTimeMismatch {
        /// The model's sample time.
        model: f64,
        /// The requested controller sample time.
        requested: f64,
    },
    /// The disturbance-augmented model of an MPC is not detectable (Pannocchia & Rawlings 2003, lemma 1): the
    /// disturbances cannot all be estimated, so offset-free tracking is not possible with this model.
    #[error(
        "the disturbance model is not detectable: rank [[I - A, -Bd], [C, Cd]] = {rank} < nx + nd = {required} \
         (an output disturbance model on an integrating plant, or more disturbances than outputs?)"
    )]
    DisturbanceNotDetectable {
        /// The rank found.
        rank: usize,
        /// The rank needed, `nx + nd`.
        required: usize,
    },
    /// An optimization solver could not be set up.
    #[error("{solver}: {reason}")]
    Solver {
        /// The solver.
        solver: String,
        /// Its message.
        reason: String,
    },
    /// An error of the LTI core.
    #[error(transparent)]
    Lti(#[from] LtiError),
}

/// Result alias of `cefas-control`.
pub type Result<T> = std::result::Result<T, ControlError>;

impl ControlError {
    /// Convenience constructor for [`ControlError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        ControlError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Checks that a value is finite, naming the field otherwise.
pub fn check_finite(field: &str, x: f64) -> Result<()> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ControlError::invalid(field, x, "must be finite"))
    }
}
