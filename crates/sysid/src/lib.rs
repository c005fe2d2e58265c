//! System identification for the CEFAS line (thesis chapter 3.2): identification data, input design,
//! preprocessing, continuous-time transfer-function estimation ([`tfest`](tfest::tfest): SRIVC + output-error
//! refinement), discrete ARX/OE, subspace identification (MOESP/N4SID), fit figures, comparison, residual
//! analysis, cross-validation and order sweeps.
//!
//! The signals are plain `Vec<f64>`; models are `cefas_lti` types ([`cefas_lti::Tf`], [`cefas_lti::Ss`]).
#![doc = include_str!("../README.md")]

pub mod arx;
pub mod compare;
pub mod data;
pub mod error;
pub mod fit;
#[cfg(test)]
mod fuzz;
pub mod input;
pub mod job;
pub mod lsq;
pub mod mimo;
pub mod n4sid;
pub mod oe;
pub mod preprocess;
pub mod sweep;
pub mod tfest;

pub use data::IdData;
pub use error::{Result, SysidError};
pub use fit::FitMetrics;
pub use tfest::{tfest, TfEstimate, TfestOptions};
