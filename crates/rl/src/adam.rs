//! Adam (Kingma & Ba 2015) over a flat parameter vector, with gradient clipping by L2 norm.
//!
//! With gradient $g_t$: $m_t = \beta_1 m_{t-1} + (1-\beta_1) g_t$, $v_t = \beta_2 v_{t-1} + (1-\beta_2) g_t^2$,
//! $\theta_t = \theta_{t-1} - \alpha \hat m_t / (\sqrt{\hat v_t} + \epsilon)$ with the bias corrections
//! $\hat m_t = m_t / (1-\beta_1^t)$, $\hat v_t = v_t / (1-\beta_2^t)$. Defaults are MATLAB's
//! (`GradientDecayFactor` 0.9, `SquaredGradientDecayFactor` 0.999, `Epsilon` 1e-8).
//!
//! Clipping follows MATLAB's `GradientThresholdMethod = "l2norm"`: each learnable tensor (a layer's weights, a
//! layer's biases) whose gradient has an L2 norm above the threshold is rescaled to that norm;
//! [`ClipMode::Global`] rescales the whole gradient instead (PyTorch's `clip_grad_norm_`).

use serde::{Deserialize, Serialize};

use crate::error::{Result, RlError};
use crate::mlp::Dense;

/// Adam's hyperparameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdamParams {
    /// Learning rate α.
    pub learning_rate: f64,
    /// β₁.
    pub beta1: f64,
    /// β₂.
    pub beta2: f64,
    /// ε.
    pub epsilon: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        AdamParams {
            learning_rate: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
        }
    }
}

impl AdamParams {
    /// Checks the ranges; `what` names the struct field in errors.
    pub fn validate(&self, what: &str) -> Result<()> {
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(RlError::invalid(
                &format!("{what}.learning_rate"),
                self.learning_rate,
                "must be positive",
            ));
        }
        for (n, b) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            if !(0.0..1.0).contains(&b) {
                return Err(RlError::invalid(&format!("{what}.{n}"), b, "must be in [0, 1)"));
            }
        }
        if !(self.epsilon > 0.0) {
            return Err(RlError::invalid(
                &format!("{what}.epsilon"),
                self.epsilon,
                "must be positive",
            ));
        }
        Ok(())
    }
}

/// Adam's state for one parameter vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Hyperparameters.
    pub params: AdamParams,
    /// First moments.
    pub m: Vec<f64>,
    /// Second moments.
    pub v: Vec<f64>,
    /// Steps taken.
    pub t: u64,
}

impl Adam {
    /// Zero moments for `n` parameters.
    pub fn new(params: AdamParams, n: usize) -> Self {
        Adam {
            params,
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }
    /// One step: `p ← p − α m̂ / (√v̂ + ε)`.
    pub fn step(&mut self, p: &mut [f64], g: &[f64]) {
        self.t += 1;
        let AdamParams {
            learning_rate: lr,
            beta1: b1,
            beta2: b2,
            epsilon: eps,
        } = self.params;
        let c1 = 1.0 - b1.powi(self.t.min(i32::MAX as u64) as i32);
        let c2 = 1.0 - b2.powi(self.t.min(i32::MAX as u64) as i32);
        for i in 0..p.len() {
            let gi = g[i];
            self.m[i] = b1 * self.m[i] + (1.0 - b1) * gi;
            self.v[i] = b2 * self.v[i] + (1.0 - b2) * gi * gi;
            let mh = self.m[i] / c1;
            let vh = self.v[i] / c2;
            p[i] -= lr * mh / (vh.sqrt() + eps);
        }
    }
}

/// How gradients are clipped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClipMode {
    /// Each weight matrix and bias vector separately (MATLAB's `"l2norm"`).
    PerTensor,
    /// The whole gradient at once (MATLAB's `"global-l2norm"`).
    Global,
}

/// Rescales gradients whose L2 norm exceeds `threshold` (no-op for an infinite threshold); returns the norm of
/// the whole gradient before clipping.
pub fn clip_gradients(g: &mut [f64], layers: &[Dense], threshold: f64, mode: ClipMode) -> f64 {
    let total = g.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !threshold.is_finite() {
        return total;
    }
    match mode {
        ClipMode::Global => {
            if total > threshold {
                let s = threshold / total;
                g.iter_mut().for_each(|x| *x *= s);
            }
        }
        ClipMode::PerTensor => {
            for l in layers {
                for r in [l.weights(), l.biases()] {
                    let seg = &mut g[r];
                    let n = seg.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if n > threshold {
                        let s = threshold / n;
                        seg.iter_mut().for_each(|x| *x *= s);
                    }
                }
            }
        }
    }
    total
}
