//! Frequency responses: [`freqresp`], [`bode`], [`nyquist`] and automatic frequency grids.
//!
//! For a state-space model `H(s) = C (sI - A)^{-1} B + D` is evaluated at `s = j w` (continuous) or
//! `z = e^{j w T}` (discrete) by one complex LU solve `(sI - A) X = B` per frequency (partial pivoting, on
//! buffers allocated once for the whole sweep), then `H = C X + D`. A transfer function is evaluated by Horner's
//! rule on numerator and denominator.
//!
//! Bode phase is `arg H` in degrees, unwrapped continuously along the grid (each step brought into
//! `(-180, 180]`, as `numpy.unwrap`), starting from the principal value at the first frequency.
//!
//! [`default_frequencies`] follows python-control's `_default_frequency_range`: the decades spanned by the
//! magnitudes of the nonzero poles and zeros (discrete ones mapped by `|ln z| / T`), one decade beyond on each
//! side rounded to whole decades, 1000 logarithmically spaced points; in discrete time the range includes
//! `0.9 pi/T` and is capped at the Nyquist frequency `pi / T`.
//! [`dense_frequencies`] adds points clustered around every lightly damped pole and zero (spacing proportional to
//! the damping), which the margin and peak searches need so that no narrow resonance is stepped over.

use crate::convert::tf2ss;
use crate::error::{check_finite, LtiError, Result};
use crate::response::cplx;
use crate::{Domain, Ss, Tf, C64};

/// Frequency response of a MIMO model, `h[i][j][k]` from input `j` to output `i` at `w[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct FreqResponse {
    /// Frequencies (rad/s).
    pub w: Vec<f64>,
    /// Complex response.
    pub h: Vec<Vec<Vec<C64>>>,
}

/// Bode data of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    /// Frequencies (rad/s).
    pub w: Vec<f64>,
    /// Magnitude `|H(jw)|` (absolute, not dB).
    pub mag: Vec<f64>,
    /// Phase in degrees, unwrapped.
    pub phase_deg: Vec<f64>,
}

/// Nyquist data of one channel: `H(jw)` for `w` in the grid (the mirror image for negative `w` is the conjugate).
#[derive(Debug, Clone, PartialEq)]
pub struct Nyquist {
    /// Frequencies (rad/s).
    pub w: Vec<f64>,
    /// Real parts.
    pub re: Vec<f64>,
    /// Imaginary parts.
    pub im: Vec<f64>,
}

fn check_w(w: &[f64]) -> Result<()> {
    check_finite("w", w)?;
    if let Some((k, v)) = w.iter().enumerate().find(|(_, v)| **v < 0.0) {
        return Err(LtiError::invalid(
            "w",
            format!("frequencies must be >= 0, w[{k}] = {v}"),
        ));
    }
    Ok(())
}

/// The complex point of the transfer variable at frequency `w`.
pub fn eval_point(domain: Domain, w: f64) -> C64 {
    match domain {
        Domain::Continuous => C64::new(0.0, w),
        Domain::Discrete { ts } => C64::from_polar(1.0, w * ts),
    }
}

/// `H(s)` at one complex point `s` for every channel, row-major `p x m`; `None` where `sI - A` is singular
/// (a pole at `s`). Uses caller buffers `mbuf` (`n*n`) and `rbuf` (`n*m`).
fn eval_ss_at(sys: &Ss, s: C64, mbuf: &mut [C64], rbuf: &mut [C64], out: &mut [C64]) -> bool {
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    for i in 0..n {
        for j in 0..n {
            mbuf[i * n + j] = C64::new(-a[(i, j)], 0.0);
        }
        mbuf[i * n + i] += s;
        for j in 0..m {
            rbuf[i * m + j] = C64::new(b[(i, j)], 0.0);
        }
    }
    let ok = n == 0 || cplx::solve_in_place(n, mbuf, m, rbuf);
    for i in 0..p {
        for j in 0..m {
            let mut acc = C64::new(d[(i, j)], 0.0);
            if ok {
                for l in 0..n {
                    acc += rbuf[l * m + j] * c[(i, l)];
                }
            } else {
                acc = C64::new(f64::INFINITY, f64::NAN);
            }
            out[i * m + j] = acc;
        }
    }
    ok
}

/// Evaluates every channel of `sys` at one complex point `s` (`H(s)`, row-major `p x m`).
pub fn eval_ss(sys: &Ss, s: C64) -> Vec<C64> {
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    let mut mb = vec![C64::new(0.0, 0.0); n * n];
    let mut rb = vec![C64::new(0.0, 0.0); n * m];
    let mut out = vec![C64::new(0.0, 0.0); p * m];
    eval_ss_at(sys, s, &mut mb, &mut rb, &mut out);
    out
}

