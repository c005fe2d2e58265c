//! Performance metrics of a trajectory: IAE, ISE, ITAE, control effort, and step-response characteristics.
//!
//! Integrals use the trapezoidal rule on the sample grid:
//! `IAE = ∫|e| dt`, `ISE = ∫e² dt`, `ITAE = ∫t|e| dt` (time measured from the first sample),
//! control effort `∫u² dt` and `∫|u| dt`, and the total variation `Σ|u_k - u_{k-1}|`.
//!
//! [`step_info`] follows MATLAB's `stepinfo` definitions for a response from `y0` towards `y_final`:
//! rise time from 10 % to 90 % of the change, settling time when the error `|y - y_final|` last leaves the 2 %
//! band of the change, overshoot and undershoot in percent of the change, peak and peak time. Crossing times are
//! interpolated linearly between samples.

use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};

/// Integral error criteria and control effort of one loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Integral of the absolute error.
    pub iae: f64,
    /// Integral of the squared error.
    pub ise: f64,
    /// Integral of time times the absolute error.
    pub itae: f64,
    /// Integral of the squared control signal.
    pub effort_sq: f64,
    /// Integral of the absolute control signal.
    pub effort_abs: f64,
    /// Total variation of the control signal.
    pub total_variation: f64,
}

fn check_lengths(t: &[f64], other: &[f64], what: &str) -> Result<()> {
    if t.len() != other.len() {
        return Err(ControlError::DimensionMismatch {
            what: what.into(),
            expected: t.len(),
            found: other.len(),
        });
    }
    Ok(())
}

fn trapz(t: &[f64], f: impl Fn(usize) -> f64) -> f64 {
    let mut s = 0.0;
    for k in 1..t.len() {
        s += 0.5 * (f(k) + f(k - 1)) * (t[k] - t[k - 1]);
    }
    s
}

/// IAE of an error trajectory.
pub fn iae(t: &[f64], e: &[f64]) -> Result<f64> {
    check_lengths(t, e, "e")?;
    Ok(trapz(t, |k| e[k].abs()))
}

/// ISE of an error trajectory.
pub fn ise(t: &[f64], e: &[f64]) -> Result<f64> {
    check_lengths(t, e, "e")?;
    Ok(trapz(t, |k| e[k] * e[k]))
}

/// ITAE of an error trajectory (time from `t[0]`).
pub fn itae(t: &[f64], e: &[f64]) -> Result<f64> {
    check_lengths(t, e, "e")?;
    let t0 = t.first().copied().unwrap_or(0.0);
    Ok(trapz(t, |k| (t[k] - t0) * e[k].abs()))
}

/// All metrics from reference `r`, output `y` and control `u` on the time grid `t`.
pub fn metrics(t: &[f64], r: &[f64], y: &[f64], u: &[f64]) -> Result<Metrics> {
    check_lengths(t, r, "r")?;
    check_lengths(t, y, "y")?;
    check_lengths(t, u, "u")?;
    let e: Vec<f64> = r.iter().zip(y).map(|(a, b)| a - b).collect();
    let tv = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    Ok(Metrics {
        iae: iae(t, &e)?,
        ise: ise(t, &e)?,
        itae: itae(t, &e)?,
        effort_sq: trapz(t, |k| u[k] * u[k]),
        effort_abs: trapz(t, |k| u[k].abs()),
        total_variation: tv,
    })
}

/// Step-response characteristics (MATLAB `stepinfo`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// 10 %..90 % rise time in seconds (NaN if never reached).
    pub rise_time: f64,
    /// 2 % settling time in seconds (NaN if not settled within the record).
    pub settling_time: f64,
    /// Minimum of `y` after the rise.
    pub settling_min: f64,
    /// Maximum of `y` after the rise.
    pub settling_max: f64,
    /// Overshoot in percent of the change.
    pub overshoot: f64,
    /// Undershoot in percent of the change.
    pub undershoot: f64,
    /// Peak absolute value of `y`.
    pub peak: f64,
    /// Time of the peak.
    pub peak_time: f64,
    /// The final value used.
    pub steady_state: f64,
}

