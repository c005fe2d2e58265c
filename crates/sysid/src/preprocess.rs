//! Preprocessing: remove means or linear trends, clip negative values (thesis script B.4), Butterworth
//! filtering (causal or zero-phase), decimation with an anti-alias filter, splitting into estimation and
//! validation parts.
//!
//! Filters are digital Butterworth designs by the bilinear transform with pre-warping (as MATLAB/scipy `butter`),
//! run as second-order sections in direct form II transposed. Zero-phase filtering (`filtfilt`) pads both ends by
//! odd reflection and starts each pass from the step steady state (scipy's `lfilter_zi` idea).
//! Decimation by `r` (MATLAB `decimate` with an IIR filter) low-passes at `0.8/r` of the Nyquist frequency with an
//! order-8 Butterworth run zero-phase, then keeps every `r`-th sample starting with the first (MATLAB uses an
//! order-8 Chebyshev type I filter; the Butterworth has no pass-band ripple).

use crate::data::{Experiment, IdData};
use crate::error::{Result, SysidError};

/// Trend removal (MATLAB `detrend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detrend {
    /// Subtract each channel's mean.
    Mean,
    /// Subtract each channel's least-squares straight line.
    Linear,
}

/// Trend removed from one channel: `value(k) = offset + slope * k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trend {
    /// Offset.
    pub offset: f64,
    /// Slope per sample.
    pub slope: f64,
}

/// Removes a trend from a signal in place and returns it.
pub fn detrend_signal(x: &mut [f64], kind: Detrend) -> Trend {
    let n = x.len();
    if n == 0 {
        return Trend {
            offset: 0.0,
            slope: 0.0,
        };
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let tr = match kind {
        Detrend::Mean => Trend {
            offset: mean,
            slope: 0.0,
        },
        Detrend::Linear => {
            let km = (n as f64 - 1.0) / 2.0;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (k, v) in x.iter().enumerate() {
                let dk = k as f64 - km;
                sxy += dk * (v - mean);
                sxx += dk * dk;
            }
            let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
            Trend {
                offset: mean - slope * km,
                slope,
            }
        }
    };
    for (k, v) in x.iter_mut().enumerate() {
        *v -= tr.offset + tr.slope * k as f64;
    }
    tr
}

/// Removes trends from every channel of every experiment.
pub fn detrend(data: &IdData, kind: Detrend) -> IdData {
    let mut out = data.clone();
    for ex in out.experiments_mut() {
        for c in ex.y.iter_mut().chain(ex.u.iter_mut()) {
            detrend_signal(c, kind);
        }
    }
    out
}

/// Replaces negative output values by zero (the thesis' script B.4 does this to the pressures).
pub fn clip_negative_outputs(data: &IdData) -> IdData {
    let mut out = data.clone();
    for ex in out.experiments_mut() {
        for c in &mut ex.y {
            for v in c.iter_mut() {
                if *v < 0.0 {
                    *v = 0.0;
                }
            }
        }
    }
    out
}

/// Splits every experiment at sample `k`: `(0..k, k..n)`.
pub fn split_at(data: &IdData, k: usize) -> Result<(IdData, IdData)> {
    let n = (0..data.n_experiments()).map(|e| data.len(e)).min().unwrap_or(0);
    if k == 0 || k >= n {
        return Err(SysidError::param(
            "split index",
            k,
            format!("must be within 1..{}", n.saturating_sub(1)),
        ));
    }
    let mut a = data.clone();
    let mut b = data.clone();
    for e in 0..data.n_experiments() {
        let ex = &data.experiments()[e];
        let cut = |v: &Vec<Vec<f64>>, r: std::ops::Range<usize>| v.iter().map(|c| c[r.clone()].to_vec()).collect();
        let m = ex.len();
        a.set_experiment(
            e,
            Experiment {
                y: cut(&ex.y, 0..k),
                u: cut(&ex.u, 0..k),
            },
        );
        b.set_experiment(
            e,
            Experiment {
                y: cut(&ex.y, k..m),
                u: cut(&ex.u, k..m),
            },
        );
    }
    Ok((a, b))
}

/// Splits with a fraction `f` (0 < f < 1) of the samples for estimation.
pub fn split_fraction(data: &IdData, f: f64) -> Result<(IdData, IdData)> {
    if !(f > 0.0 && f < 1.0) {
        return Err(SysidError::param("fraction", f, "must be in (0, 1)"));
    }
    let n = data.len(0);
    split_at(data, ((f * n as f64).round() as usize).clamp(1, n.saturating_sub(1)))
}

/// A digital filter as second-order sections `[b0, b1, b2, a1, a2]` (`a0 = 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    /// The sections.
    pub sections: Vec<[f64; 5]>,
}

/// Filter band, edges as fractions of the Nyquist frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    /// Low-pass with cut-off `wc`.
    Low(f64),
    /// High-pass with cut-off `wc`.
    High(f64),
    /// Band-pass between `lo` and `hi` (a high-pass and a low-pass in cascade).
    Pass(f64, f64),
}

fn check_edge(w: f64) -> Result<()> {
    if w > 0.0 && w < 1.0 {
        Ok(())
    } else {
        Err(SysidError::param(
            "band edge",
            w,
            "must be in (0, 1) (fraction of the Nyquist frequency)",
        ))
    }
}