/// From this many states on, [`freqresp`] evaluates in orthogonal Hessenberg coordinates
/// ([`crate::analysis::HessenbergSs`], Laub 1981): `O(n^2)` per frequency after one `O(n^3)` reduction.
pub const FREQRESP_HESSENBERG_MIN_STATES: usize = 40;

/// Frequency response of a state-space model at the frequencies `w` (rad/s, `>= 0`). A frequency at a pole
/// gives `inf + NaN j` in the affected entries.
pub fn freqresp(sys: &Ss, w: &[f64]) -> Result<FreqResponse> {
    check_w(w)?;
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    let mut h = vec![vec![vec![C64::new(0.0, 0.0); w.len()]; m]; p];
    if n >= FREQRESP_HESSENBERG_MIN_STATES {
        let hs = crate::analysis::HessenbergSs::new(sys);
        for (k, &wk) in w.iter().enumerate() {
            let out = hs
                .eval(eval_point(sys.domain(), wk))
                .unwrap_or_else(|| vec![C64::new(f64::INFINITY, f64::NAN); p * m]);
            for i in 0..p {
                for j in 0..m {
                    h[i][j][k] = out[i * m + j];
                }
            }
        }
        return Ok(FreqResponse { w: w.to_vec(), h });
    }
    let mut mb = vec![C64::new(0.0, 0.0); n * n];
    let mut rb = vec![C64::new(0.0, 0.0); n * m];
    let mut out = vec![C64::new(0.0, 0.0); p * m];
    for (k, &wk) in w.iter().enumerate() {
        eval_ss_at(sys, eval_point(sys.domain(), wk), &mut mb, &mut rb, &mut out);
        for i in 0..p {
            for j in 0..m {
                h[i][j][k] = out[i * m + j];
            }
        }
    }
    Ok(FreqResponse { w: w.to_vec(), h })
}

/// Frequency response of a transfer function at `w` (rad/s).
pub fn freqresp_tf(tf: &Tf, w: &[f64]) -> Result<Vec<C64>> {
    check_w(w)?;
    Ok(w.iter().map(|&wk| tf.freq_eval(wk)).collect())
}

/// Unwraps a phase sequence in degrees so that successive differences lie in `(-180, 180]` (as `numpy.unwrap`).
///
/// Non-finite entries (the phase at a pole or zero exactly on the grid, or of a response that overflowed)
/// stay NaN and are skipped: every other point is unwrapped against the last finite one before it, so one
/// bad point does not turn the rest of the curve into NaN.
pub fn unwrap_deg(phase: &mut [f64]) {
    let mut offset = 0.0;
    let mut prev_raw: Option<f64> = None;
    for p in phase.iter_mut() {
        if !p.is_finite() {
            *p = f64::NAN;
            continue;
        }
        let raw = *p;
        if let Some(pr) = prev_raw {
            let d = raw - pr;
            let mut dd = (d + 180.0).rem_euclid(360.0) - 180.0;
            if dd == -180.0 && d > 0.0 {
                dd = 180.0;
            }
            offset += dd - d;
        }
        prev_raw = Some(raw);
        *p = raw + offset;
    }
}

fn bode_from(w: &[f64], h: &[C64]) -> Bode {
    let mag = h.iter().map(|z| z.norm()).collect();
    let mut phase_deg: Vec<f64> = h.iter().map(|z| z.im.atan2(z.re).to_degrees()).collect();
    unwrap_deg(&mut phase_deg);
    Bode {
        w: w.to_vec(),
        mag,
        phase_deg,
    }
}

/// Bode data of every channel, `out[i][j]`.
pub fn bode(sys: &Ss, w: &[f64]) -> Result<Vec<Vec<Bode>>> {
    let f = freqresp(sys, w)?;
    Ok(f.h
        .iter()
        .map(|row| row.iter().map(|h| bode_from(w, h)).collect())
        .collect())
}

/// Bode data of a transfer function.
pub fn bode_tf(tf: &Tf, w: &[f64]) -> Result<Bode> {
    Ok(bode_from(w, &freqresp_tf(tf, w)?))
}

/// Nyquist data of a transfer function.
pub fn nyquist_tf(tf: &Tf, w: &[f64]) -> Result<Nyquist> {
    let h = freqresp_tf(tf, w)?;
    Ok(Nyquist {
        w: w.to_vec(),
        re: h.iter().map(|z| z.re).collect(),
        im: h.iter().map(|z| z.im).collect(),
    })
}

