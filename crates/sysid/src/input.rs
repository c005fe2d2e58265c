//! Input design with MATLAB `idinput` semantics: PRBS, RBS, RGS and multisine signals, and the thesis' script B.3
//! recipe as a named preset. Every generator takes the random number generator explicitly.
//!
//! Conventions (as `idinput(N, type, Band, Range)`): `band = [lo, hi]` in fractions of the Nyquist frequency,
//! `range = [a, b]` the two levels of binary signals, `period` samples repeated `n_periods` times.
//! - **PRBS**: a maximum-length sequence of a Fibonacci linear feedback shift register (primitive polynomials,
//!   orders 2..=30), every bit held for the clock period `P = floor(1/hi)` samples (`idinput`'s reading of
//!   `Band = [0 B]`: "the signal is constant over intervals of length 1/B"). The register order is the smallest `n`
//!   with `2^n - 1 >= ceil(period / P)`; when `period = P (2^n - 1)` each period is one full m-sequence. As in
//!   `idinput` the lower band edge has no meaning for a PRBS and is ignored. The register starts from a random
//!   non-zero state drawn from `rng` (MATLAB starts from all ones).
//! - **RBS**: the sign of white Gaussian noise filtered by an order-8 Butterworth filter on `band` (no filter when
//!   `band = [0, 1]`), mapped to the two levels.
//! - **RGS**: filtered white Gaussian noise scaled to mean `(a + b)/2` and standard deviation `(b - a)/2`.
//! - **Multisine**: a sum of `n_sinusoids` sines on the grid `2 pi k / period`, `k = 1, 1 + grid_skip, ...`,
//!   restricted to the band and spread evenly over the admissible grid points; over `n_trials` draws of random
//!   phases the one with the lowest crest factor (peak over RMS) is kept; the result is scaled so that its minimum
//!   and maximum equal `range`.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{Result, SysidError};
use crate::preprocess::{butter, Band};

/// Primitive feedback taps (1-based register positions) of maximum-length Fibonacci LFSRs, orders 2..=30.
const TAPS: [&[u32]; 29] = [
    &[2, 1],
    &[3, 2],
    &[4, 3],
    &[5, 3],
    &[6, 5],
    &[7, 6],
    &[8, 6, 5, 4],
    &[9, 5],
    &[10, 7],
    &[11, 9],
    &[12, 11, 10, 4],
    &[13, 12, 11, 8],
    &[14, 13, 12, 2],
    &[15, 14],
    &[16, 15, 13, 4],
    &[17, 14],
    &[18, 11],
    &[19, 18, 17, 14],
    &[20, 17],
    &[21, 19],
    &[22, 21],
    &[23, 18],
    &[24, 23, 22, 17],
    &[25, 22],
    &[26, 6, 2, 1],
    &[27, 5, 2, 1],
    &[28, 25],
    &[29, 27],
    &[30, 6, 4, 1],
];

/// Common options of the generators (`idinput`'s `N = [period, 1, n_periods]`, `Band`, `Range`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputOptions {
    /// Samples per period.
    pub period: usize,
    /// Number of periods.
    pub n_periods: usize,
    /// Pass band `[lo, hi]`, fractions of the Nyquist frequency.
    pub band: [f64; 2],
    /// Levels `[a, b]` (binary signals) or mean ± std (RGS) or min/max (multisine).
    pub range: [f64; 2],
}

impl InputOptions {
    /// `n` samples, full band, levels ±1 (`idinput(n)`).
    pub fn new(n: usize) -> Self {
        InputOptions {
            period: n,
            n_periods: 1,
            band: [0.0, 1.0],
            range: [-1.0, 1.0],
        }
    }

