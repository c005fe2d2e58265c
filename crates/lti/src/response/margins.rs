//! Stability margins of a SISO loop `L`: every gain and phase crossover, the minimum margins (MATLAB
//! `margin` / `allmargin`, python-control `stability_margins`), sensitivity peaks and the disk margin.
//!
//! # Crossovers
//! On a dense grid over the decades of the poles and zeros of `L` (see
//! [`crate::response::freq::dense_frequencies`]: 400 points per decade plus clusters around lightly damped
//! roots; extended upwards while `|L| > 1` at the top), every sign change is bracketed and refined by Brent's
//! method to `1e-14` relative in frequency:
//!
//! - **gain crossovers** `w_c`: zeros of `ln |L(jw)|`; the phase margin there is
//!   `PM = (arg L(j w_c) mod 360) - 180` degrees, in `[-180, 180)`;
//! - **phase crossovers** `w_180`: zeros of `sin arg L(jw) = Im L / |L|` where `Re L <= 0` (the negative real
//!   axis), including `w = 0` when `L(0)` is finite and `<= 0`; the gain margin there is the ratio
//!   `GM = 1 / |L(j w_180)|`. Spurious sign changes at imaginary-axis poles or zeros are discarded by checking
//!   that the refined point has `|Im L| <= 1e-6 |L|`.
//! - **stability margin**: interior local minima of `|1 + L(jw)|` that dip at least `1e-9` (relative) below
//!   their grid neighbours, refined by Brent's parabolic search.
//!
//! In discrete time the Nyquist frequency `pi/T`, where `|1 + L|` is stationary, is a stability-margin
//! candidate too. The grid is also extended downwards while `|L|` still approaches 1 towards low frequencies (integrators
//! put the gain crossover below the lowest pole or zero).
//!
//! The minimum margins follow python-control's `stability_margins`: the gain margin closest to 1 in
//! `|ln GM|`, the phase margin smallest in `|PM|`, the smallest stability margin; `inf` (frequency NaN) when
//! there is no crossing. In discrete time the frequency runs over `[0, pi/T)`.
//!
//! # Sensitivity peaks and disk margin
//! `Ms = sup_w |S(jw)|`, `S = 1/(1 + L)`, and `Mt = sup_w |T(jw)|`, `T = L/(1 + L)`, over `w in [0, inf)`
//! (endpoints included), located on the dense grid and refined. The balanced (skew `sigma = 0`) disk margin of
//! Seiler, Packard and Gahinet, "An introduction to disk margins", IEEE Control Systems Magazine 40(5), 2020,
//! is `alpha = 1 / ||S - I/2||_inf = 2 / ||S - T||_inf` (with `S - T = (1 - L)/(1 + L)`), and 0 when the
//! closed loop is unstable. The loop then tolerates simultaneous gain and phase variations
//! `f = (1 + delta/2)/(1 - delta/2)`, `|delta| < alpha`: gains in `[(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)]`
//! (upper infinite for `alpha >= 2`) or phases within `+-2 atan(alpha/2)`.

use crate::error::{LtiError, Result};
use crate::poly;
use crate::response::freq::{dense_frequencies, eval_point, eval_ss, feature_decades, features};
use crate::response::scalar::{brent_root, golden_max};
use crate::{Domain, Ss, Tf, C64};

/// The minimum margins (MATLAB `margin`, python-control `stability_margins(returnall=False)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Gain margin as a ratio (not dB); `inf` if the phase never crosses -180 degrees.
    pub gain_margin: f64,
    /// Phase crossover frequency of `gain_margin` (rad/s); NaN if none.
    pub gm_frequency: f64,
    /// Phase margin in degrees; `inf` if the gain never crosses 1.
    pub phase_margin: f64,
    /// Gain crossover frequency of `phase_margin` (rad/s); NaN if none.
    pub pm_frequency: f64,
    /// Stability (vector) margin `min |1 + L|` over the interior local minima; `inf` if none.
    pub stability_margin: f64,
    /// Frequency of `stability_margin`; NaN if none.
    pub sm_frequency: f64,
}

