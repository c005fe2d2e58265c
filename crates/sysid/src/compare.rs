//! Model versus data: simulation and `k`-step prediction with the initial state estimated (MATLAB `compare`),
//! residual analysis (MATLAB `resid`) and cross-validation tables.
//!
//! For output-error structures (continuous `tfest` models, OE) the noise model is `H = 1`, so every `k`-step
//! prediction equals the simulation; ARX models have a genuine predictor ([`crate::arx::ArxModel::predict`]).
//!
//! Residual tests, for residuals `e` and input `u` of `N` samples: the normalized autocorrelation
//! `r_e(τ) = sum e(t) e(t-τ) / sum e(t)^2`, `τ = 0..M`, should stay inside `± z/sqrt(N)` with the 99 % normal
//! quantile `z = 2.5758`; the normalized cross-correlation `r_ue(τ)`, `τ = -M..M`, inside `± z sqrt(P/N)` with
//! `P = sum_{k=-M}^{M} r_u(k) r_e(k)` (Ljung, *System Identification*, 2nd ed., sec. 16.6).

use cefas_lti::{poly, Tf};
use serde::Serialize;

use crate::arx::lfilter;
use crate::data::IdData;
use crate::error::{Result, SysidError};
use crate::fit::{metrics, FitMetrics};
use crate::tfest::{delay_signal, Discretized, InitialCondition};

/// The 99 % two-sided normal quantile.
pub const Z99: f64 = 2.575_829_303_549;

/// Simulates a SISO transfer function (continuous: zoh at `ts`; discrete: its own sample time) for input `u`
/// delayed by `delay` samples. With `fit_to = Some(y)` the initial state is fitted to `y` (continuous models).
pub fn simulate_tf(tf: &Tf, delay: usize, u: &[f64], ts: f64, fit_to: Option<&[f64]>) -> Result<Vec<f64>> {
    let ud = delay_signal(u, delay);
    let num = poly::trim(tf.num());
    let den = poly::trim(tf.den());
    let n = den.len() - 1;
    if num.len() > den.len() {
        return Err(SysidError::param("model", tf.to_string(), "improper transfer function"));
    }
    if tf.domain().is_continuous() {
        if n == 0 {
            return Ok(ud.iter().map(|v| v * num[0] / den[0]).collect());
        }
        let lead = den[0];
        let den_m: Vec<f64> = den.iter().map(|v| v / lead).collect();
        let mut num_m: Vec<f64> = num.iter().map(|v| v / lead).collect();
        let mut dterm = 0.0;
        if num_m.len() == den_m.len() {
            dterm = num_m[0];
            let r: Vec<f64> = num_m.iter().zip(&den_m).map(|(a, b)| a - dterm * b).collect();
            num_m = r[1..].to_vec();
        }
        let sys = Discretized::new(&num_m, &den_m, ts)?;
        let mut out = vec![0.0; u.len()];
        let fit_resid: Option<Vec<f64>> = fit_to.map(|y| y.iter().zip(&ud).map(|(a, b)| a - dterm * b).collect());
        sys.simulate(&ud, fit_resid.as_deref(), &mut out);
        for (o, v) in out.iter_mut().zip(&ud) {
            *o += dterm * v;
        }
        Ok(out)
    } else {
        let mut b = vec![0.0; den.len() - num.len()];
        b.extend_from_slice(&num);
        Ok(lfilter(&b, &den, &ud))
    }
}

/// Output of [`compare_tf`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Model output per experiment.
    pub yhat: Vec<Vec<f64>>,
    /// Figures over all experiments.
    pub metrics: FitMetrics,
}

