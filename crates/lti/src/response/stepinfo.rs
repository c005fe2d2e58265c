//! Step-response characteristics with MATLAB's `stepinfo` definitions, located between samples.
//!
//! With `y_init` the value before the step (0 for a model), `y_final` the steady state (the DC gain for a
//! stable model) and `s = sign(y_final - y_init)`, `Delta = |y_final - y_init|`:
//!
//! - **RiseTime**: `t_hi - t_lo`, the first instants at which `y` reaches `y_init + 0.1 (y_final - y_init)` and
//!   `y_init + 0.9 (y_final - y_init)` (limits configurable);
//! - **SettlingTime**: the last instant at which the error `|y(t) - y_final|` leaves the band
//!   `0.02 Delta` (threshold configurable); 0 if the response never leaves it;
//! - **SettlingMin / SettlingMax**: the minimum and maximum of `y` once it has risen (`t >= t_hi`); for a
//!   response creeping monotonically to its final value the bound approached as `t -> inf` is `y_final`;
//! - **Overshoot**: `100 max(0, max_t s (y - y_final)) / Delta` percent;
//! - **Undershoot**: `100 max(0, max_t s (y_init - y)) / Delta` percent;
//! - **Peak**: `max_t |y(t) - y_init|` and **PeakTime** where it occurs. When that maximum is only approached
//!   as `t -> inf` (a response creeping up to its final value without overshoot, so that the sampled maximum
//!   is the last sample), Peak is the supremum `|y_final - y_init|` and PeakTime is `inf`: MATLAB's value would
//!   depend on the simulated horizon.
//!
//! Nothing is snapped to the grid. For a continuous model the response between samples is evaluated
//! exactly, `x(t_k + tau) = e^{A tau} x_k + int_0^tau e^{A s} ds B u`, and crossing instants are refined by
//! Brent's method, extrema by Brent's parabolic search; for sampled data ([`stepinfo_data`]) and discrete
//! models the response is interpolated linearly between samples. Unstable models (or a non-finite final value)
//! give NaN for every field, as MATLAB does; a zero step `Delta = 0` gives NaN for the fields relative to it.
//!
//! The horizon of a model's response is the automatic one of [`crate::response::time`], extended (doubled, up
//! to 8 times) until the response has stayed inside the settling band over its last fifth, on a grid of at
//! least 2000 points.

use crate::discretize::zoh_matrices;
use crate::error::{LtiError, Result};
use crate::linalg;
use crate::response::scalar::{brent_root, golden_max};
use crate::response::time::{default_horizon, step, ResponseKind};
use crate::{Ss, Tf};

/// Step-response characteristics (MATLAB `stepinfo` fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// 10 % to 90 % rise time (s).
    pub rise_time: f64,
    /// 2 % settling time (s).
    pub settling_time: f64,
    /// Minimum once risen.
    pub settling_min: f64,
    /// Maximum once risen.
    pub settling_max: f64,
    /// Overshoot in percent of `|y_final - y_init|`.
    pub overshoot: f64,
    /// Undershoot in percent of `|y_final - y_init|`.
    pub undershoot: f64,
    /// Peak `max |y - y_init|`.
    pub peak: f64,
    /// Time of the peak (s).
    pub peak_time: f64,
}

impl StepInfo {
    /// All fields NaN (unstable model).
    pub fn nan() -> Self {
        StepInfo {
            rise_time: f64::NAN,
            settling_time: f64::NAN,
            settling_min: f64::NAN,
            settling_max: f64::NAN,
            overshoot: f64::NAN,
            undershoot: f64::NAN,
            peak: f64::NAN,
            peak_time: f64::NAN,
        }
    }
}

/// Thresholds of [`stepinfo`] (MATLAB's `'SettlingTimeThreshold'` and `'RiseTimeLimits'`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfoOptions {
    /// Settling band as a fraction of `|y_final - y_init|` (default 0.02).
    pub settling_threshold: f64,
    /// Rise-time limits as fractions (default `(0.1, 0.9)`).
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