/// All crossings (MATLAB `allmargin`, python-control `stability_margins(returnall=True)`), each list sorted by
/// frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct AllMargins {
    /// Gain margins (ratios) at the phase crossovers.
    pub gain_margins: Vec<f64>,
    /// Phase crossover frequencies.
    pub gm_frequencies: Vec<f64>,
    /// Phase margins (degrees) at the gain crossovers.
    pub phase_margins: Vec<f64>,
    /// Gain crossover frequencies.
    pub pm_frequencies: Vec<f64>,
    /// Local minima of `|1 + L|`.
    pub stability_margins: Vec<f64>,
    /// Their frequencies.
    pub sm_frequencies: Vec<f64>,
    /// Whether the unity negative feedback loop around `L` is stable.
    pub closed_loop_stable: bool,
}

impl AllMargins {
    /// The minimum margins chosen as python-control does (see the module docs).
    pub fn minimum(&self) -> Margins {
        let mut m = Margins {
            gain_margin: f64::INFINITY,
            gm_frequency: f64::NAN,
            phase_margin: f64::INFINITY,
            pm_frequency: f64::NAN,
            stability_margin: f64::INFINITY,
            sm_frequency: f64::NAN,
        };
        if self.gain_margins.iter().any(|g| g.is_finite()) {
            let mut best = f64::INFINITY;
            for (g, w) in self.gain_margins.iter().zip(&self.gm_frequencies) {
                let d = g.ln().abs();
                if d < best {
                    best = d;
                    m.gain_margin = *g;
                    m.gm_frequency = *w;
                }
            }
        }
        let mut best = f64::INFINITY;
        for (p, w) in self.phase_margins.iter().zip(&self.pm_frequencies) {
            if p.abs() < best {
                best = p.abs();
                m.phase_margin = *p;
                m.pm_frequency = *w;
            }
        }
        for (s, w) in self.stability_margins.iter().zip(&self.sm_frequencies) {
            if *s < m.stability_margin {
                m.stability_margin = *s;
                m.sm_frequency = *w;
            }
        }
        m
    }
}

/// Sensitivity peaks of the unity feedback loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensitivityPeaks {
    /// `Ms = sup |1/(1 + L)|`.
    pub ms: f64,
    /// Frequency of `Ms` (rad/s; `inf` if approached as `w -> inf`).
    pub ms_frequency: f64,
    /// `Mt = sup |L/(1 + L)|`.
    pub mt: f64,
    /// Frequency of `Mt`.
    pub mt_frequency: f64,
}

/// The balanced (`sigma = 0`) SISO disk margin and the variations it allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskMargin {
    /// Disk size `alpha = 2 / ||S - T||_inf` (0 for an unstable closed loop).
    pub alpha: f64,
    /// Frequency of the peak of `|S - T|` (rad/s).
    pub frequency: f64,
    /// Smallest tolerated gain factor `(2 - alpha)/(2 + alpha)`.
    pub gain_low: f64,
    /// Largest tolerated gain factor `(2 + alpha)/(2 - alpha)` (`inf` for `alpha >= 2`).
    pub gain_high: f64,
    /// Tolerated phase variation `2 atan(alpha/2)` in degrees.
    pub phase_deg: f64,
}

/// A SISO loop as the margin routines see it.
struct Loop<'a> {
    eval: Box<dyn Fn(f64) -> C64 + 'a>,
    feat: Vec<(f64, f64)>,
    domain: Domain,
    closed_loop_stable: bool,
    /// Value of `L` at `w -> inf` (continuous) if finite, used for endpoint suprema.
    l_inf: Option<C64>,
}