/// Thresholds of [`step_info_with`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepInfoOptions {
    /// Settling band as a fraction of the change (MATLAB: 0.02).
    pub settling_threshold: f64,
    /// Rise-time limits as fractions of the change (MATLAB: 0.1, 0.9).
    pub rise_limits: (f64, f64),
}

impl Default for StepInfoOptions {
    fn default() -> Self {
        StepInfoOptions {
            settling_threshold: 0.02,
            rise_limits: (0.1, 0.9),
        }
    }
}

/// [`step_info_with`] with MATLAB's default thresholds.
pub fn step_info(t: &[f64], y: &[f64], y0: f64, y_final: f64) -> Result<StepInfo> {
    step_info_with(t, y, y0, y_final, &StepInfoOptions::default())
}

/// Step-response characteristics of `y(t)` moving from `y0` to `y_final`.
pub fn step_info_with(t: &[f64], y: &[f64], y0: f64, y_final: f64, o: &StepInfoOptions) -> Result<StepInfo> {
    check_lengths(t, y, "y")?;
    if t.len() < 2 {
        return Err(ControlError::invalid("t", t.len(), "need at least two samples"));
    }
    let delta = y_final - y0;
    if !delta.is_finite() || delta == 0.0 || y.iter().any(|v| !v.is_finite()) {
        let nan = f64::NAN;
        return Ok(StepInfo {
            rise_time: nan,
            settling_time: nan,
            settling_min: nan,
            settling_max: nan,
            overshoot: nan,
            undershoot: nan,
            peak: nan,
            peak_time: nan,
            steady_state: y_final,
        });
    }
    // normalized response: 0 -> 1
    let z: Vec<f64> = y.iter().map(|v| (v - y0) / delta).collect();
    let cross = |level: f64| -> Option<(usize, f64)> {
        if z[0] >= level {
            return Some((0, t[0]));
        }
        for k in 1..z.len() {
            if z[k] >= level {
                let f = (level - z[k - 1]) / (z[k] - z[k - 1]);
                return Some((k, t[k - 1] + f * (t[k] - t[k - 1])));
            }
        }
        None
    };
    let (lo, hi) = o.rise_limits;
    let t_lo = cross(lo);
    let t_hi = cross(hi);
    let rise_time = match (t_lo, t_hi) {
        (Some((_, a)), Some((_, b))) => b - a,
        _ => f64::NAN,
    };
    let band = o.settling_threshold;
    let err = |k: usize| (z[k] - 1.0).abs();
    let settling_time = if err(z.len() - 1) > band {
        f64::NAN
    } else {
        let mut last_out = None;
        for k in (0..z.len()).rev() {
            if err(k) > band {
                last_out = Some(k);
                break;
            }
        }
        match last_out {
            None => t[0],
            Some(k) => {
                // interpolate the band crossing between k (outside) and k+1 (inside)
                let (e0, e1) = (err(k), err(k + 1));
                let f = if e0 != e1 { (e0 - band) / (e0 - e1) } else { 1.0 };
                t[k] + f.clamp(0.0, 1.0) * (t[k + 1] - t[k]) - t[0]
            }
        }
    };
    let (mut peak, mut peak_time) = (0.0f64, t[0]);
    for k in 0..y.len() {
        if y[k].abs() > peak {
            peak = y[k].abs();
            peak_time = t[k];
        }
    }
    let zmax = z.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let zmin = z.iter().cloned().fold(f64::INFINITY, f64::min);
    let overshoot = 100.0 * (zmax - 1.0).max(0.0);
    let undershoot = 100.0 * (-zmin).max(0.0);
    let k_rise = t_hi.map(|(k, _)| k).unwrap_or(z.len() - 1);
    let after = &y[k_rise..];
    let settling_min = after.iter().cloned().fold(f64::INFINITY, f64::min);
    let settling_max = after.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Ok(StepInfo {
        rise_time,
        settling_time,
        settling_min,
        settling_max,
        overshoot,
        undershoot,
        peak,
        peak_time,
        steady_state: y_final,
    })
}
