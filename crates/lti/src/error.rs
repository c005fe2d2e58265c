//! Errors of the LTI core.
//!
//! Every fallible function of `cefas-lti` returns [`Result<T>`](crate::Result). Variants carry the figures a
//! user needs to understand the failure: which field, which dimension, which residual.

use thiserror::Error;

/// Everything that can go wrong in `cefas-lti`.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum LtiError {
    /// A matrix or vector has the wrong size.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument or field.
        what: String,
        /// Expected dimension, in words (e.g. "3x3").
        expected: String,
        /// Found dimension.
        found: String,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value {value} in {what}")]
    NonFinite {
        /// Which argument or field (with index).
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A parameter is outside its admissible range.
    #[error("invalid {what}: {reason}")]
    Invalid {
        /// Which argument or field.
        what: String,
        /// Why it is rejected.
        reason: String,
    },
    /// Two models cannot be combined (different domains or sample times).
    #[error("incompatible models: {0}")]
    Incompatible(String),
    /// The operation is not defined for this model (e.g. margins of a MIMO model).
    #[error("unsupported: {0}")]
    Unsupported(String),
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
    /// A matrix is singular or too ill-conditioned for the requested operation.
    #[error("{what} is singular or ill-conditioned (reciprocal condition {rcond:.3e})")]
    Singular {
        /// Which matrix.
        what: String,
        /// Estimate of the reciprocal condition number.
        rcond: f64,
    },
    /// A matrix equation has no (stabilizing) solution.
    #[error("no stabilizing solution: {reason}")]
    NoSolution {
        /// Why, in words with figures.
        reason: String,
    },
    /// A decomposition of the linear-algebra backend failed.
    #[error("linear algebra failure in {0}")]
    LinAlg(String),
    /// A model file could not be parsed.
    #[error("model file: {0}")]
    Parse(String),
    /// A plant model failed while it was stepped (a refused bite, a closed gap, a melted strip...): the plant
    /// crate's typed error is kept as the source, so a caller can downcast it and read its figures.
    #[error("plant: {0}")]
    Plant(PlantFailure),
}

/// A plant's own error carried through the [`crate::Plant`] contract without flattening it to text.
///
/// `source()` (and [`PlantFailure::error`]) give the original typed error; two failures compare equal when
/// their messages do (so that [`LtiError`] stays `PartialEq`).
#[derive(Debug, Clone)]
pub struct PlantFailure(pub std::sync::Arc<dyn std::error::Error + Send + Sync + 'static>);

impl PlantFailure {
    /// Wraps a plant error.
    pub fn new(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        PlantFailure(std::sync::Arc::new(e))
    }
    /// The original error (downcast it to the plant crate's error type to read its fields).
    pub fn error(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        self.0.as_ref()
    }
}

impl std::fmt::Display for PlantFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for PlantFailure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(self.0.as_ref())
    }
}

impl PartialEq for PlantFailure {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}

/// Result alias of `cefas-lti`.
pub type Result<T> = std::result::Result<T, LtiError>;

impl LtiError {
    /// Convenience constructor for [`LtiError::DimensionMismatch`].
    pub fn dim(what: impl Into<String>, expected: impl ToString, found: impl ToString) -> Self {
        LtiError::DimensionMismatch {
            what: what.into(),
            expected: expected.to_string(),
            found: found.to_string(),
        }
    }
    /// Convenience constructor for [`LtiError::Invalid`].
    pub fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        LtiError::Invalid {
            what: what.into(),
            reason: reason.into(),
        }
    }
}

/// Checks that every value of a slice is finite; the error names `what[index]`.
pub fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    for (i, v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(LtiError::NonFinite {
                what: format!("{what}[{i}]"),
                value: *v,
            });
        }
    }
    Ok(())
}