/// Compares a SISO transfer function with input delay to SISO data (initial state per `ic`); `n_params` is the
/// parameter count used for FPE/AIC.
pub fn compare_tf(tf: &Tf, delay: usize, data: &IdData, ic: InitialCondition, n_params: usize) -> Result<Comparison> {
    if data.n_outputs() != 1 || data.n_inputs() != 1 {
        return Err(SysidError::param("data", "MIMO", "compare needs SISO data"));
    }
    let mut yhat = vec![];
    for e in data.experiments() {
        let fit = match ic {
            InitialCondition::Zero => None,
            InitialCondition::Estimate => Some(e.y[0].as_slice()),
        };
        yhat.push(simulate_tf(tf, delay, &e.u[0], data.ts(), fit)?);
    }
    let ys: Vec<&[f64]> = data.experiments().iter().map(|e| e.y[0].as_slice()).collect();
    let hs: Vec<&[f64]> = yhat.iter().map(|h| h.as_slice()).collect();
    Ok(Comparison {
        metrics: metrics(&ys, &hs, n_params),
        yhat,
    })
}

/// Residual correlations with their 99 % bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Residuals {
    /// Autocorrelation `r_e(τ)`, `τ = 0..=M`.
    pub auto: Vec<f64>,
    /// Cross-correlation `r_ue(τ)`, `τ = -M..=M` (index `τ + M`).
    pub cross: Vec<f64>,
    /// Bound of the autocorrelation.
    pub auto_bound: f64,
    /// Bound of the cross-correlation.
    pub cross_bound: f64,
    /// Whether `|r_e(τ)|` stays inside the bound for `τ = 1..=M`.
    pub white: bool,
    /// Whether `|r_ue(τ)|` stays inside the bound for all `τ`.
    pub independent: bool,
}

fn xcorr(a: &[f64], b: &[f64], tau: isize) -> f64 {
    // sum a(t) b(t - tau)
    let n = a.len() as isize;
    let mut s = 0.0;
    for t in 0..n {
        let k = t - tau;
        if k >= 0 && k < n {
            s += a[t as usize] * b[k as usize];
        }
    }
    s
}

/// Residual analysis of `e` against input `u` up to lag `max_lag`.
pub fn residuals(e: &[f64], u: &[f64], max_lag: usize) -> Result<Residuals> {
    let n = e.len();
    if u.len() != n {
        return Err(SysidError::Dimension {
            what: "input of residual analysis".into(),
            expected: n,
            found: u.len(),
        });
    }
    if n <= max_lag + 1 {
        return Err(SysidError::TooFewSamples {
            what: "residual analysis".into(),
            needed: max_lag + 2,
            found: n,
        });
    }
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let (me, mu) = (mean(e), mean(u));
    let ec: Vec<f64> = e.iter().map(|v| v - me).collect();
    let uc: Vec<f64> = u.iter().map(|v| v - mu).collect();
    let re0 = xcorr(&ec, &ec, 0).max(1e-300);
    let ru0 = xcorr(&uc, &uc, 0).max(1e-300);
    let m = max_lag as isize;
    let auto: Vec<f64> = (0..=m).map(|t| xcorr(&ec, &ec, t) / re0).collect();
    let cross: Vec<f64> = (-m..=m).map(|t| xcorr(&ec, &uc, t) / (re0 * ru0).sqrt()).collect();
    let p: f64 = (-m..=m)
        .map(|k| xcorr(&uc, &uc, k.abs()) / ru0 * xcorr(&ec, &ec, k.abs()) / re0)
        .sum();
    let nf = n as f64;
    let auto_bound = Z99 / nf.sqrt();
    let cross_bound = Z99 * (p.max(0.0) / nf).sqrt();
    Ok(Residuals {
        white: auto[1..].iter().all(|r| r.abs() <= auto_bound),
        independent: cross.iter().all(|r| r.abs() <= cross_bound),
        auto,
        cross,
        auto_bound,
        cross_bound,
    })
}

/// Cross-validation: the fit (%) of each model (`(tf, delay)`) on each data set, `out[model][set]`.
pub fn cross_validate(models: &[(&Tf, usize)], sets: &[&IdData], ic: InitialCondition) -> Result<Vec<Vec<f64>>> {
    models
        .iter()
        .map(|(tf, d)| {
            sets.iter()
                .map(|s| Ok(compare_tf(tf, *d, s, ic, 0)?.metrics.fit))
                .collect::<Result<Vec<f64>>>()
        })
        .collect()
}