    fn validate(&self) -> Result<()> {
        if self.period == 0 {
            return Err(SysidError::param("period", self.period, "must be at least 1"));
        }
        if self.n_periods == 0 {
            return Err(SysidError::param("n_periods", self.n_periods, "must be at least 1"));
        }
        let [lo, hi] = self.band;
        if !(lo >= 0.0 && hi > lo && hi <= 1.0) {
            return Err(SysidError::param(
                "band",
                format!("[{lo}, {hi}]"),
                "need 0 <= lo < hi <= 1 (fractions of the Nyquist frequency)",
            ));
        }
        if !(self.range[0].is_finite() && self.range[1].is_finite() && self.range[0] < self.range[1]) {
            return Err(SysidError::param(
                "range",
                format!("[{}, {}]", self.range[0], self.range[1]),
                "need finite a < b",
            ));
        }
        Ok(())
    }

    fn repeat(&self, one: Vec<f64>) -> Vec<f64> {
        let mut out = Vec::with_capacity(one.len() * self.n_periods);
        for _ in 0..self.n_periods {
            out.extend_from_slice(&one);
        }
        out
    }
}

/// Taps of the maximum-length LFSR of `order` (2..=30).
pub fn lfsr_taps(order: usize) -> Result<&'static [u32]> {
    if !(2..=30).contains(&order) {
        return Err(SysidError::param("order", order, "LFSR order must be within 2..=30"));
    }
    Ok(TAPS[order - 2])
}

/// `len` bits of the maximum-length LFSR of `order` from the non-zero state `state` (period `2^order - 1`).
pub fn lfsr_bits(order: usize, state: u32, len: usize) -> Result<Vec<bool>> {
    let taps = lfsr_taps(order)?;
    let mask = if order == 32 { u32::MAX } else { (1u32 << order) - 1 };
    let mut s = state & mask;
    if s == 0 {
        return Err(SysidError::param("state", state, "LFSR state must be non-zero"));
    }
    let mut out = Vec::with_capacity(len);
    for _ in 0..len {
        out.push(s & 1 == 1);
        let mut fb = 0u32;
        for &t in taps {
            fb ^= (s >> (order as u32 - t)) & 1;
        }
        s = (s >> 1) | (fb << (order - 1));
    }
    Ok(out)
}

/// Clock period (samples per bit) of a PRBS with upper band edge `hi`: `floor(1/hi)`, at least 1.
pub fn prbs_clock(hi: f64) -> usize {
    ((1.0 / hi) + 1e-9).floor().max(1.0) as usize
}

/// Register order used for a PRBS of `period` samples with clock period `clock`.
pub fn prbs_order(period: usize, clock: usize) -> usize {
    let bits = period.div_ceil(clock);
    let mut n = 2;
    while n < 30 && ((1usize << n) - 1) < bits {
        n += 1;
    }
    n
}

/// Pseudo-random binary sequence (`idinput(.., 'prbs', Band, Range)`), see the module docs.
pub fn prbs(opts: &InputOptions, rng: &mut impl Rng) -> Result<Vec<f64>> {
    opts.validate()?;
    let clock = prbs_clock(opts.band[1]);
    let order = prbs_order(opts.period, clock);
    let mask = (1u32 << order) - 1;
    let state = loop {
        let s = rng.random::<u32>() & mask;
        if s != 0 {
            break s;
        }
    };
    let bits = lfsr_bits(order, state, opts.period.div_ceil(clock))?;
    let mut one = Vec::with_capacity(opts.period);
    'outer: for b in bits {
        for _ in 0..clock {
            if one.len() == opts.period {
                break 'outer;
            }
            one.push(if b { opts.range[1] } else { opts.range[0] });
        }
    }
    Ok(opts.repeat(one))
}

fn filtered_noise(opts: &InputOptions, rng: &mut impl Rng) -> Result<Vec<f64>> {
    let n = opts.period;
    let [lo, hi] = opts.band;
    // Draw a warm-up so the filter transient is gone.
    let warm = if lo == 0.0 && hi >= 1.0 { 0 } else { 200.max(n / 4) };
    let e: Vec<f64> = (0..n + warm).map(|_| StandardNormal.sample(rng)).collect();
    let f = if lo == 0.0 && hi >= 1.0 {
        e
    } else if lo == 0.0 {
        butter(8, Band::Low(hi))?.filter(&e)
    } else if hi >= 1.0 {
        butter(8, Band::High(lo))?.filter(&e)
    } else {
        butter(8, Band::Pass(lo, hi))?.filter(&e)
    };
    Ok(f[warm..].to_vec())
}

