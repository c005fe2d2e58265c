//! [`MpcParams`]: horizons, weights, limits, disturbance model, estimator and solver settings, with documented
//! defaults (those of MATLAB's MPC Toolbox where it has one) and a one-time validation against the model's
//! dimensions.

use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};

/// The unmeasured-disturbance model augmented to the plant model for offset-free tracking (Pannocchia &
/// Rawlings 2003, Muske & Badgwell 2002):
///
/// ```text
/// x[k+1] = A x[k] + B u[k] + Bd d[k],   d[k+1] = d[k],   y[k] = C x[k] + Cd d[k]
/// ```
///
/// Offset-free tracking of all `ny` outputs needs `nd = ny` disturbances and the augmented pair detectable:
/// `rank [[I - A, -Bd], [C, Cd]] = nx + nd` (Pannocchia & Rawlings 2003, lemma 1 and corollary 1), which
/// [`crate::mpc::MpcDesign::new`] checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MpcDisturbanceModel {
    /// Constant output disturbance, `Bd = 0`, `Cd = I` (`nd = ny`): the "DMC" model, MATLAB's default for
    /// stable plants. Not detectable when the plant has an integrator (an eigenvalue of `A` at 1).
    #[default]
    Output,
    /// Constant input disturbance, `Bd = B`, `Cd = 0` (`nd = nu`; offset-free needs `nu = ny`). Works for
    /// integrating plants and rejects load disturbances faster.
    Input,
    /// No disturbance model (`nd = 0`): nominal MPC, with an offset under model mismatch.
    None,
    /// User matrices, row-major: `bd` is `nx x nd`, `cd` is `ny x nd`.
    Custom {
        /// `Bd` rows (`nx` rows of `nd` entries).
        bd: Vec<Vec<f64>>,
        /// `Cd` rows (`ny` rows of `nd` entries).
        cd: Vec<Vec<f64>>,
    },
}

/// How the MPC's QP is formed ([`crate::mpc::design`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MpcQpForm {
    /// Moves, predicted states and slacks as variables, the model as equality rows (banded KKT matrix): the
    /// better choice for long control horizons (on the benchmark model, Nc = 20: 9-19 ms against 14-16 ms per
    /// sample on the loaded machine).
    Sparse,
    /// Moves and slacks only, the states eliminated through the prediction matrices (Maciejowski 2002, §3.1):
    /// fewer, denser rows; the default, much smaller for short control horizons (benchmark, Nc = 5: about 3 ms
    /// against 7.6 ms per sample for the sparse form on the loaded machine).
    #[default]
    Condensed,
}

/// Settings of a linear MPC (see [`crate::mpc`] for the problem solved).
///
/// Vectors indexed by input (`nu` entries) or output (`ny` entries) may be left empty to take the default for
/// every channel. Limits may be `±inf` (no limit); an absent limit adds no constraint row to the QP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcParams {
    /// Controller sample time in seconds. `None` (default): the model's own sample time (a continuous model
    /// then needs one). A continuous model is discretized with a zero-order hold at this sample time; a discrete
    /// model must have this sample time.
    pub ts: Option<f64>,
    /// Prediction horizon `Np` in samples (default 10, MATLAB's).
    pub prediction_horizon: usize,
    /// Control horizon `Nc <= Np` in samples (default 2, MATLAB's): the input moves at the first `Nc` samples
    /// and is held from `Nc - 1` to the end of the prediction horizon.
    pub control_horizon: usize,
    /// Diagonal output weights `Q_y` (default 1 for every output).
    pub output_weight: Vec<f64>,
    /// Diagonal input weights `R_u` on `u - u_s`, the deviation from the steady-state target (default 0).
    pub input_weight: Vec<f64>,
    /// Diagonal input-rate weights `S` on `Δu[k] = u[k] - u[k-1]` (default 0.1, MATLAB's).
    pub input_rate_weight: Vec<f64>,
    /// Hard lower input limits (default none).
    pub u_min: Vec<f64>,
    /// Hard upper input limits (default none).
    pub u_max: Vec<f64>,
    /// Hard lower input-rate limits per sample, `<= 0` (default none).
    pub du_min: Vec<f64>,
    /// Hard upper input-rate limits per sample, `>= 0` (default none).
    pub du_max: Vec<f64>,
    /// Soft lower output limits (default none), relaxed through a slack when they cannot hold.
    pub y_min: Vec<f64>,
    /// Soft upper output limits (default none).
    pub y_max: Vec<f64>,
    /// Weight `ρ₁` of the L1 (exact) slack penalty (default 1e5). The soft limits hold whenever they can as long
    /// as `ρ₁` exceeds the largest Lagrange multiplier of the output limits in the hard-constrained problem
    /// (Kerrigan & Maciejowski 2000).
    pub slack_l1_weight: f64,
    /// Weight `ρ₂ >= 0` of the quadratic slack penalty (default 0).
    pub slack_l2_weight: f64,
    /// Disturbance model for offset-free tracking (default [`MpcDisturbanceModel::Output`]).
    pub disturbance_model: MpcDisturbanceModel,
    /// Variance of the white process noise on each plant state, for the Kalman filter (default 1e-4).
    pub estimator_state_variance: f64,
    /// Variance of the white noise driving each integrated disturbance (default 1).
    pub estimator_disturbance_variance: f64,
    /// Variance of the measurement noise on each output (default 1).
    pub estimator_measurement_variance: f64,
    /// The input assumed applied before the first sample, `u[-1]`, for the first rate limit and rate weight
    /// (default 0 for every input).
    pub u_initial: Vec<f64>,
    /// How the QP is formed (default [`MpcQpForm::Condensed`]).
    pub qp_form: MpcQpForm,
    /// Iteration limit of the QP solver (default 50).
    pub max_iter: u32,
    /// Tolerance of the QP solver: duality gap (absolute and relative) and feasibility (default 1e-8,
    /// Clarabel's own).
    pub tolerance: f64,
    /// Iterative refinement of every KKT solve inside the interior-point method (Clarabel's
    /// `iterative_refinement_enable`). Default `false`: each sample is solved without it, and only a sample
    /// whose QP does not end `Solved` is solved again with it ([`crate::mpc::MpcSolveInfo::refined`]). The
    /// termination test of the interior-point method uses the unregularized data either way, so a `Solved`
    /// status means the same tolerance; refinement only corrects the search directions for the static
    /// regularization (`1e-8`) of the KKT matrix, which on the condensed MPC QPs measured here changed the
    /// iteration counts by less than 1 % while taking 35-45 % of the solve time (docs/benchmarks.md, "MPC").
    /// `true`: every solve refines (Clarabel's default).
    pub iterative_refinement: bool,
}