/// Butterworth filter of `order` (1..=20) for `band`.
pub fn butter(order: usize, band: Band) -> Result<Sos> {
    if order == 0 || order > 20 {
        return Err(SysidError::param("order", order, "must be within 1..=20"));
    }
    match band {
        Band::Low(w) => {
            check_edge(w)?;
            Ok(butter_half(order, w, false))
        }
        Band::High(w) => {
            check_edge(w)?;
            Ok(butter_half(order, w, true))
        }
        Band::Pass(lo, hi) => {
            check_edge(lo)?;
            check_edge(hi)?;
            if lo >= hi {
                return Err(SysidError::param(
                    "band",
                    format!("[{lo}, {hi}]"),
                    "lower edge must be below upper",
                ));
            }
            let mut s = butter_half(order, lo, true);
            s.sections.extend(butter_half(order, hi, false).sections);
            Ok(s)
        }
    }
}

fn butter_half(n: usize, w: f64, high: bool) -> Sos {
    let wc = 2.0 * (std::f64::consts::PI * w / 2.0).tan(); // pre-warped, T = 1
    let mut sections = vec![];
    for k in 0..n / 2 {
        let theta = std::f64::consts::PI * (2 * k + n + 1) as f64 / (2 * n) as f64;
        let re = theta.cos(); // unit prototype pole re < 0
                              // prototype section 1/(s^2 - 2 re s + 1); scaled: lowpass s -> s/wc, highpass s -> wc/s
        let a1 = -2.0 * re * wc;
        let a0 = wc * wc;
        let c0 = 4.0 + 2.0 * a1 + a0;
        let c1 = -8.0 + 2.0 * a0;
        let c2 = 4.0 - 2.0 * a1 + a0;
        let (b0, b1, b2) = if high { (4.0, -8.0, 4.0) } else { (a0, 2.0 * a0, a0) };
        sections.push([b0 / c0, b1 / c0, b2 / c0, c1 / c0, c2 / c0]);
    }
    if n % 2 == 1 {
        let c0 = 2.0 + wc;
        let c1 = wc - 2.0;
        let (b0, b1) = if high { (2.0, -2.0) } else { (wc, wc) };
        sections.push([b0 / c0, b1 / c0, 0.0, c1 / c0, 0.0]);
    }
    Sos { sections }
}

impl Sos {
    /// Causal filtering from zero state (MATLAB `filter`, scipy `sosfilt`).
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        self.run(x, false)
    }

    fn run(&self, x: &[f64], steady: bool) -> Vec<f64> {
        let mut y = x.to_vec();
        let mut level = x.first().copied().unwrap_or(0.0);
        for s in &self.sections {
            let [b0, b1, b2, a1, a2] = *s;
            let g = (b0 + b1 + b2) / (1.0 + a1 + a2);
            let (mut z1, mut z2) = if steady {
                let z2 = (b2 - a2 * g) * level;
                ((b1 - a1 * g) * level + z2, z2)
            } else {
                (0.0, 0.0)
            };
            for v in y.iter_mut() {
                let xin = *v;
                let out = b0 * xin + z1;
                z1 = b1 * xin - a1 * out + z2;
                z2 = b2 * xin - a2 * out;
                *v = out;
            }
            level *= g;
        }
        y
    }

    /// Zero-phase filtering (forward and backward, MATLAB/scipy `filtfilt`).
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 2 {
            return x.to_vec();
        }
        let pad = (6 * self.sections.len() + 3).min(n - 1);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        for k in (1..=pad).rev() {
            ext.push(2.0 * x[0] - x[k]);
        }
        ext.extend_from_slice(x);
        for k in 1..=pad {
            ext.push(2.0 * x[n - 1] - x[n - 1 - k]);
        }
        let mut f = self.run(&ext, true);
        f.reverse();
        let mut b = self.run(&f, true);
        b.reverse();
        b[pad..pad + n].to_vec()
    }
}

/// Filters every channel (outputs and inputs) of `data`; `zero_phase` selects `filtfilt`.
pub fn filter(data: &IdData, sos: &Sos, zero_phase: bool) -> IdData {
    let mut out = data.clone();
    for ex in out.experiments_mut() {
        for c in ex.y.iter_mut().chain(ex.u.iter_mut()) {
            *c = if zero_phase { sos.filtfilt(c) } else { sos.filter(c) };
        }
    }
    out
}

/// Decimates by `r` with an anti-alias filter (see the module docs); the sample time becomes `r * ts`.
pub fn decimate(data: &IdData, r: usize) -> Result<IdData> {
    if r == 0 {
        return Err(SysidError::param("factor", r, "must be at least 1"));
    }
    if r == 1 {
        return Ok(data.clone());
    }
    let sos = butter(8, Band::Low(0.8 / r as f64))?;
    let mut out = data.clone();
    for ex in out.experiments_mut() {
        for c in ex.y.iter_mut().chain(ex.u.iter_mut()) {
            let f = sos.filtfilt(c);
            *c = f.into_iter().step_by(r).collect();
        }
    }
    let ts = data.ts() * r as f64;
    Ok(out.with_ts(ts))
}