/// Nyquist data of channel `(i, j)` of a state-space model.
pub fn nyquist(sys: &Ss, i: usize, j: usize, w: &[f64]) -> Result<Nyquist> {
    let ch = sys.channel(i, j)?;
    let f = freqresp(&ch, w)?;
    let h = &f.h[0][0];
    Ok(Nyquist {
        w: w.to_vec(),
        re: h.iter().map(|z| z.re).collect(),
        im: h.iter().map(|z| z.im).collect(),
    })
}

/// Features (natural frequencies in rad/s and damping ratios) of poles and zeros for grid construction:
/// continuous roots as is, discrete ones mapped by `s = ln(z) / T`. Roots at the origin (magnitude `<= 1e-12`, or at `z = 1`) and
/// discrete roots on the negative real axis are skipped.
pub fn features(roots: &[C64], domain: Domain) -> Vec<(f64, f64)> {
    let mut out = vec![];
    for &r in roots {
        let s = match domain {
            Domain::Continuous => r,
            Domain::Discrete { ts } => {
                if r.norm() == 0.0 || (r.im.abs() < 1e-12 && r.re <= 0.0) || (r - C64::new(1.0, 0.0)).norm() < 1e-10 {
                    continue;
                }
                C64::new(r.norm().ln() / ts, r.im.atan2(r.re) / ts)
            }
        };
        let wn = s.norm();
        if !wn.is_finite() || wn <= 1e-12 {
            continue;
        }
        out.push((wn, (s.re.abs() / wn).min(1.0)));
    }
    out
}

fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![10f64.powf(a)];
    }
    (0..n)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / (n - 1) as f64))
        .collect()
}

/// The decade range `(lo, hi)` (log10 of rad/s) of the features, one decade beyond each side rounded to the
/// nearest integer (ties to even, as `numpy.rint`); `(-1, 1)` when there are none. In discrete time the range
/// is widened to include `0.9 pi/T` and capped at the Nyquist frequency `pi/T`.
pub fn feature_decades(feat: &[(f64, f64)], domain: Domain) -> (f64, f64) {
    let ws: Vec<f64> = feat.iter().map(|f| f.0).filter(|w| *w > 0.0).collect();
    let (mn, mx) = if ws.is_empty() {
        (1.0, 1.0)
    } else {
        (
            ws.iter().cloned().fold(f64::INFINITY, f64::min),
            ws.iter().cloned().fold(0.0, f64::max),
        )
    };
    let mut lo = (mn.log10() - 1.0).round_ties_even();
    let mut hi = (mx.log10() + 1.0).round_ties_even();
    if let Domain::Discrete { ts } = domain {
        let nyq = std::f64::consts::PI / ts;
        let fi = (0.9 * nyq).log10();
        lo = lo.min(fi);
        hi = hi.max(fi).min(nyq.log10());
        if lo >= hi {
            lo = hi - 3.0;
        }
    }
    (lo, hi)
}

/// Default Bode grid of a transfer function (1000 points; see the module docs).
pub fn default_frequencies_tf(tf: &Tf) -> Result<Vec<f64>> {
    let mut roots = tf.poles()?;
    roots.extend(tf.zeros()?);
    let (lo, hi) = feature_decades(&features(&roots, tf.domain()), tf.domain());
    Ok(logspace(lo, hi, 1000))
}

/// Default Bode grid of a state-space model (poles and, for SISO models, transmission zeros of its transfer
/// function).
pub fn default_frequencies(sys: &Ss) -> Result<Vec<f64>> {
    let mut roots = sys.poles()?;
    if sys.is_siso() && sys.n_states() > 0 {
        if sys.n_states() >= FREQRESP_HESSENBERG_MIN_STATES {
            // Invariant zeros: the numerator of a transfer function of this order is meaningless.
            roots.extend(crate::analysis::zeros(sys).unwrap_or_default());
        } else if let Ok(tf) = crate::convert::ss2tf(sys) {
            roots.extend(tf.zeros().unwrap_or_default());
        }
    }
    let (lo, hi) = feature_decades(&features(&roots, sys.domain()), sys.domain());
    Ok(logspace(lo, hi, 1000))
}

/// Options of [`auto_frequency_grid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutoGridOptions {
    /// Base density, logarithmically spaced points per decade (default 60).
    pub per_decade: usize,
    /// For a Nyquist plot: extend the upper end until the largest `|H|` has fallen below
    /// `origin_fraction` times its peak on the grid, i.e. the curve has reached the origin (default false:
    /// the Bode range of [`feature_decades`]).
    pub nyquist: bool,
    /// See [`AutoGridOptions::nyquist`] (default `1e-3`).
    pub origin_fraction: f64,
    /// Largest relative change `|H(w_{k+1}) - H(w_k)| / max(|H(w_k)|, |H(w_{k+1})|)` between neighbours after
    /// refinement (default 0.05), and 10 degrees of phase.
    pub max_step: f64,
    /// Upper bound on the number of points (default 20000).
    pub max_points: usize,
}