impl Default for MpcParams {
    fn default() -> Self {
        MpcParams {
            ts: None,
            prediction_horizon: 10,
            control_horizon: 2,
            output_weight: vec![],
            input_weight: vec![],
            input_rate_weight: vec![],
            u_min: vec![],
            u_max: vec![],
            du_min: vec![],
            du_max: vec![],
            y_min: vec![],
            y_max: vec![],
            slack_l1_weight: 1e5,
            slack_l2_weight: 0.0,
            disturbance_model: MpcDisturbanceModel::Output,
            estimator_state_variance: 1e-4,
            estimator_disturbance_variance: 1.0,
            estimator_measurement_variance: 1.0,
            u_initial: vec![],
            qp_form: MpcQpForm::Condensed,
            max_iter: 50,
            tolerance: 1e-8,
            iterative_refinement: false,
        }
    }
}

/// The parameters with every per-channel vector expanded to its full length (defaults filled in).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Expanded {
    pub qy: Vec<f64>,
    pub ru: Vec<f64>,
    pub s: Vec<f64>,
    pub u_min: Vec<f64>,
    pub u_max: Vec<f64>,
    pub du_min: Vec<f64>,
    pub du_max: Vec<f64>,
    pub y_min: Vec<f64>,
    pub y_max: Vec<f64>,
    pub u_initial: Vec<f64>,
}

fn expand(field: &str, v: &[f64], n: usize, default: f64) -> Result<Vec<f64>> {
    match v.len() {
        0 => Ok(vec![default; n]),
        l if l == n => Ok(v.to_vec()),
        l => Err(ControlError::DimensionMismatch {
            what: field.into(),
            expected: n,
            found: l,
        }),
    }
}

fn weight(field: &str, v: &[f64]) -> Result<()> {
    for (i, &w) in v.iter().enumerate() {
        if !(w.is_finite() && w >= 0.0) {
            return Err(ControlError::invalid(
                format!("{field}[{i}]"),
                w,
                "must be finite and >= 0",
            ));
        }
    }
    Ok(())
}

fn no_nan(field: &str, v: &[f64]) -> Result<()> {
    for (i, &x) in v.iter().enumerate() {
        if x.is_nan() {
            return Err(ControlError::invalid(format!("{field}[{i}]"), x, "must not be NaN"));
        }
    }
    Ok(())
}

fn pair(lo_name: &str, lo: &[f64], hi_name: &str, hi: &[f64]) -> Result<()> {
    no_nan(lo_name, lo)?;
    no_nan(hi_name, hi)?;
    for i in 0..lo.len() {
        if lo[i] == f64::INFINITY {
            return Err(ControlError::invalid(
                format!("{lo_name}[{i}]"),
                lo[i],
                "a lower limit cannot be +inf",
            ));
        }
        if hi[i] == f64::NEG_INFINITY {
            return Err(ControlError::invalid(
                format!("{hi_name}[{i}]"),
                hi[i],
                "an upper limit cannot be -inf",
            ));
        }
        if lo[i] > hi[i] {
            return Err(ControlError::invalid(
                format!("{lo_name}[{i}]"),
                lo[i],
                format!("exceeds {hi_name}[{i}] = {}", hi[i]),
            ));
        }
    }
    Ok(())
}