impl Loop<'_> {
    fn grid(&self) -> Vec<f64> {
        let (mut lo, mut hi) = feature_decades(&self.feat, self.domain);
        if self.domain.is_continuous() {
            // Extend downwards while |L| still moves towards 1 there (integrators push the gain crossover
            // below the lowest pole or zero), and one decade past a crossing found that way.
            for _ in 0..15 {
                let a = (self.eval)(10f64.powf(lo)).norm();
                let b = (self.eval)(10f64.powf(lo - 1.0)).norm();
                if !(a.is_finite() && b.is_finite()) {
                    break;
                }
                if (a - 1.0) * (b - 1.0) < 0.0 {
                    lo -= 2.0;
                    break;
                }
                if (b - 1.0).abs() < (a - 1.0).abs() && (b / a - 1.0).abs() > 0.01 {
                    lo -= 1.0;
                } else {
                    break;
                }
            }
            // Extend upwards while the loop gain is still above 1 at the top.
            let mut guard = 0;
            while (self.eval)(10f64.powf(hi)).norm() > 1.0 && guard < 15 {
                hi += 1.0;
                guard += 1;
            }
            hi += 1.0;
        }
        let mut w = dense_frequencies(&self.feat, lo, hi, 400);
        if let Domain::Discrete { ts } = self.domain {
            let nyq = std::f64::consts::PI / ts;
            w.retain(|x| *x < nyq);
        }
        w
    }
}

fn tol_w(w: f64) -> f64 {
    1e-14 * w.abs().max(1e-300)
}

fn all_margins_loop(lp: &Loop) -> AllMargins {
    let w = lp.grid();
    let l: Vec<C64> = w.iter().map(|&x| (lp.eval)(x)).collect();
    let mut out = AllMargins {
        gain_margins: vec![],
        gm_frequencies: vec![],
        phase_margins: vec![],
        pm_frequencies: vec![],
        stability_margins: vec![],
        sm_frequencies: vec![],
        closed_loop_stable: lp.closed_loop_stable,
    };
    // Phase crossover at w = 0.
    let l0 = (lp.eval)(0.0);
    if l0.re.is_finite() && l0.im.is_finite() && l0.re <= 0.0 && l0.im.abs() <= 1e-12 * l0.norm().max(1e-300) {
        out.gm_frequencies.push(0.0);
        out.gain_margins.push(1.0 / l0.norm());
    }
    let lnmag = |z: C64| z.norm().ln();
    let sinarg = |z: C64| {
        let r = z.norm();
        if r == 0.0 || !r.is_finite() {
            f64::NAN
        } else {
            z.im / r
        }
    };
    for k in 0..w.len().saturating_sub(1) {
        let (a, b) = (w[k], w[k + 1]);
        // Gain crossover.
        let (ga, gb) = (lnmag(l[k]), lnmag(l[k + 1]));
        if ga.is_finite() && gb.is_finite() && (ga == 0.0 || ga * gb < 0.0) {
            let wc = if ga == 0.0 {
                a
            } else {
                brent_root(&mut |x| lnmag((lp.eval)(x)), a, b, ga, gb, tol_w(a))
            };
            let z = (lp.eval)(wc);
            if (z.norm() - 1.0).abs() < 1e-6 {
                out.pm_frequencies.push(wc);
                out.phase_margins
                    .push(z.im.atan2(z.re).to_degrees().rem_euclid(360.0) - 180.0);
            }
        }
        // Phase crossover.
        let (pa, pb) = (sinarg(l[k]), sinarg(l[k + 1]));
        if pa.is_finite() && pb.is_finite() && (pb == 0.0 || pa * pb < 0.0) {
            let w180 = if pb == 0.0 {
                b
            } else {
                brent_root(&mut |x| sinarg((lp.eval)(x)), a, b, pa, pb, tol_w(a))
            };
            let z = (lp.eval)(w180);
            if z.re <= 0.0 && z.im.abs() <= 1e-6 * z.norm() && w180 > 0.0 {
                out.gm_frequencies.push(w180);
                out.gain_margins.push(1.0 / z.norm());
            }
        }
    }
    // Interior local minima of |1 + L|.
    let d: Vec<f64> = l.iter().map(|z| (z + C64::new(1.0, 0.0)).norm()).collect();
    for k in 1..w.len().saturating_sub(1) {
        if d[k] <= d[k - 1] && d[k] < d[k + 1] {
            let (x, v) = golden_max(&mut |x| -((lp.eval)(x) + C64::new(1.0, 0.0)).norm(), w[k - 1], w[k + 1]);
            // A genuine minimum dips measurably below its neighbours; rounding noise where |1 + L| ~ 1 does not.
            let dip = (d[k - 1].max(d[k + 1]) + v) / (-v).max(1e-300);
            if dip > 1e-9 {
                out.sm_frequencies.push(x);
                out.stability_margins.push(-v);
            }
        }
    }
    // In discrete time |1 + L| is stationary at the Nyquist frequency (symmetry of e^{jwT}): a minimum there
    // counts (as python-control's polynomial method finds it).
    if let Domain::Discrete { ts } = lp.domain {
        let wn = std::f64::consts::PI / ts;
        let dn = ((lp.eval)(wn) + C64::new(1.0, 0.0)).norm();
        if let Some(&dl) = d.last() {
            if dn < dl && dn.is_finite() {
                out.sm_frequencies.push(wn);
                out.stability_margins.push(dn);
            }
        }
    }
    dedup_sorted(&mut out.gm_frequencies, &mut out.gain_margins);
    dedup_sorted(&mut out.pm_frequencies, &mut out.phase_margins);
    dedup_sorted(&mut out.sm_frequencies, &mut out.stability_margins);
    out
}