impl StepInfoOptions {
    fn validate(&self) -> Result<()> {
        let st = self.settling_threshold;
        if !(st > 0.0 && st < 1.0) {
            return Err(LtiError::invalid(
                "settling_threshold",
                format!("must be in (0, 1), got {st}"),
            ));
        }
        let (lo, hi) = self.rise_limits;
        if !(lo >= 0.0 && lo < hi && hi <= 1.0) {
            return Err(LtiError::invalid(
                "rise_limits",
                format!("need 0 <= low < high <= 1, got ({lo}, {hi})"),
            ));
        }
        Ok(())
    }
}

/// Characteristics from samples and an interval evaluator `eval(k, t)` valid on `[t[k], t[k+1]]`.
fn characteristics(
    t: &[f64],
    y: &[f64],
    y_final: f64,
    y_init: f64,
    opts: &StepInfoOptions,
    eval: &mut dyn FnMut(usize, f64) -> f64,
) -> StepInfo {
    let nt = t.len();
    let mut out = StepInfo::nan();
    if nt == 0 || !y_final.is_finite() || y.iter().any(|v| !v.is_finite()) {
        return out;
    }
    // Peak of |y - y_init| (refined around the best sample).
    let (peak_t, peak_v) = refined_extreme(
        t,
        y,
        &mut |k, tt| (eval(k, tt) - y_init).abs(),
        &|v| (v - y_init).abs(),
        0,
    );
    out.peak = peak_v;
    out.peak_time = peak_t;
    let delta = y_final - y_init;
    // A response whose largest deviation is its last sample, already within a small fraction of the final
    // value, approaches its peak |y_final - y_init| only as t -> inf: report that supremum, at t = inf, instead of
    // a value that depends on the simulated horizon.
    if nt > 1 && peak_t >= t[nt - 1] && (y[nt - 1] - y_final).abs() <= 0.5 * opts.settling_threshold * delta.abs() {
        out.peak = delta.abs();
        out.peak_time = f64::INFINITY;
    }
    if delta == 0.0 {
        return out;
    }
    let s = delta.signum();
    let ad = delta.abs();
    // Crossing of a level in the direction of the step (first time s (y - level) >= 0).
    let first_crossing = |level: f64, eval: &mut dyn FnMut(usize, f64) -> f64| -> Option<(usize, f64)> {
        let k = (0..nt).find(|&k| s * (y[k] - level) >= 0.0)?;
        if k == 0 {
            return Some((0, t[0]));
        }
        let mut f = |tt: f64| s * (eval(k - 1, tt) - level);
        let fa = s * (y[k - 1] - level);
        let fb = s * (y[k] - level);
        let tol = 1e-13 * t[k].abs().max(t[k] - t[k - 1]);
        Some((k, brent_root(&mut f, t[k - 1], t[k], fa, fb, tol)))
    };
    let lo = first_crossing(y_init + opts.rise_limits.0 * delta, eval);
    let hi = first_crossing(y_init + opts.rise_limits.1 * delta, eval);
    if let (Some((_, tlo)), Some((khi, thi))) = (lo, hi) {
        out.rise_time = thi - tlo;
        // Settling min/max over t >= t_hi: value at t_hi, later samples, refined extrema.
        let yhi = y_init + opts.rise_limits.1 * delta;
        let (mut mn, mut mx) = (yhi, yhi);
        for k in khi..nt {
            mn = mn.min(y[k]);
            mx = mx.max(y[k]);
        }
        let start = khi;
        let (_, m1) = refined_extreme(t, y, &mut |k, tt| eval(k, tt), &|v| v, start);
        let (_, m2) = refined_extreme(t, y, &mut |k, tt| -eval(k, tt), &|v| -v, start);
        out.settling_max = mx.max(m1);
        out.settling_min = mn.min(-m2);
        // Creeping up (down) to the final value: the supremum (infimum) is y_final, reached as t -> inf.
        let settled_end = (y[nt - 1] - y_final).abs() <= 0.5 * opts.settling_threshold * ad;
        if settled_end && out.settling_max == y[nt - 1] && y[nt - 1] <= y_final {
            out.settling_max = y_final;
        }
        if settled_end && out.settling_min == y[nt - 1] && y[nt - 1] >= y_final {
            out.settling_min = y_final;
        }
    }
    // Overshoot and undershoot from refined extremes of s*y.
    let (_, smax) = refined_extreme(t, y, &mut |k, tt| s * eval(k, tt), &|v| s * v, 0);
    let (_, smin_neg) = refined_extreme(t, y, &mut |k, tt| -s * eval(k, tt), &|v| -s * v, 0);
    out.overshoot = 100.0 * (smax - s * y_final).max(0.0) / ad;
    out.undershoot = 100.0 * (s * y_init + smin_neg).max(0.0) / ad;
    // Settling time: last sample outside the band, then the crossing into the band after it.
    let band = opts.settling_threshold * ad;
    let err = |v: f64| (v - y_final).abs() - band;
    match (0..nt).rev().find(|&k| err(y[k]) > 0.0) {
        None => out.settling_time = t[0],
        Some(k) if k + 1 == nt => out.settling_time = f64::NAN,
        Some(k) => {
            let mut f = |tt: f64| err(eval(k, tt));
            let tol = 1e-13 * t[k + 1].abs().max(t[k + 1] - t[k]);
            out.settling_time = brent_root(&mut f, t[k], t[k + 1], err(y[k]), err(y[k + 1]), tol);
            // An excursion out of the band between later samples (a peak between samples) moves it later.
            for kk in k + 1..nt.saturating_sub(1) {
                let a = err(y[kk]);
                let b = err(y[kk + 1]);
                if a.max(b) < -0.01 * band {
                    continue;
                }
                let (tm, vm) = golden_max(&mut |tt| err(eval(kk, tt)), t[kk], t[kk + 1]);
                if vm > 0.0 && a <= 0.0 && b <= 0.0 {
                    let mut f = |tt: f64| err(eval(kk, tt));
                    let tol = 1e-13 * t[kk + 1].abs();
                    out.settling_time = brent_root(&mut f, tm, t[kk + 1], vm, b, tol);
                }
            }
        }
    }
    out
}

