//! Exploration noise: Ornstein-Uhlenbeck with MATLAB's parameterization, and Gaussian.
//!
//! MATLAB's `rlDDPGAgentOptions.NoiseOptions` (Ornstein-Uhlenbeck) advances, at each agent step of sample time
//! $T_s$,
//!
//! $$ x_{k+1} = x_k + \theta(\mu - x_k) T_s + \sigma_k \, n_k \sqrt{T_s}, \qquad n_k \sim \mathcal N(0, 1), $$
//!
//! with `MeanAttractionConstant` θ = 0.15, `Mean` μ = 0, `StandardDeviation` σ = 0.3 (called `Variance` before
//! R2021a), `StandardDeviationDecayRate` $\sigma_{k+1} = \max(\sigma_k (1 - \text{rate}), \sigma_{\min})$,
//! and initial value 0. The stationary variance of this recursion is
//! $\sigma^2 T_s / (1 - (1 - \theta T_s)^2) \approx \sigma^2 / (2\theta)$ and its lag-one autocorrelation is
//! $1 - \theta T_s$.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::{Result, RlError};

/// Ornstein-Uhlenbeck parameters (MATLAB names and defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OuParams {
    /// μ.
    pub mean: f64,
    /// θ (`MeanAttractionConstant`), 1/s.
    pub mean_attraction: f64,
    /// σ (`StandardDeviation`).
    pub std_dev: f64,
    /// Per-step decay of σ (`StandardDeviationDecayRate`).
    pub std_dev_decay: f64,
    /// Floor of σ (`StandardDeviationMin`).
    pub std_dev_min: f64,
    /// Sample time Tₛ in seconds.
    pub sample_time: f64,
}

impl Default for OuParams {
    fn default() -> Self {
        OuParams {
            mean: 0.0,
            mean_attraction: 0.15,
            std_dev: 0.3,
            std_dev_decay: 0.0,
            std_dev_min: 0.0,
            sample_time: 0.1,
        }
    }
}

impl OuParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |f: &str, v: f64, why: &str| Err(RlError::invalid(&format!("OuParams.{f}"), v, why));
        if !self.mean.is_finite() {
            return bad("mean", self.mean, "must be finite");
        }
        if !(self.mean_attraction >= 0.0 && self.mean_attraction * self.sample_time <= 1.0) {
            return bad("mean_attraction", self.mean_attraction, "must be in [0, 1/sample_time]");
        }
        if !(self.std_dev >= 0.0 && self.std_dev.is_finite()) {
            return bad("std_dev", self.std_dev, "must be non-negative");
        }
        if !(0.0..=1.0).contains(&self.std_dev_decay) {
            return bad("std_dev_decay", self.std_dev_decay, "must be in [0, 1]");
        }
        if !(self.std_dev_min >= 0.0) {
            return bad("std_dev_min", self.std_dev_min, "must be non-negative");
        }
        if !(self.sample_time > 0.0 && self.sample_time.is_finite()) {
            return bad("sample_time", self.sample_time, "must be positive");
        }
        Ok(())
    }
    /// Stationary variance of the recursion (for σ without decay).
    pub fn stationary_variance(&self) -> f64 {
        let a = 1.0 - self.mean_attraction * self.sample_time;
        self.std_dev * self.std_dev * self.sample_time / (1.0 - a * a)
    }
}

/// Ornstein-Uhlenbeck noise for `n` action channels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OuNoise {
    /// Parameters.
    pub params: OuParams,
    /// Current value.
    pub x: Vec<f64>,
    /// Current σ (after decay).
    pub std_dev: f64,
}

impl OuNoise {
    /// Noise at its initial value 0.
    pub fn new(params: OuParams, n: usize) -> Result<Self> {
        params.validate()?;
        Ok(OuNoise {
            params,
            x: vec![0.0; n],
            std_dev: params.std_dev,
        })
    }
    /// Back to the initial value (σ keeps its decayed value, as in MATLAB across episodes).
    pub fn reset(&mut self) {
        self.x.iter_mut().for_each(|x| *x = 0.0);
    }
    /// Advances one step and returns the new values.
    pub fn sample<R: Rng + ?Sized>(&mut self, rng: &mut R) -> &[f64] {
        let p = self.params;
        let sq = p.sample_time.sqrt();
        for x in &mut self.x {
            let n: f64 = rng.sample(StandardNormal);
            *x += p.mean_attraction * (p.mean - *x) * p.sample_time + self.std_dev * n * sq;
        }
        self.std_dev = (self.std_dev * (1.0 - p.std_dev_decay)).max(p.std_dev_min);
        &self.x
    }
}

/// Independent Gaussian noise `N(0, std²)`, optionally clipped to `±clip` (TD3's target smoothing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaussianNoise {
    /// Standard deviation.
    pub std_dev: f64,
    /// Clip bound (infinite for none).
    pub clip: f64,
}

impl GaussianNoise {
    /// One draw.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let n: f64 = rng.sample(StandardNormal);
        (self.std_dev * n).clamp(-self.clip, self.clip)
    }
}
