//! TD3 (Fujimoto, van Hoof & Meger 2018) as an option of the DDPG agent.
//!
//! Selecting [`Algorithm::Td3`](crate::ddpg::Algorithm::Td3) in [`DdpgParams`](crate::ddpg::DdpgParams) turns the
//! agent into TD3 with its three changes to DDPG:
//! 1. clipped double Q-learning: two critics; the target is $r + \gamma (1 - d) \min_i Q'_i(s', \tilde a)$;
//! 2. target policy smoothing: $\tilde a = \mu'(s') + \mathrm{clip}(\epsilon, -c, c)$, $\epsilon \sim \mathcal
//!    N(0, \sigma^2)$;
//! 3. delayed policy updates: the actor and the target networks are updated every `policy_delay` critic updates.
//!
//! This matches MATLAB's `rlTD3Agent` (two critics, `TargetPolicySmoothModel` Gaussian with standard deviation 0.2
//! and limits ±0.5, `PolicyUpdateFrequency` 2) and Stable-Baselines3's `TD3`.

use serde::{Deserialize, Serialize};

use crate::error::{Result, RlError};

/// TD3's extra parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Td3Params {
    /// Critic updates per actor (and target) update.
    pub policy_delay: usize,
    /// Standard deviation of the target smoothing noise (action units).
    pub target_noise_std: f64,
    /// Clip of the target smoothing noise.
    pub target_noise_clip: f64,
}

impl Default for Td3Params {
    fn default() -> Self {
        Td3Params {
            policy_delay: 2,
            target_noise_std: 0.2,
            target_noise_clip: 0.5,
        }
    }
}

impl Td3Params {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        if self.policy_delay == 0 {
            return Err(RlError::invalid(
                "Td3Params.policy_delay",
                self.policy_delay,
                "must be at least 1",
            ));
        }
        if !(self.target_noise_std >= 0.0 && self.target_noise_std.is_finite()) {
            return Err(RlError::invalid(
                "Td3Params.target_noise_std",
                self.target_noise_std,
                "must be non-negative",
            ));
        }
        if !(self.target_noise_clip >= 0.0) {
            return Err(RlError::invalid(
                "Td3Params.target_noise_clip",
                self.target_noise_clip,
                "must be non-negative",
            ));
        }
        Ok(())
    }
}
