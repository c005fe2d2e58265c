//! Reference (setpoint) profiles: constant, step, ramp, piecewise-constant sequence, and profiles read from a
//! file (piecewise-linear interpolation, held constant beyond the ends).

use serde::{Deserialize, Serialize};

use crate::error::{check_finite, ControlError, Result};

/// A scalar reference signal `r(t)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// `r(t) = value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// `r(t) = from` before `t0`, `to` from `t0` on.
    Step {
        /// Step time.
        t0: f64,
        /// Value before the step.
        from: f64,
        /// Value after the step.
        to: f64,
    },
    /// `r(t) = start` before `t0`, then `start + slope (t - t0)`, saturating at `end` if given.
    Ramp {
        /// Ramp start time.
        t0: f64,
        /// Initial value.
        start: f64,
        /// Slope per second.
        slope: f64,
        /// Final value where the ramp stops (None: unbounded).
        end: Option<f64>,
    },
    /// Piecewise constant: value `v_i` from time `t_i` on (times increasing); before `t_0` the first value.
    Sequence {
        /// `(t_i, v_i)` pairs.
        points: Vec<(f64, f64)>,
    },
    /// Piecewise-linear profile through `(t_i, v_i)`, constant beyond the ends.
    Profile {
        /// Times, increasing.
        t: Vec<f64>,
        /// Values.
        v: Vec<f64>,
    },
}

impl Reference {
    /// A unit-free step from 0 to `to` at `t0`.
    pub fn step(t0: f64, to: f64) -> Self {
        Reference::Step { t0, from: 0.0, to }
    }

    /// Checks finiteness and ordering.
    pub fn validate(&self) -> Result<()> {
        match self {
            Reference::Constant { value } => check_finite("reference.value", *value),
            Reference::Step { t0, from, to } => {
                check_finite("reference.t0", *t0)?;
                check_finite("reference.from", *from)?;
                check_finite("reference.to", *to)
            }
            Reference::Ramp { t0, start, slope, end } => {
                check_finite("reference.t0", *t0)?;
                check_finite("reference.start", *start)?;
                check_finite("reference.slope", *slope)?;
                if let Some(e) = end {
                    check_finite("reference.end", *e)?;
                }
                Ok(())
            }
            Reference::Sequence { points } => {
                if points.is_empty() {
                    return Err(ControlError::invalid(
                        "reference.points",
                        "[]",
                        "need at least one point",
                    ));
                }
                for (i, w) in points.windows(2).enumerate() {
                    if w[1].0 <= w[0].0 {
                        return Err(ControlError::invalid(
                            format!("reference.points[{}].t", i + 1),
                            w[1].0,
                            "times must increase",
                        ));
                    }
                }
                for (i, (a, b)) in points.iter().enumerate() {
                    check_finite(&format!("reference.points[{i}].t"), *a)?;
                    check_finite(&format!("reference.points[{i}].v"), *b)?;
                }
                Ok(())
            }
            Reference::Profile { t, v } => {
                if t.is_empty() || t.len() != v.len() {
                    return Err(ControlError::DimensionMismatch {
                        what: "reference profile values".into(),
                        expected: t.len(),
                        found: v.len(),
                    });
                }
                for i in 0..t.len() {
                    check_finite(&format!("reference.t[{i}]"), t[i])?;
                    check_finite(&format!("reference.v[{i}]"), v[i])?;
                    if i > 0 && t[i] <= t[i - 1] {
                        return Err(ControlError::invalid(
                            format!("reference.t[{i}]"),
                            t[i],
                            "times must increase",
                        ));
                    }
                }
                Ok(())
            }
        }
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Reference::Constant { value } => *value,
            Reference::Step { t0, from, to } => {
                if t < *t0 {
                    *from
                } else {
                    *to
                }
            }
            Reference::Ramp { t0, start, slope, end } => {
                if t < *t0 {
                    *start
                } else {
                    let v = start + slope * (t - t0);
                    match end {
                        Some(e) if (*slope >= 0.0 && v > *e) || (*slope < 0.0 && v < *e) => *e,
                        _ => v,
                    }
                }
            }
            Reference::Sequence { points } => {
                let mut v = points[0].1;
                for &(ti, vi) in points {
                    if t >= ti {
                        v = vi;
                    } else {
                        break;
                    }
                }
                v
            }
            Reference::Profile { t: ts, v } => {
                if t <= ts[0] {
                    return v[0];
                }
                let n = ts.len();
                if t >= ts[n - 1] {
                    return v[n - 1];
                }
                // binary search for the interval
                let k = ts.partition_point(|&x| x <= t);
                let (t0, t1) = (ts[k - 1], ts[k]);
                v[k - 1] + (v[k] - v[k - 1]) * (t - t0) / (t1 - t0)
            }
        }
    }

    /// Parses a profile from text: two columns `t, value` separated by commas, semicolons or whitespace; lines
    /// starting with `#` and a non-numeric header line are skipped.
    pub fn profile_from_str(text: &str, source: &str) -> Result<Self> {
        let mut t = vec![];
        let mut v = vec![];
        for (ln, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .collect();
            if cols.len() < 2 {
                return Err(ControlError::Profile {
                    path: source.into(),
                    reason: format!("line {}: expected two columns `t, value`, found {:?}", ln + 1, line),
                });
            }
            let parsed = (cols[0].parse::<f64>(), cols[1].parse::<f64>());
            match parsed {
                (Ok(a), Ok(b)) => {
                    t.push(a);
                    v.push(b);
                }
                _ if t.is_empty() && ln == 0 => continue, // header
                _ => {
                    return Err(ControlError::Profile {
                        path: source.into(),
                        reason: format!("line {}: not numbers: {:?}", ln + 1, line),
                    })
                }
            }
        }
        if t.is_empty() {
            return Err(ControlError::Profile {
                path: source.into(),
                reason: "no data rows".into(),
            });
        }
        let r = Reference::Profile { t, v };
        r.validate().map_err(|e| ControlError::Profile {
            path: source.into(),
            reason: e.to_string(),
        })?;
        Ok(r)
    }

    /// Reads a profile file (see [`Reference::profile_from_str`]).
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ControlError::Profile {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::profile_from_str(&text, &path.display().to_string())
    }
}
