//! # cefas-control: controllers and the closed-loop simulator
//!
//! PID (forms, discrete runtime with anti-windup, automatic tuning), LQR/Kalman/LQG/LQI, and a sampled-data
//! closed-loop simulator that runs any [`Controller`] on any [`cefas_lti::Plant`].

pub mod controller;
pub mod kalman;
pub mod lqg;
pub mod lqr;

pub use controller::Controller;