impl Default for AutoGridOptions {
    fn default() -> Self {
        AutoGridOptions {
            per_decade: 60,
            nyquist: false,
            origin_fraction: 1e-3,
            max_step: 0.05,
            max_points: 20000,
        }
    }
}

/// An adaptive frequency grid for Bode and Nyquist plots of a state-space model (largest channel entry).
///
/// 1. The range: the decades of the poles and invariant zeros (one beyond each side, [`feature_decades`]);
///    for `nyquist`, extended upwards decade by decade (up to 12) until `max_ij |H_ij|` is below
///    `origin_fraction` of its peak (the curve has reached the origin; a biproper model never does, so the
///    extension stops once `|H|` no longer changes by 0.1 % per decade).
/// 2. `per_decade` log-spaced points plus, around every pole or zero with damping `zeta < 0.3` and natural
///    frequency `w_n`, the points `w_n exp(0.2 zeta k)`, `|k| <= 30` (spacing proportional to the resonance
///    width `zeta w_n`, so the peak `1/(2 zeta)` of a resonance is met within 1 %).
/// 3. Refinement: every interval where the response moves by more than `max_step` relative (or 10 degrees of
///    phase), or where `|H| - 1` or `Im H` changes sign (a gain or phase crossing), is bisected
///    geometrically, at most 8 times and up to `max_points` points.
///
/// In discrete time the grid ends at the Nyquist frequency `pi/T`. Frequencies where `H` is not finite (a
/// pole on the imaginary axis) are left out.
pub fn auto_frequency_grid(sys: &Ss, opts: &AutoGridOptions) -> Result<Vec<f64>> {
    let mut roots = sys.poles()?;
    if sys.n_states() > 0 {
        roots.extend(crate::analysis::zeros(sys).unwrap_or_default());
    }
    let hs = crate::analysis::HessenbergSs::new(sys);
    let dom = sys.domain();
    let eval = move |w: f64| -> C64 {
        match hs.eval(eval_point(dom, w)) {
            Some(v) => v.into_iter().fold(C64::new(0.0, 0.0), |a, z| {
                if z.norm() > a.norm() || !z.re.is_finite() {
                    z
                } else {
                    a
                }
            }),
            None => C64::new(f64::INFINITY, f64::NAN),
        }
    };
    adaptive_grid(&eval, &features(&roots, dom), dom, opts)
}

/// [`auto_frequency_grid`] of a transfer function (poles and zeros from its polynomials; evaluation by
/// Horner's rule).
pub fn auto_frequency_grid_tf(tf: &Tf, opts: &AutoGridOptions) -> Result<Vec<f64>> {
    let mut roots = tf.poles()?;
    roots.extend(tf.zeros()?);
    adaptive_grid(&|w| tf.freq_eval(w), &features(&roots, tf.domain()), tf.domain(), opts)
}

