//! Goodness of fit with MATLAB's System Identification Toolbox definitions.
//!
//! For `N` samples, measured `y`, model output `ŷ`, error `e = y - ŷ` (single output) and `d` free model
//! parameters:
//! - fit (NRMSE, %): `100 (1 - ||y - ŷ||_2 / ||y - mean(y)||_2)` (`compare`, `goodnessOfFit(.., 'NRMSE')`);
//! - MSE: `(1/N) sum e^2`;
//! - loss `V = det((1/N) E E^T)` (the MSE for one output);
//! - FPE: `V (1 + d/N) / (1 - d/N)` (Akaike's final prediction error, MATLAB `fpe`);
//! - AIC (raw): `N ln V + 2 d + N (ny ln(2 pi) + 1)` (MATLAB `aic(sys)`);
//! - nAIC: `ln V + 2 d / N` (MATLAB `aic(sys, 'nAIC')`);
//! - AICc: `AIC + 2 d (d + 1) / (N - d - 1)`;
//! - BIC: `N ln V + N (ny ln(2 pi) + 1) + d ln N`.
//!
//! For multi-experiment data the sums run over all experiments.

use serde::Serialize;

/// Fit figures of one model on one data set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitMetrics {
    /// Fit in percent (NRMSE).
    pub fit: f64,
    /// Mean squared error.
    pub mse: f64,
    /// Akaike's final prediction error.
    pub fpe: f64,
    /// Raw Akaike information criterion.
    pub aic: f64,
    /// Normalized AIC.
    pub naic: f64,
    /// Small-sample corrected AIC.
    pub aicc: f64,
    /// Bayesian information criterion.
    pub bic: f64,
    /// Samples used.
    pub n: usize,
    /// Free parameters counted.
    pub n_params: usize,
}

/// Fit percentage `100 (1 - ||y - yhat|| / ||y - mean(y)||)` over several segments.
pub fn fit_percent(y: &[&[f64]], yhat: &[&[f64]]) -> f64 {
    let n: usize = y.iter().map(|s| s.len()).sum();
    let mean = y.iter().flat_map(|s| s.iter()).sum::<f64>() / n.max(1) as f64;
    let mut num = 0.0;
    let mut den = 0.0;
    for (ys, hs) in y.iter().zip(yhat) {
        for (a, b) in ys.iter().zip(hs.iter()) {
            num += (a - b).powi(2);
            den += (a - mean).powi(2);
        }
    }
    if den == 0.0 {
        return if num == 0.0 { 100.0 } else { f64::NEG_INFINITY };
    }
    100.0 * (1.0 - (num / den).sqrt())
}

/// All figures for a single-output model with `n_params` free parameters.
pub fn metrics(y: &[&[f64]], yhat: &[&[f64]], n_params: usize) -> FitMetrics {
    let n: usize = y.iter().map(|s| s.len()).sum();
    let sse: f64 = y
        .iter()
        .zip(yhat)
        .flat_map(|(a, b)| a.iter().zip(b.iter()).map(|(p, q)| (p - q).powi(2)))
        .sum();
    let nf = n as f64;
    let d = n_params as f64;
    let v = sse / nf;
    let fpe = if d < nf {
        v * (1.0 + d / nf) / (1.0 - d / nf)
    } else {
        f64::INFINITY
    };
    let base = nf * v.ln() + nf * ((2.0 * std::f64::consts::PI).ln() + 1.0);
    let aic = base + 2.0 * d;
    FitMetrics {
        fit: fit_percent(y, yhat),
        mse: v,
        fpe,
        aic,
        naic: v.ln() + 2.0 * d / nf,
        aicc: if nf - d - 1.0 > 0.0 {
            aic + 2.0 * d * (d + 1.0) / (nf - d - 1.0)
        } else {
            f64::INFINITY
        },
        bic: base + d * nf.ln(),
        n,
        n_params,
    }
}