/// Random binary signal (`idinput(.., 'rbs', Band, Range)`).
pub fn rbs(opts: &InputOptions, rng: &mut impl Rng) -> Result<Vec<f64>> {
    opts.validate()?;
    let f = filtered_noise(opts, rng)?;
    let one = f
        .into_iter()
        .map(|v| if v >= 0.0 { opts.range[1] } else { opts.range[0] })
        .collect();
    Ok(opts.repeat(one))
}

/// Random Gaussian signal (`idinput(.., 'rgs', Band, Range)`): mean `(a+b)/2`, standard deviation `(b-a)/2`.
pub fn rgs(opts: &InputOptions, rng: &mut impl Rng) -> Result<Vec<f64>> {
    opts.validate()?;
    let f = filtered_noise(opts, rng)?;
    let n = f.len() as f64;
    let mean = f.iter().sum::<f64>() / n;
    let sd = (f.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n)
        .sqrt()
        .max(f64::MIN_POSITIVE);
    let m = 0.5 * (opts.range[0] + opts.range[1]);
    let s = 0.5 * (opts.range[1] - opts.range[0]);
    Ok(opts.repeat(f.into_iter().map(|v| m + s * (v - mean) / sd).collect()))
}

/// Multisine settings (`idinput`'s `SineData = [NumSinusoids, NumTrials, GridSkip]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SineData {
    /// Number of sinusoids.
    pub n_sinusoids: usize,
    /// Number of random phase draws; the lowest crest factor is kept.
    pub n_trials: usize,
    /// Grid step (1: every frequency `2 pi k / period`).
    pub grid_skip: usize,
}

impl Default for SineData {
    /// MATLAB's defaults `[10, 10, 1]`.
    fn default() -> Self {
        SineData {
            n_sinusoids: 10,
            n_trials: 10,
            grid_skip: 1,
        }
    }
}

/// A multisine and what was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Multisine {
    /// The signal (all periods).
    pub u: Vec<f64>,
    /// Frequencies in rad/sample.
    pub freqs: Vec<f64>,
    /// Phases of the kept trial (rad).
    pub phases: Vec<f64>,
    /// Crest factor (peak / RMS) of the kept trial, before scaling to the range.
    pub crest_factor: f64,
}

/// Crest factor `max|x - mean| / rms(x - mean)`.
pub fn crest_factor(x: &[f64]) -> f64 {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    let peak = x.iter().map(|v| (v - m).abs()).fold(0.0, f64::max);
    let rms = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt();
    if rms > 0.0 {
        peak / rms
    } else {
        f64::INFINITY
    }
}

/// Sum of sinusoids (`idinput(.., 'sine', Band, Range, SineData)`), see the module docs.
pub fn multisine(opts: &InputOptions, sine: &SineData, rng: &mut impl Rng) -> Result<Multisine> {
    opts.validate()?;
    if sine.n_sinusoids == 0 {
        return Err(SysidError::param("n_sinusoids", 0, "must be at least 1"));
    }
    if sine.n_trials == 0 {
        return Err(SysidError::param("n_trials", 0, "must be at least 1"));
    }
    if sine.grid_skip == 0 {
        return Err(SysidError::param("grid_skip", 0, "must be at least 1"));
    }
    let p = opts.period;
    let pi = std::f64::consts::PI;
    let grid: Vec<f64> = (1..=p / 2)
        .step_by(sine.grid_skip)
        .map(|k| 2.0 * pi * k as f64 / p as f64)
        .filter(|w| *w >= opts.band[0] * pi - 1e-12 && *w <= opts.band[1] * pi + 1e-12)
        .collect();
    if grid.is_empty() {
        return Err(SysidError::param(
            "band",
            format!("[{}, {}]", opts.band[0], opts.band[1]),
            format!("no grid frequency 2 pi k / {p} falls in the band"),
        ));
    }
    let ns = sine.n_sinusoids.min(grid.len());
    let freqs: Vec<f64> = (0..ns)
        .map(|i| {
            let idx = if ns == 1 { 0 } else { i * (grid.len() - 1) / (ns - 1) };
            grid[idx]
        })
        .collect();
    let mut best: Option<(f64, Vec<f64>, Vec<f64>)> = None;
    for _ in 0..sine.n_trials {
        let phases: Vec<f64> = (0..ns).map(|_| rng.random::<f64>() * 2.0 * pi).collect();
        let x: Vec<f64> = (0..p)
            .map(|k| freqs.iter().zip(&phases).map(|(w, ph)| (w * k as f64 + ph).cos()).sum())
            .collect();
        let cf = crest_factor(&x);
        if best.as_ref().is_none_or(|b| cf < b.0) {
            best = Some((cf, phases, x));
        }
    }
    let (cf, phases, x) = best.expect("at least one trial");
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let [a, b] = opts.range;
    let one: Vec<f64> = if hi > lo {
        x.iter().map(|v| a + (b - a) * (v - lo) / (hi - lo)).collect()
    } else {
        vec![0.5 * (a + b); p]
    };
    Ok(Multisine {
        u: opts.repeat(one),
        freqs,
        phases,
        crest_factor: cf,
    })
}