impl MpcParams {
    /// Checks every field against the model's `nu` inputs and `ny` outputs; returns the first invalid field as
    /// [`ControlError::InvalidParameter`] (or [`ControlError::DimensionMismatch`] for a vector of the wrong
    /// length), naming it.
    pub fn validate(&self, nu: usize, ny: usize) -> Result<()> {
        self.expanded(nu, ny).map(|_| ())
    }

    pub(crate) fn expanded(&self, nu: usize, ny: usize) -> Result<Expanded> {
        if let Some(ts) = self.ts {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(ControlError::invalid(
                    "ts",
                    ts,
                    "must be a positive, finite sample time",
                ));
            }
        }
        if self.prediction_horizon == 0 {
            return Err(ControlError::invalid("prediction_horizon", 0, "must be >= 1"));
        }
        if self.prediction_horizon > 10_000 {
            return Err(ControlError::invalid(
                "prediction_horizon",
                self.prediction_horizon,
                "must be <= 10000",
            ));
        }
        if self.control_horizon == 0 || self.control_horizon > self.prediction_horizon {
            return Err(ControlError::invalid(
                "control_horizon",
                self.control_horizon,
                format!("must be in 1..=prediction_horizon ({})", self.prediction_horizon),
            ));
        }
        let e = Expanded {
            qy: expand("output_weight", &self.output_weight, ny, 1.0)?,
            ru: expand("input_weight", &self.input_weight, nu, 0.0)?,
            s: expand("input_rate_weight", &self.input_rate_weight, nu, 0.1)?,
            u_min: expand("u_min", &self.u_min, nu, f64::NEG_INFINITY)?,
            u_max: expand("u_max", &self.u_max, nu, f64::INFINITY)?,
            du_min: expand("du_min", &self.du_min, nu, f64::NEG_INFINITY)?,
            du_max: expand("du_max", &self.du_max, nu, f64::INFINITY)?,
            y_min: expand("y_min", &self.y_min, ny, f64::NEG_INFINITY)?,
            y_max: expand("y_max", &self.y_max, ny, f64::INFINITY)?,
            u_initial: expand("u_initial", &self.u_initial, nu, 0.0)?,
        };
        weight("output_weight", &e.qy)?;
        weight("input_weight", &e.ru)?;
        weight("input_rate_weight", &e.s)?;
        pair("u_min", &e.u_min, "u_max", &e.u_max)?;
        pair("du_min", &e.du_min, "du_max", &e.du_max)?;
        pair("y_min", &e.y_min, "y_max", &e.y_max)?;
        for i in 0..nu {
            if e.du_min[i] > 0.0 {
                return Err(ControlError::invalid(
                    format!("du_min[{i}]"),
                    e.du_min[i],
                    "must be <= 0 (holding the input must stay admissible)",
                ));
            }
            if e.du_max[i] < 0.0 {
                return Err(ControlError::invalid(
                    format!("du_max[{i}]"),
                    e.du_max[i],
                    "must be >= 0 (holding the input must stay admissible)",
                ));
            }
        }
        for (i, &u) in e.u_initial.iter().enumerate() {
            if !u.is_finite() {
                return Err(ControlError::invalid(format!("u_initial[{i}]"), u, "must be finite"));
            }
        }
        let soft = e.y_min.iter().chain(&e.y_max).any(|v| v.is_finite());
        if !(self.slack_l1_weight.is_finite() && self.slack_l1_weight >= 0.0) {
            return Err(ControlError::invalid(
                "slack_l1_weight",
                self.slack_l1_weight,
                "must be finite and >= 0",
            ));
        }
        if !(self.slack_l2_weight.is_finite() && self.slack_l2_weight >= 0.0) {
            return Err(ControlError::invalid(
                "slack_l2_weight",
                self.slack_l2_weight,
                "must be finite and >= 0",
            ));
        }
        if soft && self.slack_l1_weight == 0.0 && self.slack_l2_weight == 0.0 {
            return Err(ControlError::invalid(
                "slack_l1_weight",
                0.0,
                "soft output limits need a positive slack penalty (slack_l1_weight or slack_l2_weight)",
            ));
        }
        if !(self.estimator_state_variance.is_finite() && self.estimator_state_variance >= 0.0) {
            return Err(ControlError::invalid(
                "estimator_state_variance",
                self.estimator_state_variance,
                "must be finite and >= 0",
            ));
        }
        if !(self.estimator_disturbance_variance.is_finite() && self.estimator_disturbance_variance > 0.0) {
            return Err(ControlError::invalid(
                "estimator_disturbance_variance",
                self.estimator_disturbance_variance,
                "must be finite and > 0",
            ));
        }
        if !(self.estimator_measurement_variance.is_finite() && self.estimator_measurement_variance > 0.0) {
            return Err(ControlError::invalid(
                "estimator_measurement_variance",
                self.estimator_measurement_variance,
                "must be finite and > 0",
            ));
        }
        if self.max_iter == 0 {
            return Err(ControlError::invalid("max_iter", 0, "must be >= 1"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(ControlError::invalid("tolerance", self.tolerance, "must be in (0, 1)"));
        }
        Ok(e)
    }
}
