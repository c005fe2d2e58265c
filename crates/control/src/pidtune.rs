//! Automatic PID tuning: loop-shaping `pidtune` (MATLAB-like), robust MIGO tuning and Skogestad's SIMC rules.
//!
//! # `pidtune`: phase margin at a chosen crossover
//! For a crossover `wc` and a target phase margin `φm` the loop must satisfy `L(j wc) = e^{j(-π + φm)}`, so the
//! controller must take the value `C* = e^{j(-π + φm)} / G(j wc)` at `wc`. Written in the standard form
//! `C = Kp F(s)`, `F = 1 + 1/(Ti s) + Td s/(Td/N s + 1)` (terms absent as the type requires), the phase of
//! `F(j wc)` fixes the shape parameter (`Ti` for PI, `Td` for PD, `Ti` with `Td = α Ti` for PID/PIDF) and the
//! magnitude fixes `Kp`. Each `wc` therefore gives one controller (per ratio `α`) with exactly the target phase
//! margin at `wc`.
//!
//! Among the crossovers (a log grid over the plant's frequency range, refined around the best), `pidtune` keeps
//! the controllers that (i) close the loop stably (roots of `den_C den_G + num_C num_G`), (ii) keep the phase
//! margin at *every* gain crossover above the target, and (iii) keep the peak sensitivity `Ms = max |1/(1+L)|`
//! below `ms_max`; among those it picks the one with the largest integral gain `|Ki|` (the low-frequency
//! disturbance rejection, Astrom & Hagglund's criterion; for P and PD the largest `|Kp|`). This balance of speed
//! (high `Ki`) and robustness (margins, `Ms`) reproduces MATLAB's documented example: for `1/(s+1)^3`, PI,
//! MATLAB gives `Kp = 1.14`, `Ki = 0.454`, `wc = 0.52`, PM 60 degrees.
//!
//! The sign of the controller follows from `C*` and so negative-gain plants get negative gains. Non-minimum-phase,
//! integrating and unstable plants go through the same test (stability is checked on the closed-loop poles, so
//! the Nyquist count is implicit). At a fixed crossover (`TuneOptions::crossover`) where the target margin cannot
//! be met, the best design is returned, as MATLAB does, with a warning in the notes ([`TuneResult::warnings`])
//! carrying the margin achieved. Otherwise, when no candidate passes, the error reports the number of open-loop RHP poles
//! `P`, the fewest closed-loop RHP poles `Z` seen, and the net encirclements `N = P - Z` of `-1` (Nyquist).
//!
//! # MIGO (`migo`)
//! M-constrained integral gain optimization (Astrom, Panagopoulos & Hagglund 1998; Astrom & Hagglund 2006,
//! ch. 7): maximize `|Ki|` subject to `Ms <= ms_max` (1.4 by default) and closed-loop stability. For each `Ti`
//! (and ratio `Td/Ti` for PID), the largest admissible `|Kp|` is found by bisection; the best `Ti` by a log scan
//! refined locally.
//!
//! # SIMC (`simc`)
//! Skogestad's rules (J. Process Control 13, 2003) from a first- or second-order-plus-dead-time model
//! `k e^{-θ s}/((τ1 s + 1)(τ2 s + 1))` (or the integrating `k e^{-θ s}/s`), obtained by the half rule
//! ([`half_rule`]) for plants with real poles: `Kc = τ1/(k (τc + θ))`, `Ti = min(τ1, 4 (τc + θ))`, `Td = τ2`
//! (series form), integrating: `Kc = 1/(k (τc + θ))`, `Ti = 4 (τc + θ)`. Default `τc = θ`.

use cefas_lti::response::margins::all_margins_tf;
use cefas_lti::{poly, Tf, C64};
use serde::{Deserialize, Serialize};

use crate::error::{ControlError, Result};
use crate::pid::{PidGains, SeriesPid};

/// Controller structure for tuning (MATLAB's `type` argument).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PidType {
    /// Proportional only.
    P,
    /// Integral only.
    I,
    /// Proportional-integral.
    PI,
    /// Proportional-derivative (ideal derivative).
    PD,
    /// PID with an ideal derivative (`Tf = 0`).
    PID,
    /// PID with a first-order derivative filter.
    PIDF,
}

impl PidType {
    /// Parses `p`, `i`, `pi`, `pd`, `pid`, `pidf` (case-insensitive).
    pub fn parse(s: &str) -> Result<Self> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "p" => PidType::P,
            "i" => PidType::I,
            "pi" => PidType::PI,
            "pd" => PidType::PD,
            "pid" => PidType::PID,
            "pidf" => PidType::PIDF,
            _ => {
                return Err(ControlError::invalid(
                    "type",
                    s,
                    "expected one of p, i, pi, pd, pid, pidf",
                ))
            }
        })
    }

    /// Upper-case name.
    pub fn name(&self) -> &'static str {
        match self {
            PidType::P => "P",
            PidType::I => "I",
            PidType::PI => "PI",
            PidType::PD => "PD",
            PidType::PID => "PID",
            PidType::PIDF => "PIDF",
        }
    }

    fn has_integral(&self) -> bool {
        matches!(self, PidType::I | PidType::PI | PidType::PID | PidType::PIDF)
    }
}

