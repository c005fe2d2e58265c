//! # cefas-lti: linear time-invariant models and their mathematics
//!
//! The foundation of cefas: transfer functions ([`Tf`]), state-space models ([`Ss`]) and zero-pole-gain models
//! ([`Zpk`]) in continuous or discrete time ([`Domain`]); conversions; analysis (poles, zeros, controllability,
//! observability, PBH, Gramians, balanced truncation); discretization; time and frequency responses; matrix
//! equations (Lyapunov, Sylvester, Riccati); and the [`Plant`] trait every simulated system implements.
//!
//! Conventions follow MATLAB and python-control: polynomial coefficients in descending powers, matrices
//! row-major in files, negative feedback by default.
#![doc = include_str!("../README.md")]

pub mod analysis;
pub mod balance;
pub mod connect;
pub mod convert;
pub mod discretize;
pub mod domain;
pub mod error;
pub mod export;
#[cfg(test)]
mod fuzz;
mod hqr;
pub mod linalg;
pub mod matrix_eq;
pub mod model_file;
pub mod poly;
pub mod problem_file;
pub mod response;
pub mod ss;
pub mod system;
pub mod tf;
pub mod zpk;

/// Complex double, as used for poles, zeros and frequency responses.
pub type C64 = faer::c64;

pub use convert::Model;
pub use domain::Domain;
pub use error::{LtiError, Result};
pub use linalg::Mat;
pub use ss::Ss;
pub use system::{Plant, SsPlant};
pub use tf::Tf;
pub use zpk::Zpk;
