//! The figures of a closed-loop run: error integrals, and the tracking figures that every comparison of
//! controllers in cefas reports (`cefas evaluate`, the RL evaluation, the report).
//!
//! Integrals use the trapezoidal rule on the sample grid (the one definition of the workspace):
//! `IAE = ∫|e| dt`, `ISE = ∫e² dt`, `ITAE = ∫t|e| dt` (time measured from the first sample),
//! control effort `∫u² dt` and `∫|u| dt`, and the total variation `Σ|u_k - u_{k-1}|`.
//!
//! Step characteristics are never computed here: [`TrackingMetrics`] takes the settling time and the overshoot
//! from the LTI core's one `stepinfo` ([`cefas_lti::response::stepinfo::stepinfo_data`], MATLAB's definitions,
//! crossings located between samples) applied to the recorded trajectory, from its first sample towards the
//! reference.

use cefas_lti::response::stepinfo::{stepinfo_data, StepInfoOptions};
use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};
use crate::sim::SimResult;

/// Integral error criteria and control effort of one loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorIntegrals {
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

/// All error integrals from reference `r`, output `y` and control `u` on the time grid `t`.
pub fn error_integrals(t: &[f64], r: &[f64], y: &[f64], u: &[f64]) -> Result<ErrorIntegrals> {
    check_lengths(t, r, "r")?;
    check_lengths(t, y, "y")?;
    check_lengths(t, u, "u")?;
    let e: Vec<f64> = r.iter().zip(y).map(|(a, b)| a - b).collect();
    let tv = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    Ok(ErrorIntegrals {
        iae: iae(t, &e)?,
        ise: ise(t, &e)?,
        itae: itae(t, &e)?,
        effort_sq: trapz(t, |k| u[k] * u[k]),
        effort_abs: trapz(t, |k| u[k].abs()),
        total_variation: tv,
    })
}

/// Tracking figures of one loop of a closed-loop run towards a constant reference (the last reference value):
/// what `cefas evaluate`, the RL evaluation and the report's comparison print.
///
/// - `iae`: [`iae`] of `r - y` over the run (MPa·s for the thesis plants);
/// - `overshoot_pct` and `settling_time`: `stepinfo` (2 % band, MATLAB's definitions) of the recorded output
///   from its first sample towards the reference; `settling_time` is `None` when the run terminated or ends
///   outside the band;
/// - `steady_state_error`: the mean of `|r - y_k|` over the last 10 % of the planned horizon (at least one
///   sample), also in % of `|r|`; infinite when the run terminated;
/// - `terminated`: a measured output left its stop band ([`crate::sim::SimOptions::stop_band`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackingMetrics {
    /// Reference (the last reference value of the loop).
    pub reference: f64,
    /// Integral of |e|.
    pub iae: f64,
    /// Overshoot in % of the step from the first sample to the reference.
    pub overshoot_pct: f64,
    /// 2 % settling time (s), `None` if not settled.
    pub settling_time: Option<f64>,
    /// Mean |e| over the last 10 % of the horizon.
    pub steady_state_error: f64,
    /// The same in % of `|r|`.
    pub steady_state_error_pct: f64,
    /// The run stopped because a measured output left its stop band.
    pub terminated: bool,
}

/// The tracking figures of loop `i` of a run (see [`TrackingMetrics`]).
pub fn tracking_metrics(res: &SimResult, i: usize) -> Result<TrackingMetrics> {
    if i >= res.r.len() || i >= res.y.len() {
        return Err(ControlError::invalid(
            "loop",
            i,
            format!("only {} loops", res.r.len().min(res.y.len())),
        ));
    }
    let (t, y) = (&res.t, &res.y[i]);
    let n = y.len();
    let r = res.r[i].last().copied().unwrap_or(0.0);
    let e: Vec<f64> = res.r[i].iter().zip(y).map(|(a, b)| a - b).collect();
    let iae = iae(t, &e)?;
    let (overshoot_pct, settling_time) = if n >= 2 && y.iter().all(|v| v.is_finite()) {
        let si = stepinfo_data(t, y, r, y[0], &StepInfoOptions::default())?;
        let st = (!res.terminated && si.settling_time.is_finite()).then_some(si.settling_time);
        (si.overshoot, st)
    } else {
        (f64::NAN, None)
    };
    let (sse, sse_pct) = if res.terminated || n == 0 {
        (f64::INFINITY, f64::INFINITY)
    } else {
        let m = (res.horizon / 10).max(1).min(n);
        let e = y[n - m..].iter().map(|y| (r - y).abs()).sum::<f64>() / m as f64;
        (e, e / r.abs() * 100.0)
    };
    Ok(TrackingMetrics {
        reference: r,
        iae,
        overshoot_pct,
        settling_time,
        steady_state_error: sse,
        steady_state_error_pct: sse_pct,
        terminated: res.terminated,
    })
}