/// The thesis' script B.3 PRBS recipe: settling time 0.7 s, sampling 0.1 s, band from 20 % to 300 % of the
/// settling time, levels ±10 V, 100 s (1001 samples).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct B3Preset {
    /// Settling time of the regulated actuator (s).
    pub settling_time: f64,
    /// Sample time (s).
    pub ts: f64,
    /// Duration (s).
    pub duration: f64,
    /// Levels (V).
    pub range: [f64; 2],
}

impl Default for B3Preset {
    fn default() -> Self {
        B3Preset {
            settling_time: 0.7,
            ts: 0.1,
            duration: 100.0,
            range: [-10.0, 10.0],
        }
    }
}

/// The signal made by [`B3Preset::generate`].
#[derive(Debug, Clone, PartialEq)]
pub struct B3Signal {
    /// `idinput(N, 'prbs', Band, Range)`: the identification input (as stored in `iddata`).
    pub u: Vec<f64>,
    /// The sign-flipped copy the script feeds to the Simulink actuator (`u_in_re`).
    pub u_applied: Vec<f64>,
    /// Sample time (s).
    pub ts: f64,
    /// `Band = [1/S_N, B]` with `S_N = 3 settling/ts`, `B = ts/(0.2 settling)`.
    pub band: [f64; 2],
    /// Clock period in samples (`floor(1/B)`, clamped to at least 1).
    pub clock: usize,
}

impl B3Preset {
    /// Number of samples `ceil(duration/ts) + 1`.
    pub fn n_samples(&self) -> usize {
        (self.duration / self.ts - 1e-9).ceil() as usize + 1
    }

    /// Generates the PRBS of script B.3.
    pub fn generate(&self, rng: &mut impl Rng) -> Result<B3Signal> {
        if !(self.settling_time > 0.0 && self.ts > 0.0 && self.duration > self.ts) {
            return Err(SysidError::param(
                "b3 preset",
                format!(
                    "settling {} ts {} duration {}",
                    self.settling_time, self.ts, self.duration
                ),
                "need positive settling time and sample time, duration above ts",
            ));
        }
        let b = (self.ts / (self.settling_time * 0.2)).min(1.0);
        let s_n = 3.0 * self.settling_time / self.ts;
        let band = [1.0 / s_n, b];
        let n = self.n_samples();
        let opts = InputOptions {
            period: n,
            n_periods: 1,
            band,
            range: self.range,
        };
        let u = prbs(&opts, rng)?;
        let mid = 0.5 * (self.range[0] + self.range[1]);
        let u_applied = u.iter().map(|v| 2.0 * mid - v).collect();
        Ok(B3Signal {
            u,
            u_applied,
            ts: self.ts,
            band,
            clock: prbs_clock(band[1]),
        })
    }
}