/// The maximum over `t >= t[start]` of `g`, where `g(k, t)` evaluates on interval `k` and `gs` maps samples;
/// the best sample is refined on its two neighbouring intervals.
fn refined_extreme(
    t: &[f64],
    y: &[f64],
    g: &mut dyn FnMut(usize, f64) -> f64,
    gs: &dyn Fn(f64) -> f64,
    start: usize,
) -> (f64, f64) {
    let nt = t.len();
    let mut best = start;
    for k in start..nt {
        if gs(y[k]) > gs(y[best]) {
            best = k;
        }
    }
    let mut bt = t[best];
    let mut bv = gs(y[best]);
    if best > start {
        let (tt, v) = golden_max(&mut |x| g(best - 1, x), t[best - 1], t[best]);
        if v > bv {
            bt = tt;
            bv = v;
        }
    }
    if best + 1 < nt {
        let (tt, v) = golden_max(&mut |x| g(best, x), t[best], t[best + 1]);
        if v > bv {
            bt = tt;
            bv = v;
        }
    }
    (bt, bv)
}

/// Characteristics of sampled step-response data `y(t)` with given final and initial values (MATLAB
/// `stepinfo(y, t, yfinal, yinit)`), interpolating linearly between samples.
pub fn stepinfo_data(t: &[f64], y: &[f64], y_final: f64, y_init: f64, opts: &StepInfoOptions) -> Result<StepInfo> {
    opts.validate()?;
    if t.len() != y.len() {
        return Err(LtiError::dim("y (samples)", t.len(), y.len()));
    }
    if t.is_empty() {
        return Err(LtiError::invalid("t", "no samples"));
    }
    for k in 1..t.len() {
        if t[k] <= t[k - 1] {
            return Err(LtiError::invalid("t", format!("not strictly increasing at index {k}")));
        }
    }
    let mut lin = |k: usize, tt: f64| {
        if k + 1 >= t.len() {
            return y[t.len() - 1];
        }
        let f = (tt - t[k]) / (t[k + 1] - t[k]);
        y[k] + f * (y[k + 1] - y[k])
    };
    Ok(characteristics(t, y, y_final, y_init, opts, &mut lin))
}

