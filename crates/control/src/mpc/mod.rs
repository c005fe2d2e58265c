//! Constrained, offset-free linear model predictive control.
//!
//! At every sample `k` the controller solves, for the prediction horizon `Np` and the control horizon `Nc`,
//!
//! ```text
//! min  Σ_{i=1}^{Np} |ŷ_{k+i} - r|²_{Qy} + Σ_{i=0}^{Np-1} |u_{k+i} - u_s|²_{Ru} + Σ_{i=0}^{Nc-1} |Δu_{k+i}|²_S
//!      + ρ₁ Σ ε + ρ₂ |ε|²
//! s.t. x̂_{k+i+1} = A x̂_{k+i} + B u_{k+i} + Bd d̂_k,  ŷ_{k+i} = C x̂_{k+i} + Cd d̂_k,  u_{k+i} = u_{k+Nc-1} (i >= Nc)
//!      u_min <= u_{k+i} <= u_max,  du_min <= Δu_{k+i} <= du_max           (hard)
//!      y_min - ε <= ŷ_{k+i} <= y_max + ε,  ε >= 0                         (soft)
//! ```
//!
//! and applies the first move (receding horizon; Maciejowski 2002, *Predictive Control with Constraints*,
//! ch. 2-3; Rawlings, Mayne & Diehl 2017, *Model Predictive Control: Theory, Computation, and Design*, ch. 1-2).
//!
//! - **Offset-free tracking** (Pannocchia & Rawlings 2003, "Disturbance models for offset-free model-predictive
//!   control", AIChE J. 49(2); Muske & Badgwell 2002, "Disturbance modeling for offset-free linear model
//!   predictive control", J. Process Control 12): the model is augmented with `nd` integrated disturbances
//!   ([`MpcDisturbanceModel`]), estimated with a steady-state Kalman filter ([`crate::kalman::dlqe`]); the
//!   steady-state target `(x_s, u_s)` solves `(I - A) x_s - B u_s = Bd d̂`, `C x_s + Cd d̂ = r`
//!   ([`MpcDesign::target`]). With `nd = ny` and the augmented model detectable, a closed loop that settles does
//!   so with `y = r` whatever constant disturbance or model error caused the estimate `d̂`.
//! - **Soft output limits** use one slack per limited output with an exact L1 penalty `ρ₁` (Kerrigan &
//!   Maciejowski 2000, "Soft constraints and exact penalty functions in model predictive control"), so the
//!   QP is always feasible and the limits hold whenever they can; [`MpcSolveInfo::slack_max`] reports the
//!   relaxation.
//! - **The QP** is formed condensed (default) or sparse ([`MpcQpForm`], [`design`]) and solved by Clarabel
//!   ([`qp`]), set up once; every sample only `q` and `b` change.
//!
//! ```no_run
//! use cefas_control::mpc::{Mpc, MpcParams};
//! use cefas_control::Controller;
//! use cefas_lti::{linalg, Ss};
//!
//! let plant = Ss::new(linalg::diag(&[-1.0]), linalg::diag(&[1.0]), linalg::diag(&[1.0]), linalg::diag(&[0.0]))?;
//! let params = MpcParams { ts: Some(0.1), prediction_horizon: 20, u_max: vec![2.0], ..MpcParams::default() };
//! let mut mpc = Mpc::new(&plant, &params)?;
//! let mut u = [0.0];
//! mpc.update(0.0, &[1.0], &[0.0], &mut u);
//! println!("{:?} in {:.1} us", mpc.last_solve().status, 1e6 * mpc.last_solve().solve_time_s);
//! # Ok::<(), cefas_control::ControlError>(())
//! ```

pub mod design;
pub mod params;
pub mod qp;
pub mod runtime;

pub use design::{MpcCsc, MpcDesign, MpcQp};
pub use params::{MpcDisturbanceModel, MpcParams, MpcQpForm};
pub use runtime::{Mpc, MpcSolveInfo, MpcStatus};