fn dedup_sorted(w: &mut Vec<f64>, v: &mut Vec<f64>) {
    let mut idx: Vec<usize> = (0..w.len()).collect();
    idx.sort_by(|&i, &j| w[i].partial_cmp(&w[j]).unwrap_or(std::cmp::Ordering::Equal));
    let mut nw: Vec<f64> = vec![];
    let mut nv: Vec<f64> = vec![];
    for i in idx {
        if let Some(last) = nw.last() {
            if (w[i] - last).abs() <= 1e-9 * w[i].abs().max(1e-300) {
                continue;
            }
        }
        nw.push(w[i]);
        nv.push(v[i]);
    }
    *w = nw;
    *v = nv;
}

/// Supremum of `g(w)` over `[0, inf)`: grid scan, refinement of the best interior point, both endpoints.
fn sup_loop(lp: &Loop, g: &dyn Fn(C64) -> f64) -> (f64, f64) {
    let w = lp.grid();
    let vals: Vec<f64> = w.iter().map(|&x| g((lp.eval)(x))).collect();
    let mut best_w = 0.0;
    // At w = 0 an integrator makes L infinite: use a huge finite value for the limit (S -> 0, T -> 1).
    let l0 = (lp.eval)(0.0);
    let l0 = if l0.re.is_finite() && l0.im.is_finite() {
        l0
    } else {
        C64::new(1e150, 0.0)
    };
    let mut best = g(l0);
    if best.is_nan() {
        best = f64::NEG_INFINITY;
    }
    let mut kbest = None;
    for (k, v) in vals.iter().enumerate() {
        if v.is_finite() && *v > best {
            best = *v;
            best_w = w[k];
            kbest = Some(k);
        }
    }
    if let Some(k) = kbest {
        let a = if k > 0 { w[k - 1] } else { w[k] * 0.5 };
        let b = if k + 1 < w.len() { w[k + 1] } else { w[k] * 2.0 };
        let (x, v) = golden_max(&mut |x| g((lp.eval)(x)), a, b);
        if v > best {
            best = v;
            best_w = x;
        }
    }
    if let Some(li) = lp.l_inf {
        let v = g(li);
        if v > best {
            best = v;
            best_w = f64::INFINITY;
        }
    }
    (best, best_w)
}

fn loop_from_tf(l: &Tf) -> Result<Loop<'_>> {
    let mut roots = l.poles()?;
    roots.extend(l.zeros()?);
    let feat = features(&roots, l.domain());
    if !l.is_proper() {
        return Err(LtiError::Unsupported(
            "margins of an improper loop transfer function".into(),
        ));
    }
    let cl = poly::add(l.den(), l.num());
    let cl_roots = poly::roots(&cl)?;
    let closed_loop_stable = cl_roots.iter().all(|&p| l.domain().is_stable_pole(p));
    let l_inf = if l.domain().is_continuous() {
        let r = l.relative_degree();
        Some(C64::new(if r == 0 { l.num()[0] / l.den()[0] } else { 0.0 }, 0.0))
    } else {
        None
    };
    Ok(Loop {
        eval: Box::new(move |w| l.freq_eval(w)),
        feat,
        domain: l.domain(),
        closed_loop_stable,
        l_inf,
    })
}

