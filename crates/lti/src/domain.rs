//! Time domain of a model: continuous time, or discrete time with a sample time.

use serde::{Deserialize, Serialize};

use crate::error::{LtiError, Result};

/// The time domain of an LTI model (ControlSystems.jl's `Continuous` / `Discrete(Ts)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum Domain {
    /// Continuous time, `s`-domain.
    #[default]
    Continuous,
    /// Discrete time with sample time `ts` seconds, `z`-domain.
    Discrete {
        /// Sample time in seconds, positive and finite.
        ts: f64,
    },
}

impl Domain {
    /// A discrete domain, validated (`ts > 0`, finite).
    pub fn discrete(ts: f64) -> Result<Self> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(LtiError::invalid(
                "ts",
                format!("sample time must be positive and finite, got {ts}"),
            ));
        }
        Ok(Domain::Discrete { ts })
    }
    /// From an optional sample time (`None` is continuous), as in the model file form.
    pub fn from_ts(ts: Option<f64>) -> Result<Self> {
        match ts {
            None => Ok(Domain::Continuous),
            Some(t) => Domain::discrete(t),
        }
    }
    /// The sample time, `None` for continuous.
    pub fn ts(&self) -> Option<f64> {
        match self {
            Domain::Continuous => None,
            Domain::Discrete { ts } => Some(*ts),
        }
    }
    /// Whether continuous.
    pub fn is_continuous(&self) -> bool {
        matches!(self, Domain::Continuous)
    }
    /// Whether discrete.
    pub fn is_discrete(&self) -> bool {
        !self.is_continuous()
    }
    /// Checks two domains are equal (same sample time within 1e-12 relative).
    pub fn check_same(&self, other: &Domain) -> Result<()> {
        match (self, other) {
            (Domain::Continuous, Domain::Continuous) => Ok(()),
            (Domain::Discrete { ts: a }, Domain::Discrete { ts: b })
                if (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) =>
            {
                Ok(())
            }
            _ => Err(LtiError::Incompatible(format!("domains differ: {self:?} vs {other:?}"))),
        }
    }
    /// Whether a pole is stable with a margin: `Re p < -tol` (continuous) or `|p| < 1 - tol` (discrete).
    pub fn is_stable_pole_tol(&self, p: crate::C64, tol: f64) -> bool {
        match self {
            Domain::Continuous => p.re < -tol,
            Domain::Discrete { .. } => p.norm() < 1.0 - tol,
        }
    }
    /// Whether a pole `p` is stable in this domain (Re p < 0, or |p| < 1).
    pub fn is_stable_pole(&self, p: crate::C64) -> bool {
        match self {
            Domain::Continuous => p.re < 0.0,
            Domain::Discrete { .. } => p.norm() < 1.0,
        }
    }
}
