//! # cefas-control: controllers and the closed-loop simulator
//!
//! PID (forms, discrete runtime with anti-windup, automatic tuning), LQR/Kalman/LQG/LQI, and a sampled-data
//! closed-loop simulator that runs any [`Controller`] on any [`cefas_lti::Plant`].

pub mod controller;
pub mod error;
pub mod kalman;
pub mod lqg;
pub mod lqr;
pub mod metrics;
pub mod mpc;
pub mod pid;
pub mod pidtune;
pub mod reference;
pub mod sim;

pub use controller::Controller;
pub use error::{ControlError, Result};
pub use mpc::{Mpc, MpcDesign, MpcDisturbanceModel, MpcParams, MpcSolveInfo, MpcStatus};
pub use pid::{AntiWindup, DiscretePid, DiscretePidParams, Discretization, PidGains};
pub use pidtune::{pidtune, PidType, TuneOptions, TuneResult};
pub use reference::Reference;
pub use sim::{simulate, SimOptions, SimResult};
