//! # cefas-control: controllers and the closed-loop simulator
//!
//! PID (forms, discrete runtime with anti-windup, automatic tuning), LQR/Kalman/LQG/LQI with the tracking-LQG
//! runtime, and the one sampled-data closed loop ([`simulate`]) that runs any [`Controller`] on any
//! [`cefas_lti::Plant`] and returns one trajectory type ([`SimResult`]) from which the error integrals and the
//! tracking figures ([`metrics`]) are computed. Each controller is a design and a runtime in one place:
//! [`pid`] + [`pidtune`], [`lqg`] (with [`lqg::runtime`]), [`mpc`] (constrained offset-free linear MPC).
#![doc = include_str!("../README.md")]

pub mod controller;
pub mod decouple;
pub mod design_file;
pub mod error;
pub mod kalman;
pub mod lqg;
pub mod lqr;
pub mod metrics;
pub mod mpc;
pub mod pid;
pub mod pidtune;
pub mod pidtune_report;
pub mod reference;
pub mod schedule;
pub mod sim;

pub use controller::Controller;
pub use error::{ControlError, Result};
pub use lqg::{LqgWeights, OperatingPoint, TrackingLqgController};
pub use metrics::{ErrorIntegrals, TrackingMetrics, TrackingSummary};
pub use mpc::{Mpc, MpcDesign, MpcDisturbanceModel, MpcParams, MpcSolveInfo, MpcStatus};
pub use pid::{AntiWindup, DiscretePid, DiscretePidParams, Discretization, PidGains};
pub use pidtune::{pidtune, PidType, TuneOptions, TuneResult};
pub use reference::Reference;
pub use sim::{simulate, SimOptions, SimResult};