/// Options of [`pidtune`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneOptions {
    /// Target phase margin in degrees (MATLAB default 60).
    pub phase_margin: f64,
    /// Fixed crossover frequency in rad/s (None: chosen automatically).
    pub crossover: Option<f64>,
    /// Largest admissible peak sensitivity for the automatic choice (default 2.0, i.e. a modulus margin 0.5).
    pub ms_max: f64,
    /// Filter divisor `N = Td/Tf` of the PIDF design (default 10).
    pub filter_divisor: f64,
    /// Ratios `Td/Ti` tried for PID/PIDF (default 0.25 (double real zero) down to 0.02).
    pub td_ti_ratios: Vec<f64>,
    /// Number of crossover frequencies in the search grid (default 240).
    pub grid: usize,
    /// Upper bound of the automatic crossover search in rad/s, e.g. a fraction of the Nyquist frequency of the
    /// controller's sample time (None: ten times the plant's fastest pole or zero).
    pub max_crossover: Option<f64>,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            phase_margin: 60.0,
            crossover: None,
            ms_max: 2.0,
            filter_divisor: 10.0,
            td_ti_ratios: vec![0.25, 0.18, 0.12, 0.08, 0.05, 0.02],
            grid: 240,
            max_crossover: None,
        }
    }
}

impl TuneOptions {
    fn validate(&self) -> Result<()> {
        if !(self.phase_margin.is_finite() && self.phase_margin > 0.0 && self.phase_margin < 90.0) {
            return Err(ControlError::invalid(
                "phase_margin",
                self.phase_margin,
                "must be in (0, 90) degrees",
            ));
        }
        if let Some(w) = self.crossover {
            if !(w.is_finite() && w > 0.0) {
                return Err(ControlError::invalid("crossover", w, "must be positive and finite"));
            }
        }
        if !(self.ms_max.is_finite() && self.ms_max > 1.0) {
            return Err(ControlError::invalid("ms_max", self.ms_max, "must be > 1"));
        }
        if !(self.filter_divisor.is_finite() && self.filter_divisor > 0.0) {
            return Err(ControlError::invalid(
                "filter_divisor",
                self.filter_divisor,
                "must be > 0",
            ));
        }
        if self.td_ti_ratios.is_empty() || self.td_ti_ratios.iter().any(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(ControlError::invalid(
                "td_ti_ratios",
                format!("{:?}", self.td_ti_ratios),
                "need at least one positive ratio",
            ));
        }
        if let Some(w) = self.max_crossover {
            if !(w.is_finite() && w > 0.0) {
                return Err(ControlError::invalid("max_crossover", w, "must be positive and finite"));
            }
        }
        if self.grid < 10 {
            return Err(ControlError::invalid("grid", self.grid, "need at least 10 points"));
        }
        Ok(())
    }
}

/// Stability and robustness of a loop `L = C G`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopReport {
    /// Whether all closed-loop poles are in the open left half-plane.
    pub stable: bool,
    /// Closed-loop poles in the closed right half-plane (Nyquist's Z).
    pub closed_loop_rhp_poles: usize,
    /// Open-loop poles in the open right half-plane (Nyquist's P).
    pub open_loop_rhp_poles: usize,
    /// Net counter-clockwise encirclements of -1 implied by the argument principle, `N = P - Z`.
    pub encirclements: i64,
    /// Gain crossover frequencies (rad/s), increasing (including `w = 0` first when `L(0) = -1`).
    pub gain_crossovers: Vec<f64>,
    /// The phase margin at each gain crossover, `(arg L mod 360) - 180` degrees in `[-180, 180)`, in the
    /// order of [`LoopReport::gain_crossovers`].
    #[serde(default)]
    pub phase_margins: Vec<f64>,
    /// Phase margin in degrees as python-control's `stability_margins` and MATLAB's `margin` choose it: the
    /// crossover with the smallest `|PM|` (inf: no crossover). Computed by
    /// [`cefas_lti::response::margins::all_margins_tf`] on `L = C G`.
    pub phase_margin: f64,
    /// The crossover of [`LoopReport::phase_margin`] (NaN: none).
    pub crossover: f64,
    /// Gain margin (absolute; inf: no phase crossover), the one nearest 1 in log scale.
    pub gain_margin: f64,
    /// Phase-crossover frequency of the gain margin.
    pub gain_margin_freq: f64,
    /// Peak sensitivity `max |1/(1+L)|`.
    pub ms: f64,
    /// Frequency of the peak sensitivity.
    pub ms_freq: f64,
    /// Closed-loop poles.
    pub closed_loop_poles: Vec<(f64, f64)>,
}

/// Prefix of the entries of [`TuneResult::notes`] that are warnings (see [`TuneResult::warnings`]).
pub const TUNE_WARNING_PREFIX: &str = "warning:";

/// The outcome of a tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneResult {
    /// Controller type.
    pub kind: PidType,
    /// Parallel gains.
    pub gains: PidGains,
    /// Design crossover (rad/s) where the target phase margin is met (NaN for MIGO/SIMC).
    pub design_crossover: f64,
    /// Loop analysis of the result.
    pub report: LoopReport,
    /// Notes on how the design was chosen.
    pub notes: Vec<String>,
}

impl TuneResult {
    /// The notes that are warnings (they start with [`TUNE_WARNING_PREFIX`]): e.g. a target phase margin that
    /// could not be met at a fixed crossover, with the margin achieved.
    pub fn warnings(&self) -> Vec<&str> {
        self.notes
            .iter()
            .filter(|n| n.starts_with(TUNE_WARNING_PREFIX))
            .map(|n| n.as_str())
            .collect()
    }
}