fn adaptive_grid(
    eval: &dyn Fn(f64) -> C64,
    feat: &[(f64, f64)],
    dom: Domain,
    opts: &AutoGridOptions,
) -> Result<Vec<f64>> {
    if opts.per_decade < 2 || opts.max_points < 10 {
        return Err(LtiError::invalid(
            "grid options",
            format!(
                "need per_decade >= 2 and max_points >= 10, got {} and {}",
                opts.per_decade, opts.max_points
            ),
        ));
    }
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(opts.max_step) && positive(opts.origin_fraction)) {
        return Err(LtiError::invalid(
            "grid options",
            format!(
                "max_step and origin_fraction must be positive, got {} and {}",
                opts.max_step, opts.origin_fraction
            ),
        ));
    }
    let (lo, mut hi) = feature_decades(feat, dom);
    let nyq = dom.ts().map(|ts| std::f64::consts::PI / ts);
    if opts.nyquist && nyq.is_none() {
        let mut peak = 0.0f64;
        for w in logspace(lo, hi, ((hi - lo) * 20.0) as usize + 2) {
            let v = eval(w).norm();
            if v.is_finite() {
                peak = peak.max(v);
            }
        }
        for _ in 0..12 {
            let top = eval(10f64.powf(hi)).norm();
            let below = eval(10f64.powf(hi - 1.0)).norm();
            if !top.is_finite() || top <= opts.origin_fraction * peak || (top - below).abs() <= 1e-3 * top {
                break;
            }
            hi += 1.0;
        }
    }
    let mut w = dense_frequencies(feat, lo, hi, opts.per_decade);
    if let Some(nq) = nyq {
        w.retain(|x| *x < nq * (1.0 - 1e-12));
        w.push(nq);
    }
    let mut h: Vec<C64> = w.iter().map(|&x| eval(x)).collect();
    let needs = |a: C64, b: C64| -> bool {
        if !(a.re.is_finite() && a.im.is_finite() && b.re.is_finite() && b.im.is_finite()) {
            return false;
        }
        let scale = a.norm().max(b.norm());
        let moved = (b - a).norm() > opts.max_step * scale;
        let dphi = (b * a.conj()).arg().abs().to_degrees();
        let crossing = (a.norm() - 1.0) * (b.norm() - 1.0) < 0.0 || (a.im * b.im < 0.0 && a.re + b.re < 0.0);
        moved || dphi > 10.0 || crossing
    };
    for _ in 0..8 {
        let mut nw = Vec::with_capacity(w.len() * 2);
        let mut nh = Vec::with_capacity(w.len() * 2);
        let mut added = 0usize;
        for k in 0..w.len() {
            nw.push(w[k]);
            nh.push(h[k]);
            if k + 1 < w.len() && w.len() + added < opts.max_points && needs(h[k], h[k + 1]) {
                let mid = (w[k] * w[k + 1]).sqrt();
                if mid > w[k] && mid < w[k + 1] {
                    nw.push(mid);
                    nh.push(eval(mid));
                    added += 1;
                }
            }
        }
        w = nw;
        h = nh;
        if added == 0 {
            break;
        }
    }
    Ok(w.into_iter()
        .zip(h)
        .filter(|(_, z)| z.re.is_finite() && z.im.is_finite())
        .map(|(x, _)| x)
        .collect())
}

/// [`dense_frequencies`] with the clusters limited to features of damping below `zeta_max`, `+-half_steps`
/// steps of `0.2 zeta w_n` each.
pub fn dense_frequencies_clustered(
    feat: &[(f64, f64)],
    lo: f64,
    hi: f64,
    per_decade: usize,
    zeta_max: f64,
    half_steps: i32,
) -> Vec<f64> {
    // clamped: a non-finite or absurd range of decades must not overflow the count (or allocate it)
    let n = (((hi - lo) * per_decade as f64).ceil() as usize).clamp(2, 1_000_000) + 1;
    let mut w = logspace(lo, hi, n);
    let (wl, wh) = (10f64.powf(lo), 10f64.powf(hi));
    for &(wn, zeta) in feat {
        let z = zeta.max(1e-9);
        if z > zeta_max {
            continue;
        }
        for k in -half_steps..=half_steps {
            let x = wn * (0.2 * z * k as f64).exp();
            if x > wl && x < wh {
                w.push(x);
            }
        }
    }
    w.sort_by(|a, b| a.total_cmp(b));
    w.dedup_by(|a, b| (*a - *b).abs() <= 1e-15 * b.abs());
    w
}

/// A dense, sorted grid over `[10^lo, 10^hi]`: `per_decade` log-spaced points plus clusters around each
/// feature `(wn, zeta)` spaced by `0.2 max(zeta, 1e-9) wn` out to `+-30` steps.
pub fn dense_frequencies(feat: &[(f64, f64)], lo: f64, hi: f64, per_decade: usize) -> Vec<f64> {
    // clamped: a non-finite or absurd range of decades must not overflow the count (or allocate it)
    let n = (((hi - lo) * per_decade as f64).ceil() as usize).clamp(2, 1_000_000) + 1;
    let mut w = logspace(lo, hi, n);
    let (wl, wh) = (10f64.powf(lo), 10f64.powf(hi));
    for &(wn, zeta) in feat {
        let z = zeta.max(1e-9);
        if z > 0.3 {
            continue;
        }
        for k in -30i32..=30 {
            let x = wn * (0.2 * z * k as f64).exp();
            if x > wl && x < wh {
                w.push(x);
            }
        }
    }
    // a non-finite range (a sample time of 1e-308) gives non-finite points: dropped, never compared
    w.retain(|x| x.is_finite());
    w.sort_by(|a, b| a.total_cmp(b));
    w.dedup_by(|a, b| (*a - *b).abs() <= 1e-15 * b.abs());
    w
}

/// Convenience: realization of a transfer function for the state-space paths.
pub fn tf_ss(tf: &Tf) -> Result<Ss> {
    tf2ss(tf)
}