/// Steady-state gain matrix `D - C A^{-1} B` (continuous) or `D + C (I - A)^{-1} B` (discrete).
fn dc_matrix(sys: &Ss) -> Result<linalg::Mat> {
    let n = sys.n_states();
    if n == 0 {
        return Ok(sys.d().clone());
    }
    let x = match sys.ts() {
        None => linalg::scale(&linalg::solve(sys.a(), sys.b())?, -1.0),
        Some(_) => linalg::solve(&(&linalg::eye(n) - sys.a()), sys.b())?,
    };
    Ok(sys.d() + &(sys.c() * &x))
}

/// From this many states on, the response between samples is interpolated by cubic Hermite polynomials
/// (values and exact derivatives `y' = C (A x + B u)` at the samples, error `O(h^4)`) instead of an exact
/// matrix exponential per evaluation.
const HERMITE_MIN_STATES: usize = 40;

/// [`StepInfo`] of every channel of a model, `out[i][j]` for output `i`, input `j` (MATLAB `stepinfo(sys)`).
pub fn stepinfo(sys: &Ss, opts: &StepInfoOptions) -> Result<Vec<Vec<StepInfo>>> {
    stepinfo_known_stability(sys, opts, None)
}

/// [`stepinfo`] with the stability decision supplied by the caller (`Some`) or computed from the poles of
/// `A` (`None`): a caller that knows it better (a Routh-Hurwitz test on the coefficients of a transfer
/// function whose multiple poles the eigenvalues scatter, e.g. `1/(s+1)^60`) passes it.
pub fn stepinfo_known_stability(
    sys: &Ss,
    opts: &StepInfoOptions,
    known_stable: Option<bool>,
) -> Result<Vec<Vec<StepInfo>>> {
    opts.validate()?;
    let (p, m, n) = (sys.n_outputs(), sys.n_inputs(), sys.n_states());
    // Stable with a margin: a rigid-body pole computed as -1e-13 is an integrator, not a stable mode.
    let anorm = linalg::norm1(sys.a());
    let stable = match known_stable {
        Some(s) => s,
        None => sys.poles()?.iter().all(|&z| match sys.ts() {
            None => z.re < -1e-12 * anorm.max(1e-300),
            Some(_) => z.norm() < 1.0 - 1e-12,
        }),
    };
    if !stable {
        return Ok(vec![vec![StepInfo::nan(); m]; p]);
    }
    let yf = dc_matrix(sys)?;
    let (tf0, h0) = default_horizon(sys, ResponseKind::Step)?;
    let mut tfinal = tf0;
    let grid = |tfinal: f64| -> Vec<f64> {
        match sys.ts() {
            Some(ts) => {
                // saturating: a horizon of 1e308 s must not overflow the count (or allocate it)
                let npts = ((tfinal / ts).ceil() as usize).saturating_add(1).clamp(20, 1_000_000);
                (0..npts).map(|k| k as f64 * ts).collect()
            }
            None => {
                let npts = ((tfinal / h0).ceil() as usize).saturating_add(1).clamp(2000, 20000);
                let h = tfinal / (npts - 1) as f64;
                (0..npts).map(|k| k as f64 * h).collect()
            }
        }
    };
    let mut t = grid(tfinal);
    let mut resp = step(sys, &t, true)?;
    for _ in 0..8 {
        let settled = (0..p).all(|i| {
            (0..m).all(|j| {
                let band = opts.settling_threshold * yf[(i, j)].abs();
                let y = &resp.y[i][j];
                let k0 = y.len() * 4 / 5;
                y[k0..].iter().all(|v| (v - yf[(i, j)]).abs() <= 0.5 * band)
            })
        });
        if settled {
            break;
        }
        tfinal *= 2.0;
        t = grid(tfinal);
        resp = step(sys, &t, true)?;
    }
    let xs = resp.x.as_ref().expect("states requested");
    let mut out = vec![vec![StepInfo::nan(); m]; p];
    for j in 0..m {
        for i in 0..p {
            let y = &resp.y[i][j];
            let ci: Vec<f64> = (0..n).map(|l| sys.c()[(i, l)]).collect();
            let dij = sys.d()[(i, j)];
            let info = match sys.ts() {
                Some(_) => stepinfo_data(&t, y, yf[(i, j)], 0.0, opts)?,
                None if n >= HERMITE_MIN_STATES => {
                    // dy/dt at the samples: (c_i A) x_k + c_i b_j, with the row c_i A formed once.
                    let ca: Vec<f64> = (0..n).map(|l| (0..n).map(|r| ci[r] * sys.a()[(r, l)]).sum()).collect();
                    let cb: f64 = (0..n).map(|r| ci[r] * sys.b()[(r, j)]).sum();
                    let ax: Vec<f64> = (0..t.len())
                        .map(|k| cb + (0..n).map(|l| ca[l] * xs[l][j][k]).sum::<f64>())
                        .collect();
                    let mut hermite = |k: usize, tt: f64| -> f64 {
                        if k + 1 >= t.len() {
                            return y[t.len() - 1];
                        }
                        let h = t[k + 1] - t[k];
                        let u = (tt - t[k]) / h;
                        let (u2, u3) = (u * u, u * u * u);
                        (2.0 * u3 - 3.0 * u2 + 1.0) * y[k]
                            + (u3 - 2.0 * u2 + u) * h * ax[k]
                            + (-2.0 * u3 + 3.0 * u2) * y[k + 1]
                            + (u3 - u2) * h * ax[k + 1]
                    };
                    characteristics(&t, y, yf[(i, j)], 0.0, opts, &mut hermite)
                }
                None => {
                    let mut exact = |k: usize, tt: f64| -> f64 {
                        let tau = tt - t[k];
                        if tau <= 0.0 {
                            return y[k];
                        }
                        match zoh_matrices(sys.a(), sys.b(), tau) {
                            Ok((ad, bd)) => {
                                let mut s = dij;
                                for r in 0..n {
                                    let mut xr = bd[(r, j)];
                                    for l in 0..n {
                                        xr += ad[(r, l)] * xs[l][j][k];
                                    }
                                    s += ci[r] * xr;
                                }
                                s
                            }
                            Err(_) => {
                                let f = tau / (t[k + 1] - t[k]);
                                y[k] + f * (y[k + 1] - y[k])
                            }
                        }
                    };
                    characteristics(&t, y, yf[(i, j)], 0.0, opts, &mut exact)
                }
            };
            out[i][j] = info;
        }
    }
    Ok(out)
}

/// [`stepinfo`] of a transfer function.
///
/// The realization is state-scaled ([`crate::balance::ssbal`], exact) before it is simulated, and the
/// stability of a continuous transfer function is decided by the Routh-Hurwitz test on its denominator where
/// that test is conclusive: the eigenvalues of a companion matrix scatter multiple poles by `eps^(1/k)`
/// (for `1/(s+1)^60` by about 0.5, some into the right half-plane) while the coefficients are stable.
pub fn stepinfo_tf(tf: &Tf, opts: &StepInfoOptions) -> Result<StepInfo> {
    let ss = crate::convert::tf2ss(tf)?;
    let ss = crate::balance::ssbal_model(&ss)?;
    let known = if tf.domain().is_continuous() {
        crate::response::margins::routh_hurwitz_decision(tf.den())
    } else {
        None
    };
    Ok(stepinfo_known_stability(&ss, opts, known)?[0][0])
}
