//! Errors of `cefas-sysid`.
//!
//! Every fallible function returns [`Result<T>`](crate::Result). Variants carry the structured facts a user needs:
//! the row and column of a bad cell, the parameter and its value, the residual of a failed fit.

use thiserror::Error;

/// Everything that can go wrong in `cefas-sysid`.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SysidError {
    /// A file could not be read or written.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system or parser said.
        reason: String,
    },
    /// A data cell is bad (non-numeric, NaN, missing). Rows and columns are 1-based as in a spreadsheet, rows
    /// counted in the file including the header.
    #[error("row {row}, column {column}: {reason}")]
    Cell {
        /// 1-based line of the file.
        row: usize,
        /// Column name (or 1-based index when there is no header).
        column: String,
        /// What is wrong.
        reason: String,
    },
    /// A row has the wrong number of fields.
    #[error("row {row}: expected {expected} fields, found {found}")]
    RaggedRow {
        /// 1-based line of the file.
        row: usize,
        /// Number of fields of the header/first row.
        expected: usize,
        /// Fields on this row.
        found: usize,
    },
    /// The time column is not uniformly spaced.
    #[error("row {row}, column {column}: non-uniform time step {step} (expected {expected})")]
    NonUniformTime {
        /// 1-based line of the file.
        row: usize,
        /// Time column name.
        column: String,
        /// The step found.
        step: f64,
        /// The step of the first interval.
        expected: f64,
    },
    /// A column asked for does not exist.
    #[error("no column {name:?} (available: {available})")]
    NoColumn {
        /// What was asked for.
        name: String,
        /// The columns there are.
        available: String,
    },
    /// A parameter is outside its admissible range.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidParam {
        /// Which parameter (field name).
        field: String,
        /// Its value, printed.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// Sizes do not agree.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    Dimension {
        /// Which argument.
        what: String,
        /// Expected size.
        expected: usize,
        /// Found size.
        found: usize,
    },
    /// Too few samples for the requested model.
    #[error("{what}: needs at least {needed} samples, has {found}")]
    TooFewSamples {
        /// The method.
        what: String,
        /// Samples needed.
        needed: usize,
        /// Samples available.
        found: usize,
    },
    /// An iterative method did not converge.
    #[error("{method} did not converge after {iterations} iterations (cost {cost:.4e})")]
    NotConverged {
        /// The method.
        method: String,
        /// Iterations done.
        iterations: usize,
        /// Final cost.
        cost: f64,
    },
    /// A numerical step failed (singular regression, non-finite simulation), with figures.
    #[error("numerical failure in {what}: {detail}")]
    Numerical {
        /// Where.
        what: String,
        /// Figures (condition, residual).
        detail: String,
    },
    /// A channel of the data is constant: it carries no information about the dynamics, so no model is
    /// identified from it.
    #[error("{channel} is constant ({value}): constant data carries no information about the dynamics")]
    ConstantChannel {
        /// Which channel (`input NAME` or `output NAME`).
        channel: String,
        /// Its value.
        value: f64,
    },
    /// An error from the LTI core.
    #[error(transparent)]
    Lti(#[from] cefas_lti::LtiError),
}

/// Result alias of `cefas-sysid`.
pub type Result<T> = std::result::Result<T, SysidError>;

impl SysidError {
    /// Convenience constructor for [`SysidError::InvalidParam`].
    pub fn param(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        SysidError::InvalidParam {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Whether the error is about what the user gave (a file, a column, a parameter, the data itself) rather
    /// than a numerical failure: command lines report these with exit code 2.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            SysidError::Io { .. }
                | SysidError::Cell { .. }
                | SysidError::RaggedRow { .. }
                | SysidError::NonUniformTime { .. }
                | SysidError::NoColumn { .. }
                | SysidError::InvalidParam { .. }
                | SysidError::Dimension { .. }
                | SysidError::TooFewSamples { .. }
                | SysidError::ConstantChannel { .. }
        )
    }

    /// Convenience constructor for [`SysidError::Numerical`].
    pub fn numerical(what: &str, detail: impl Into<String>) -> Self {
        SysidError::Numerical {
            what: what.into(),
            detail: detail.into(),
        }
    }
}