fn loop_from_ss(l: &Ss) -> Result<Loop<'_>> {
    if !l.is_siso() {
        return Err(LtiError::Unsupported(format!(
            "margins of a {}x{} model (SISO loops only)",
            l.n_outputs(),
            l.n_inputs()
        )));
    }
    let mut roots = l.poles()?;
    if l.n_states() > 0 {
        if let Ok(tf) = crate::convert::ss2tf(l) {
            roots.extend(tf.zeros().unwrap_or_default());
        }
    }
    let feat = features(&roots, l.domain());
    // Closed loop A - B C / (1 + D).
    let d = l.d()[(0, 0)];
    if (1.0 + d).abs() < 1e-14 {
        return Err(LtiError::invalid(
            "loop",
            "1 + D = 0: the feedback loop is algebraically singular",
        ));
    }
    let acl = l.a() - &crate::linalg::scale(&(l.b() * l.c()), 1.0 / (1.0 + d));
    let closed_loop_stable = crate::linalg::eigenvalues(&acl)?
        .iter()
        .all(|&p| l.domain().is_stable_pole(p));
    let dom = l.domain();
    Ok(Loop {
        eval: Box::new(move |w| eval_ss(l, eval_point(dom, w))[0]),
        feat,
        domain: dom,
        closed_loop_stable,
        l_inf: if dom.is_continuous() {
            Some(C64::new(d, 0.0))
        } else {
            None
        },
    })
}

/// All margins of a SISO loop transfer function.
pub fn all_margins_tf(l: &Tf) -> Result<AllMargins> {
    Ok(all_margins_loop(&loop_from_tf(l)?))
}

/// The minimum margins of a SISO loop transfer function.
pub fn margins_tf(l: &Tf) -> Result<Margins> {
    Ok(all_margins_tf(l)?.minimum())
}

/// All margins of a SISO state-space loop.
pub fn all_margins(l: &Ss) -> Result<AllMargins> {
    Ok(all_margins_loop(&loop_from_ss(l)?))
}

/// The minimum margins of a SISO state-space loop.
pub fn margins(l: &Ss) -> Result<Margins> {
    Ok(all_margins(l)?.minimum())
}

fn peaks(lp: &Loop) -> SensitivityPeaks {
    let one = C64::new(1.0, 0.0);
    let (ms, wms) = sup_loop(lp, &|z| 1.0 / (z + one).norm());
    let (mt, wmt) = sup_loop(lp, &|z| (z / (z + one)).norm());
    SensitivityPeaks {
        ms,
        ms_frequency: wms,
        mt,
        mt_frequency: wmt,
    }
}

fn disk(lp: &Loop) -> DiskMargin {
    let one = C64::new(1.0, 0.0);
    let (pk, w) = sup_loop(lp, &|z| ((one - z) / (one + z)).norm());
    let alpha = if lp.closed_loop_stable { 2.0 / pk } else { 0.0 };
    DiskMargin {
        alpha,
        frequency: w,
        gain_low: (2.0 - alpha) / (2.0 + alpha),
        gain_high: if alpha >= 2.0 {
            f64::INFINITY
        } else {
            (2.0 + alpha) / (2.0 - alpha)
        },
        phase_deg: (2.0 * (alpha / 2.0).atan()).to_degrees(),
    }
}

/// Sensitivity peaks `Ms`, `Mt` of a loop transfer function.
pub fn sensitivity_peaks_tf(l: &Tf) -> Result<SensitivityPeaks> {
    Ok(peaks(&loop_from_tf(l)?))
}

/// Sensitivity peaks of a SISO state-space loop.
pub fn sensitivity_peaks(l: &Ss) -> Result<SensitivityPeaks> {
    Ok(peaks(&loop_from_ss(l)?))
}

/// Balanced disk margin of a loop transfer function.
pub fn disk_margin_tf(l: &Tf) -> Result<DiskMargin> {
    Ok(disk(&loop_from_tf(l)?))
}

/// Balanced disk margin of a SISO state-space loop.
pub fn disk_margin(l: &Ss) -> Result<DiskMargin> {
    Ok(disk(&loop_from_ss(l)?))
}
