//! Errors of the RL crate.

use thiserror::Error;

/// Everything that can go wrong in `cefas-rl`.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RlError {
    /// A parameter is outside its admissible range.
    #[error("invalid parameter {field} = {value}: {reason}")]
    InvalidParameter {
        /// The field, with its struct (e.g. `DdpgParams.minibatch`).
        field: String,
        /// The offending value, as text.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A slice has the wrong length.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument.
        what: String,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// A value became NaN or infinite during training or simulation.
    #[error("non-finite value {value} in {what}")]
    NonFinite {
        /// Where.
        what: String,
        /// The value.
        value: f64,
    },
    /// The plant failed to advance.
    #[error("plant: {0}")]
    Plant(#[from] cefas_lti::LtiError),
    /// The closed loop of `cefas-control` refused or failed a rollout.
    #[error("closed loop: {0}")]
    Loop(#[from] cefas_control::ControlError),
    /// A checkpoint file is unreadable or belongs to another configuration.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("io on {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl RlError {
    /// Shorthand for [`RlError::InvalidParameter`].
    pub fn invalid(field: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        RlError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
    /// Shorthand for [`RlError::DimensionMismatch`].
    pub fn dim(what: &str, expected: usize, found: usize) -> Self {
        RlError::DimensionMismatch {
            what: what.into(),
            expected,
            found,
        }
    }
    /// Shorthand for [`RlError::Io`].
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        RlError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}

/// Result with [`RlError`].
pub type Result<T> = std::result::Result<T, RlError>;