/// Summary of tracking runs at several references. In JSON, non-finite figures are the strings `"inf"`,
/// `"-inf"` and `"nan"` (so a checkpoint holding a summary round-trips exactly).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackingSummary {
    /// Runs.
    pub n: usize,
    /// Runs that terminated.
    pub terminations: usize,
    /// Mean steady-state error in % of the reference (over all runs; infinite if any terminated).
    #[serde(with = "nonfinite")]
    pub mean_steady_state_error_pct: f64,
    /// Largest steady-state error in %.
    #[serde(with = "nonfinite")]
    pub max_steady_state_error_pct: f64,
    /// Mean IAE.
    #[serde(with = "nonfinite")]
    pub mean_iae: f64,
    /// Mean overshoot (%).
    #[serde(with = "nonfinite")]
    pub mean_overshoot_pct: f64,
    /// Mean settling time over the settled runs (s), NaN if none settled.
    #[serde(with = "nonfinite")]
    pub mean_settling_time: f64,
    /// Runs that settled.
    pub settled: usize,
}

/// Aggregates tracking figures.
pub fn summarize(ms: &[TrackingMetrics]) -> TrackingSummary {
    let n = ms.len().max(1) as f64;
    let settled: Vec<f64> = ms.iter().filter_map(|m| m.settling_time).collect();
    TrackingSummary {
        n: ms.len(),
        terminations: ms.iter().filter(|m| m.terminated).count(),
        mean_steady_state_error_pct: ms.iter().map(|m| m.steady_state_error_pct).sum::<f64>() / n,
        max_steady_state_error_pct: ms.iter().map(|m| m.steady_state_error_pct).fold(0.0, f64::max),
        mean_iae: ms.iter().map(|m| m.iae).sum::<f64>() / n,
        mean_overshoot_pct: ms.iter().map(|m| m.overshoot_pct).sum::<f64>() / n,
        mean_settling_time: if settled.is_empty() {
            f64::NAN
        } else {
            settled.iter().sum::<f64>() / settled.len() as f64
        },
        settled: settled.len(),
    }
}

impl TrackingSummary {
    /// Whether this evaluation is better than `other` for keeping a best policy: fewer terminations first, then a
    /// lower mean steady-state error, then a lower mean IAE (NaN counts as worst; ties keep `other`).
    pub fn is_better_than(&self, other: &TrackingSummary) -> bool {
        use std::cmp::Ordering;
        let key = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        match self.terminations.cmp(&other.terminations) {
            Ordering::Less => return true,
            Ordering::Greater => return false,
            Ordering::Equal => {}
        }
        let (a, b) = (
            key(self.mean_steady_state_error_pct),
            key(other.mean_steady_state_error_pct),
        );
        if a != b {
            return a < b;
        }
        key(self.mean_iae) < key(other.mean_iae)
    }
    /// The RL acceptance criterion: no termination and a mean steady-state error under `pct` %.
    pub fn meets(&self, pct: f64) -> bool {
        self.terminations == 0 && self.mean_steady_state_error_pct < pct
    }
}

/// Serde for `f64` that keeps non-finite values: finite numbers as JSON numbers, the others as `"inf"`, `"-inf"`,
/// `"nan"`; `null` reads as NaN.
pub mod nonfinite {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `v` as a number, or as `"inf"`, `"-inf"`, `"nan"`.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("nan")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Num(f64),
        Str(String),
        Null(()),
    }

    /// Reads what [`serialize`] writes (and `null` as NaN).
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
        match Option::<Repr>::deserialize(d)? {
            Some(Repr::Num(v)) => Ok(v),
            Some(Repr::Str(s)) => match s.as_str() {
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                _ => Err(serde::de::Error::custom(format!(
                    "expected a number, \"inf\", \"-inf\" or \"nan\", got {s:?}"
                ))),
            },
            Some(Repr::Null(())) | None => Ok(f64::NAN),
        }
    }
}