/// Characteristic frequencies of a model: magnitudes of nonzero poles and zeros.
fn features(g: &Tf) -> Result<Vec<f64>> {
    let mut f: Vec<f64> = g.poles()?.iter().chain(g.zeros()?.iter()).map(|z| z.norm()).collect();
    let mx = f.iter().cloned().fold(0.0, f64::max);
    f.retain(|&x| x > 1e-9 * mx.max(1e-300) && x.is_finite());
    if f.is_empty() {
        f.push(1.0);
    }
    f.sort_by(|a, b| a.partial_cmp(b).unwrap());
    Ok(f)
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    let (la, lb) = (a.ln(), b.ln());
    (0..n)
        .map(|k| (la + (lb - la) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

/// A frequency grid for loop analysis: log-spaced over the features' range with local refinement around
/// lightly damped poles and zeros.
fn analysis_grid(g: &Tf, extra: &[f64]) -> Result<Vec<f64>> {
    let mut f = features(g)?;
    f.extend(extra.iter().cloned().filter(|x| x.is_finite() && *x > 0.0));
    let lo = f.iter().cloned().fold(f64::INFINITY, f64::min) / 1000.0;
    let hi = f.iter().cloned().fold(0.0, f64::max) * 1000.0;
    let mut w = logspace(lo, hi, 1500);
    for z in g.poles()?.iter().chain(g.zeros()?.iter()) {
        let wn = z.norm();
        if wn > 0.0 && z.im.abs() > 0.0 {
            let width = (z.re.abs() * 20.0).max(wn * 1e-6).min(wn * 0.5);
            for k in 0..=80 {
                let x = wn - width + 2.0 * width * k as f64 / 80.0;
                if x > 0.0 {
                    w.push(x);
                }
            }
        }
    }
    w.sort_by(|a, b| a.partial_cmp(b).unwrap());
    w.dedup();
    Ok(w)
}

fn count_rhp(roots: &[C64]) -> usize {
    roots.iter().filter(|z| z.re >= 0.0).count()
}

/// The smallest (signed) phase margin over every gain crossover (inf without crossover): the tuning
/// criterion "the target margin at every crossover".
fn worst_phase_margin(rep: &LoopReport) -> f64 {
    rep.phase_margins.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Analyzes the loop `L = C G` under unity negative feedback: closed-loop poles (roots of
/// `den_C den_G + num_C num_G`), the Nyquist figures, the margins of
/// [`cefas_lti::response::margins::all_margins_tf`] on `L` (every crossing, `w = 0` included; the minimum
/// margins chosen as python-control's `stability_margins` and MATLAB's `margin` do: the phase margin of smallest
/// `|PM|`, the gain margin nearest 1 in log scale) and the peak sensitivity `Ms`.
pub fn analyze_loop(plant: &Tf, c: &PidGains) -> Result<LoopReport> {
    if !plant.domain().is_continuous() {
        return Err(ControlError::invalid(
            "plant",
            "discrete",
            "tuning needs a continuous-time plant",
        ));
    }
    let (cn, cd) = c.polynomials();
    let cl = poly::add(&poly::mul(&cd, plant.den()), &poly::mul(&cn, plant.num()));
    let cl = poly::trim(&cl);
    let clp = if poly::degree(&cl) == 0 {
        vec![]
    } else {
        poly::roots(&cl)?
    };
    let z = count_rhp(&clp);
    let p = plant.poles()?.iter().filter(|z| z.re > 0.0).count();
    let l = |w: f64| plant.freq_eval(w) * c.freq_eval(w);
    let extra: Vec<f64> = poly::roots(&cn).unwrap_or_default().iter().map(|z| z.norm()).collect();
    let grid = analysis_grid(plant, &extra)?;
    let vals: Vec<C64> = grid.iter().map(|&w| l(w)).collect();
    // Crossovers and margins: the one margin routine of cefas-lti on L = C G (every crossing, including
    // w = 0; improper loops of an ideal derivative too).
    let loop_tf = Tf::new(&poly::mul(&cn, plant.num()), &poly::mul(&cd, plant.den()))?;
    let all = all_margins_tf(&loop_tf)?;
    let min = all.minimum_with_endpoints();
    // The gain crossover at w = 0 (L(0) = -1), which python-control's lists leave out, is listed first.
    let mut crossings = all.pm_frequencies.clone();
    let mut phase_margins = all.phase_margins.clone();
    if let Some(pm0) = all.dc_gain_crossover {
        crossings.insert(0, 0.0);
        phase_margins.insert(0, pm0);
    }
    let (pm, wc) = (min.phase_margin, min.pm_frequency);
    let (gm, wgm) = (min.gain_margin, min.gm_frequency);
    // peak sensitivity, refined by golden section around the grid maximum
    let s = |w: f64| 1.0 / (l(w) + 1.0).norm();
    let mut kmax = 0;
    let mut smax = 0.0;
    for (k, v) in vals.iter().enumerate() {
        let sv = 1.0 / (v + 1.0).norm();
        if sv > smax {
            smax = sv;
            kmax = k;
        }
    }
    let mut ms_freq = grid[kmax];
    if kmax > 0 && kmax + 1 < grid.len() {
        let (mut a, mut b) = (grid[kmax - 1].ln(), grid[kmax + 1].ln());
        let gr = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..50 {
            let x1 = b - gr * (b - a);
            let x2 = a + gr * (b - a);
            if s(x1.exp()) > s(x2.exp()) {
                b = x2;
            } else {
                a = x1;
            }
        }
        let w = (0.5 * (a + b)).exp();
        if s(w) > smax {
            smax = s(w);
            ms_freq = w;
        }
    }
    Ok(LoopReport {
        stable: z == 0,
        closed_loop_rhp_poles: z,
        open_loop_rhp_poles: p,
        encirclements: p as i64 - z as i64,
        gain_crossovers: crossings,
        phase_margins,
        phase_margin: pm,
        crossover: wc,
        gain_margin: gm,
        gain_margin_freq: wgm,
        ms: smax,
        ms_freq,
        closed_loop_poles: clp.iter().map(|z| (z.re, z.im)).collect(),
    })
}

/// Solves `arg F(Ti) = phi` for a PIDF shape by scanning `Ti` and bisecting; returns all roots.
fn solve_pidf_ti(w: f64, phi: f64, alpha: f64, nr: f64) -> Vec<f64> {
    let f = |ti: f64| {
        let s = C64::new(0.0, w);
        let td = alpha * ti;
        let val = C64::new(1.0, 0.0) + 1.0 / (s * ti) + s * td / (s * (td / nr) + 1.0);
        val.arg() - phi
    };
    let tis = logspace(1e-3 / w, 1e4 / w, 200);
    let mut out = vec![];
    for k in 1..tis.len() {
        let (a, b) = (f(tis[k - 1]), f(tis[k]));
        if a * b <= 0.0 && (a - b).abs() < 1.0 {
            let (mut lo, mut hi) = (tis[k - 1].ln(), tis[k].ln());
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if (f(mid.exp()) > 0.0) == (a > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push((0.5 * (lo + hi)).exp());
        }
    }
    out
}

/// The controllers of the given type that put `L(j w) = e^{j(-π + φm)}` exactly (one per shape solution).
pub fn controllers_at(plant: &Tf, kind: PidType, w: f64, pm_deg: f64, opts: &TuneOptions) -> Vec<PidGains> {
    let g = plant.freq_eval(w);
    if !(g.norm() > 0.0 && g.norm().is_finite()) {
        return vec![];
    }
    let target = C64::from_polar(1.0, -std::f64::consts::PI + pm_deg.to_radians()) / g;
    let sgn = if target.re >= 0.0 { 1.0 } else { -1.0 };
    let phi = (target * sgn).arg(); // in (-90, 90] degrees
    let mag = target.norm();
    let mut out = vec![];
    let tol = 1e-9;
    match kind {
        PidType::P => {
            if phi.abs() < 1e-6 {
                out.push(PidGains {
                    kp: sgn * mag,
                    ki: 0.0,
                    kd: 0.0,
                    tf: 0.0,
                });
            }
        }
        PidType::I => {
            // C = Ki/(j w): arg = -90 (Ki > 0) or +90 (Ki < 0); need Re(target) = 0
            if target.re.abs() < 1e-6 * mag {
                out.push(PidGains {
                    kp: 0.0,
                    ki: -w * target.im,
                    kd: 0.0,
                    tf: 0.0,
                });
            }
        }
        PidType::PI => {
            if phi < -tol && phi > -std::f64::consts::FRAC_PI_2 + tol {
                let ti = 1.0 / (w * (-phi).tan());
                let f = C64::new(1.0, -1.0 / (w * ti));
                let kp = sgn * mag / f.norm();
                out.push(PidGains {
                    kp,
                    ki: kp / ti,
                    kd: 0.0,
                    tf: 0.0,
                });
            }
        }
        PidType::PD => {
            if phi > tol && phi < std::f64::consts::FRAC_PI_2 - tol {
                let td = phi.tan() / w;
                let kp = sgn * mag / C64::new(1.0, w * td).norm();
                out.push(PidGains {
                    kp,
                    ki: 0.0,
                    kd: kp * td,
                    tf: 0.0,
                });
            }
        }
        PidType::PID => {
            let x = phi.tan();
            for &a in &opts.td_ti_ratios {
                if phi.abs() < std::f64::consts::FRAC_PI_2 - tol {
                    let ti = (x + (x * x + 4.0 * a).sqrt()) / (2.0 * a * w);
                    let td = a * ti;
                    let f = C64::new(1.0, w * td - 1.0 / (w * ti));
                    let kp = sgn * mag / f.norm();
                    out.push(PidGains {
                        kp,
                        ki: kp / ti,
                        kd: kp * td,
                        tf: 0.0,
                    });
                }
            }
        }
        PidType::PIDF => {
            let nr = opts.filter_divisor;
            for &a in &opts.td_ti_ratios {
                for ti in solve_pidf_ti(w, phi, a, nr) {
                    let s = C64::new(0.0, w);
                    let td = a * ti;
                    let f = C64::new(1.0, 0.0) + 1.0 / (s * ti) + s * td / (s * (td / nr) + 1.0);
                    let kp = sgn * mag / f.norm();
                    out.push(PidGains {
                        kp,
                        ki: kp / ti,
                        kd: kp * td,
                        tf: td / nr,
                    });
                }
            }
        }
    }
    out.retain(|g| g.kp.is_finite() && g.ki.is_finite() && g.kd.is_finite() && g.tf.is_finite());
    out
}

/// The frequencies where a one-parameter type (P, I) can meet the phase target: zeros of the phase error.
fn exact_crossovers(plant: &Tf, kind: PidType, pm_deg: f64, grid: &[f64]) -> Vec<f64> {
    let err = |w: f64| {
        let target = C64::from_polar(1.0, -std::f64::consts::PI + pm_deg.to_radians()) / plant.freq_eval(w);
        match kind {
            PidType::P => target.im / target.norm(),
            _ => target.re / target.norm(),
        }
    };
    let mut out = vec![];
    for k in 1..grid.len() {
        let (a, b) = (err(grid[k - 1]), err(grid[k]));
        if a * b <= 0.0 && a.is_finite() && b.is_finite() {
            let (mut lo, mut hi) = (grid[k - 1].ln(), grid[k].ln());
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if (err(mid.exp()) > 0.0) == (a > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let w = (0.5 * (lo + hi)).exp();
            // reject the spurious sign change where the target's phase jumps by 180 degrees
            if err(w).abs() < 1e-6 {
                out.push(w);
            }
        }
    }
    out
}

struct Candidate {
    gains: PidGains,
    w: f64,
    report: LoopReport,
    score: f64,
}

fn score(kind: PidType, g: &PidGains) -> f64 {
    if kind.has_integral() {
        g.ki.abs()
    } else {
        g.kp.abs()
    }
}

/// MATLAB-like automatic tuning; see the module documentation.
pub fn pidtune(plant: &Tf, kind: PidType, opts: &TuneOptions) -> Result<TuneResult> {
    opts.validate()?;
    if !plant.domain().is_continuous() {
        return Err(ControlError::invalid(
            "plant",
            "discrete",
            "pidtune needs a continuous-time plant",
        ));
    }
    if !plant.is_proper() {
        return Err(ControlError::invalid("plant", plant, "the plant must be proper"));
    }
    let feats = features(plant)?;
    let w_lo = feats[0] / 100.0;
    let mut w_hi = feats[feats.len() - 1] * 10.0;
    if let Some(m) = opts.max_crossover {
        w_hi = m;
    }
    let w_lo = w_lo.min(w_hi / 1e4);
    let pm = opts.phase_margin;
    let grid = match opts.crossover {
        Some(w) => vec![w],
        None => logspace(w_lo, w_hi, opts.grid),
    };
    let mut best: Option<Candidate> = None;
    let mut fewest_rhp: Option<LoopReport> = None;
    let mut examined = 0usize;
    let mut evaluate = |w: f64, best: &mut Option<Candidate>, fewest: &mut Option<LoopReport>| -> Result<()> {
        for gains in controllers_at(plant, kind, w, pm, opts) {
            examined += 1;
            let rep = match analyze_loop(plant, &gains) {
                Ok(r) => r,
                Err(_) => continue,
            };
            if fewest
                .as_ref()
                .is_none_or(|f| rep.closed_loop_rhp_poles < f.closed_loop_rhp_poles)
            {
                *fewest = Some(rep.clone());
            }
            let ok = rep.stable
                && worst_phase_margin(&rep) >= pm - 0.5
                && (opts.crossover.is_some() || rep.ms <= opts.ms_max);
            if ok {
                let sc = score(kind, &gains);
                if best.as_ref().is_none_or(|b| sc > b.score) {
                    *best = Some(Candidate {
                        gains,
                        w,
                        report: rep,
                        score: sc,
                    });
                }
            }
        }
        Ok(())
    };
    let mut notes = vec![];
    match kind {
        PidType::P | PidType::I if opts.crossover.is_none() => {
            let fine = logspace(w_lo, w_hi, opts.grid * 8);
            for w in exact_crossovers(plant, kind, pm, &fine) {
                evaluate(w, &mut best, &mut fewest_rhp)?;
            }
        }
        _ => {
            for &w in &grid {
                evaluate(w, &mut best, &mut fewest_rhp)?;
            }
            if opts.crossover.is_none() {
                if let Some(b) = best.as_ref() {
                    // local refinement around the best grid crossover
                    let r = (w_hi / w_lo).powf(1.0 / (opts.grid - 1) as f64);
                    let fine = logspace(b.w / r, b.w * r, 41);
                    for w in fine {
                        evaluate(w, &mut best, &mut fewest_rhp)?;
                    }
                }
            }
        }
    }
    if best.is_none() {
        if let Some(w) = opts.crossover {
            // MATLAB's behaviour at a fixed crossover: when the target phase margin cannot be met, return the
            // best design and say so. Lower the target degree by degree and keep the first target whose
            // controllers close the loop stably with that margin at every crossover.
            let mut t = pm.ceil() - 1.0;
            while t >= 1.0 && best.is_none() {
                for gains in controllers_at(plant, kind, w, t, opts) {
                    examined += 1;
                    let Ok(rep) = analyze_loop(plant, &gains) else {
                        continue;
                    };
                    if rep.stable && worst_phase_margin(&rep) >= t - 0.5 {
                        let sc = score(kind, &gains);
                        if best.as_ref().is_none_or(|b| sc > b.score) {
                            best = Some(Candidate {
                                gains,
                                w,
                                report: rep,
                                score: sc,
                            });
                        }
                    }
                }
                t -= 1.0;
            }
            if let Some(b) = best.as_ref() {
                notes.push(format!(
                    "{TUNE_WARNING_PREFIX} the target phase margin {pm} deg cannot be met at the crossover {w:.4e}                      rad/s with a stabilizing {} controller; returning the best design found, phase margin {:.3}                      deg (smallest over the gain crossovers {:.3} deg)",
                    kind.name(),
                    b.report.phase_margin,
                    worst_phase_margin(&b.report)
                ));
            }
        }
    }
    match best {
        Some(b) => {
            notes.push(format!(
                "crossover {:.4e} rad/s chosen among {} candidates: largest |{}| with phase margin >= {} deg at \
                 every crossover, Ms <= {}, closed loop stable",
                b.w,
                examined,
                if kind.has_integral() { "Ki" } else { "Kp" },
                pm,
                opts.ms_max
            ));
            Ok(TuneResult {
                kind,
                gains: b.gains,
                design_crossover: b.w,
                report: b.report,
                notes,
            })
        }
        None => {
            let p = plant.poles()?.iter().filter(|z| z.re > 0.0).count();
            let (z, n) = match &fewest_rhp {
                Some(r) => (r.closed_loop_rhp_poles, r.encirclements),
                None => (usize::MAX, 0),
            };
            let nmp = plant.zeros()?.iter().filter(|z| z.re > 0.0).count();
            let mut reason =
                format!(
                "none of {examined} {} controllers meeting phase margin {pm} deg at a crossover in [{:.3e}, {:.3e}] \
                 rad/s closed the loop stably with that margin at every crossover{}",
                kind.name(),
                if opts.crossover.is_some() { grid[0] } else { w_lo },
                if opts.crossover.is_some() { grid[0] } else { w_hi },
                if opts.crossover.is_some() { "" } else { " and Ms <= ms_max" }
            );
            if p > 0 {
                reason.push_str(&format!(
                    "; the plant has {p} unstable poles, so stability needs {p} counter-clockwise encirclements of -1"
                ));
            }
            if nmp > 0 {
                reason.push_str(&format!(
                    "; {nmp} right-half-plane zeros limit the achievable crossover"
                ));
            }
            Err(ControlError::NoStabilizingController {
                controller: kind.name().into(),
                reason,
                open_loop_rhp_poles: p,
                best_closed_loop_rhp_poles: if z == usize::MAX { 0 } else { z },
                encirclements: n,
            })
        }
    }
}

/// Searches a log grid of gains (signs both ways) for any stabilizing controller of the type, ignoring margins.
/// Returns the gains with the smallest Ms among the stabilizing ones, or an error with the Nyquist figures of the
/// best (fewest closed-loop RHP poles) candidate.
pub fn find_stabilizing(
    plant: &Tf,
    kind: PidType,
    decades: (f64, f64),
    points: usize,
) -> Result<(PidGains, LoopReport)> {
    let (lo, hi) = decades;
    if lo.is_nan() || hi.is_nan() || lo >= hi || points < 2 {
        return Err(ControlError::invalid(
            "decades",
            format!("{lo}..{hi}"),
            "need lo < hi and >= 2 points",
        ));
    }
    let mags = logspace(10f64.powf(lo), 10f64.powf(hi), points);
    let vals: Vec<f64> = mags.iter().flat_map(|&m| [m, -m]).collect();
    let zero = [0.0];
    let (kps, kis, kds): (&[f64], &[f64], &[f64]) = match kind {
        PidType::P => (&vals, &zero, &zero),
        PidType::I => (&zero, &vals, &zero),
        PidType::PI => (&vals, &vals, &zero),
        PidType::PD => (&vals, &zero, &vals),
        PidType::PID | PidType::PIDF => (&vals, &vals, &vals),
    };
    let mut best: Option<(PidGains, LoopReport)> = None;
    let mut fewest: Option<LoopReport> = None;
    let (cn_d, pn, pd) = (plant.den(), plant.num(), plant.den());
    let _ = cn_d;
    for &kp in kps {
        for &ki in kis {
            for &kd in kds {
                let g = PidGains { kp, ki, kd, tf: 0.0 };
                let (cn, cd) = g.polynomials();
                let cl = poly::trim(&poly::add(&poly::mul(&cd, pd), &poly::mul(&cn, pn)));
                let roots = if poly::degree(&cl) == 0 {
                    vec![]
                } else {
                    poly::roots(&cl)?
                };
                let z = count_rhp(&roots);
                if z == 0 {
                    let rep = analyze_loop(plant, &g)?;
                    if best.as_ref().is_none_or(|b| rep.ms < b.1.ms) {
                        best = Some((g, rep));
                    }
                } else if fewest.as_ref().is_none_or(|f| z < f.closed_loop_rhp_poles) {
                    fewest = Some(analyze_loop(plant, &g)?);
                }
            }
        }
    }
    match best {
        Some(b) => Ok(b),
        None => {
            let f = fewest.expect("grid is non-empty");
            Err(ControlError::NoStabilizingController {
                controller: kind.name().into(),
                reason: format!(
                    "no gain combination with magnitudes 1e{lo}..1e{hi} ({points} per decade range, both signs) \
                     stabilizes the loop"
                ),
                open_loop_rhp_poles: f.open_loop_rhp_poles,
                best_closed_loop_rhp_poles: f.closed_loop_rhp_poles,
                encirclements: f.encirclements,
            })
        }
    }
}

/// Options of [`migo`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MigoOptions {
    /// Peak sensitivity bound (default 1.4).
    pub ms_max: f64,
    /// Ratios `Td/Ti` tried for PID (default 0.25, 0.15, 0.08).
    pub td_ti_ratios: Vec<f64>,
    /// Filter divisor `N = Td/Tf` for PID (default 10).
    pub filter_divisor: f64,
    /// Number of `Ti` values scanned (default 60).
    pub grid: usize,
}

impl Default for MigoOptions {
    fn default() -> Self {
        MigoOptions {
            ms_max: 1.4,
            td_ti_ratios: vec![0.25, 0.15, 0.08],
            filter_divisor: 10.0,
            grid: 60,
        }
    }
}

/// M-constrained integral gain optimization for PI or PIDF (see the module documentation).
pub fn migo(plant: &Tf, kind: PidType, opts: &MigoOptions) -> Result<TuneResult> {
    if !(opts.ms_max.is_finite() && opts.ms_max > 1.0) {
        return Err(ControlError::invalid("ms_max", opts.ms_max, "must be > 1"));
    }
    if opts.grid < 5 {
        return Err(ControlError::invalid("grid", opts.grid, "need at least 5 points"));
    }
    let ratios: Vec<f64> = match kind {
        PidType::PI => vec![0.0],
        PidType::PID | PidType::PIDF => opts.td_ti_ratios.clone(),
        other => {
            return Err(ControlError::invalid(
                "type",
                other.name(),
                "MIGO tunes PI or PID (PIDF) controllers",
            ));
        }
    };
    let feats = features(plant)?;
    // sign of the low-frequency gain: lowest-order nonzero coefficients
    let lowest = |p: &[f64]| p.iter().rev().find(|&&c| c != 0.0).copied().unwrap_or(1.0);
    let sgn = (lowest(plant.num()) / lowest(plant.den())).signum();
    let tis = logspace(0.01 / feats[feats.len() - 1], 100.0 / feats[0], opts.grid);
    let make = |kp: f64, ti: f64, a: f64| {
        let td = a * ti;
        PidGains {
            kp,
            ki: kp / ti,
            kd: kp * td,
            tf: if td > 0.0 { td / opts.filter_divisor } else { 0.0 },
        }
    };
    let ok = |g: &PidGains| -> bool {
        match analyze_loop(plant, g) {
            Ok(r) => r.stable && r.ms <= opts.ms_max,
            Err(_) => false,
        }
    };
    // the largest admissible |Kp| for a shape (Ti, a)
    let max_kp = |ti: f64, a: f64| -> Option<f64> {
        // scale: 1/|G| at 1/Ti
        let g0 = plant.freq_eval(1.0 / ti).norm().max(1e-300);
        let mut lo = 1e-6 / g0;
        if !ok(&make(sgn * lo, ti, a)) {
            return None;
        }
        let mut hi = lo;
        let mut found = false;
        for _ in 0..60 {
            hi *= 2.0;
            if !ok(&make(sgn * hi, ti, a)) {
                found = true;
                break;
            }
            lo = hi;
        }
        if !found {
            return Some(lo);
        }
        for _ in 0..40 {
            let mid = (lo * hi).sqrt();
            if ok(&make(sgn * mid, ti, a)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    };
    let mut best: Option<(PidGains, f64, f64)> = None;
    for &a in &ratios {
        let mut local: Option<(usize, f64)> = None;
        for (k, &ti) in tis.iter().enumerate() {
            if let Some(kp) = max_kp(ti, a) {
                let ki = kp / ti;
                if local.is_none_or(|l| ki > l.1) {
                    local = Some((k, ki));
                }
            }
        }
        if let Some((k, _)) = local {
            let (t0, t1) = (tis[k.saturating_sub(1)], tis[(k + 1).min(tis.len() - 1)]);
            for ti in logspace(t0, t1, 21) {
                if let Some(kp) = max_kp(ti, a) {
                    let g = make(sgn * kp, ti, a);
                    if best.as_ref().is_none_or(|b| g.ki.abs() > b.0.ki.abs()) {
                        best = Some((g, ti, a));
                    }
                }
            }
        }
    }
    match best {
        Some((g, ti, a)) => {
            let report = analyze_loop(plant, &g)?;
            Ok(TuneResult {
                kind,
                gains: g,
                design_crossover: f64::NAN,
                report,
                notes: vec![format!(
                    "MIGO: max |Ki| s.t. Ms <= {}; Ti = {ti:.4e}, Td/Ti = {a}",
                    opts.ms_max
                )],
            })
        }
        None => {
            let rep = analyze_loop(plant, &make(sgn * 1e-12, tis[0], ratios[0]))?;
            Err(ControlError::NoStabilizingController {
                controller: format!("MIGO {}", kind.name()),
                reason: format!(
                    "no Ti in [{:.3e}, {:.3e}] admits a gain with Ms <= {}",
                    tis[0],
                    tis[tis.len() - 1],
                    opts.ms_max
                ),
                open_loop_rhp_poles: rep.open_loop_rhp_poles,
                best_closed_loop_rhp_poles: rep.closed_loop_rhp_poles,
                encirclements: rep.encirclements,
            })
        }
    }
}

/// A first/second-order-plus-dead-time approximation `k e^{-θ s}/((τ1 s + 1)(τ2 s + 1))`, or integrating
/// `k e^{-θ s}/s` when `integrating` (then `tau1`, `tau2` describe remaining lags).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Foptd {
    /// Gain (for an integrating plant, the velocity gain).
    pub k: f64,
    /// Dominant time constant.
    pub tau1: f64,
    /// Second time constant (0 for FOPTD).
    pub tau2: f64,
    /// Effective delay.
    pub theta: f64,
    /// Whether the plant integrates.
    pub integrating: bool,
}

/// Skogestad's half rule: real stable poles become time constants, the largest kept as `τ1` (and `τ2` for
/// SOPTD) with half of the next one added; the rest, right-half-plane zeros (`-T s + 1 ≈ e^{-T s}`) and true
/// delay go into `θ`. A left-half-plane zero `T0` is cancelled against the time constant just above it
/// (`(T0 s + 1)/(τ s + 1) ≈ 1/((τ - T0) s + 1)` for `τ > T0`, rule T2 of Skogestad 2003). Complex or unstable
/// poles are an error.
pub fn half_rule(plant: &Tf, second_order: bool) -> Result<Foptd> {
    let poles = plant.poles()?;
    let zeros = plant.zeros()?;
    let mut taus = vec![];
    let mut integrating = false;
    let scale = poles.iter().map(|p| p.norm()).fold(0.0, f64::max).max(1.0);
    for p in &poles {
        if p.im.abs() > 1e-9 * scale {
            return Err(ControlError::invalid(
                "plant",
                format!("pole {:.4e}{:+.4e}j", p.re, p.im),
                "the half rule needs real poles",
            ));
        }
        if p.re.abs() <= 1e-12 * scale {
            if integrating {
                return Err(ControlError::invalid(
                    "plant",
                    "double integrator",
                    "SIMC handles one integrator",
                ));
            }
            integrating = true;
        } else if p.re > 0.0 {
            return Err(ControlError::invalid(
                "plant",
                format!("pole {:.4e}", p.re),
                "unstable pole",
            ));
        } else {
            taus.push(-1.0 / p.re);
        }
    }
    let mut theta = 0.0;
    taus.sort_by(|a, b| b.partial_cmp(a).unwrap());
    for z in &zeros {
        if z.im.abs() > 1e-9 * scale {
            return Err(ControlError::invalid(
                "plant",
                "complex zeros",
                "the half rule needs real zeros",
            ));
        }
        if z.re > 0.0 {
            theta += 1.0 / z.re;
        } else if z.re < 0.0 {
            let t0 = -1.0 / z.re;
            // cancel against the smallest time constant larger than T0
            if let Some(i) = taus.iter().rposition(|&t| t > t0) {
                taus[i] -= t0;
            } else {
                return Err(ControlError::invalid(
                    "plant",
                    format!("zero {:.4e}", z.re),
                    "LHP zero faster than every pole",
                ));
            }
        }
    }
    taus.sort_by(|a, b| b.partial_cmp(a).unwrap());
    let keep = if second_order { 2 } else { 1 };
    let mut tau = [0.0, 0.0];
    for i in 0..taus.len() {
        if i < keep {
            tau[i] = taus[i];
        } else if i == keep {
            tau[keep - 1] += taus[i] / 2.0;
            theta += taus[i] / 2.0;
        } else {
            theta += taus[i];
        }
    }
    // gain: for an integrating plant, lim s G(s)
    let lowest = |p: &[f64]| p.iter().rev().find(|&&c| c != 0.0).copied().unwrap_or(0.0);
    let k = lowest(plant.num()) / lowest(plant.den());
    Ok(Foptd {
        k,
        tau1: tau[0],
        tau2: tau[1],
        theta,
        integrating,
    })
}

/// SIMC PI (`second_order = false`) or series PID (`true`) from an approximation; `tau_c = None` picks `θ`.
/// For an integrating model `tau1` is the largest remaining lag: added to the delay for PI, used as `Td` for PID.
/// The derivative filter of the PID is `Tf = Td/10`.
pub fn simc(model: &Foptd, tau_c: Option<f64>, second_order: bool) -> Result<PidGains> {
    let tc = tau_c.unwrap_or(model.theta);
    if !(tc.is_finite() && tc > 0.0) {
        return Err(ControlError::invalid(
            "tau_c",
            tc,
            "the closed-loop time constant must be positive (give tau_c when the delay is zero)",
        ));
    }
    if !(model.k.is_finite() && model.k != 0.0) {
        return Err(ControlError::invalid(
            "k",
            model.k,
            "the plant gain must be finite and nonzero",
        ));
    }
    let (kc, ti, td) = if model.integrating {
        // the largest remaining lag: into the delay for PI, the derivative time for PID
        let theta = if second_order {
            model.theta
        } else {
            model.theta + model.tau1
        };
        let td = if second_order { model.tau1 } else { 0.0 };
        (1.0 / (model.k * (tc + theta)), 4.0 * (tc + theta), td)
    } else {
        let td = if second_order { model.tau2 } else { 0.0 };
        (
            model.tau1 / (model.k * (tc + model.theta)),
            model.tau1.min(4.0 * (tc + model.theta)),
            td,
        )
    };
    PidGains::from_series(&SeriesPid {
        k: kc,
        ti,
        td,
        tf: if td > 0.0 { td / 10.0 } else { 0.0 },
    })
}
