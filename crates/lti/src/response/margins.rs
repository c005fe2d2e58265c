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

use crate::error::{check_finite, LtiError, Result};
use crate::poly;
use crate::response::freq::{
    dense_frequencies, dense_frequencies_clustered, eval_point, eval_ss, feature_decades, features,
};
use crate::response::scalar::{brent_root, golden_max};
use crate::{Domain, Ss, Tf, C64};

/// Transfer functions of a higher degree than this get their margins by the frequency-grid method on a
/// balanced state-space realization instead of the polynomial method: the squared polynomials of degree
/// `2 n` in `w^2` lose every significant digit long before `n` reaches the hundreds.
pub const POLY_MARGIN_MAX_DEGREE: usize = 30;

/// Which method found the crossings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarginMethod {
    /// Roots of polynomials in `w^2` (python-control's method for continuous transfer functions), each
    /// refined on `L(jw)`.
    Polynomial,
    /// Sign changes on a dense frequency grid refined by Brent's method (state-space loops, discrete loops,
    /// and transfer functions above [`POLY_MARGIN_MAX_DEGREE`]).
    FrequencyGrid,
}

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
    /// The method that found the crossings.
    pub method: MarginMethod,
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
    /// The method that found the crossings.
    pub method: MarginMethod,
    /// The phase margin of a gain crossover at `w = 0` (`L(0) = -1` to 1e-10: PM 0, a closed-loop pole at the
    /// DC point), which python-control's and MATLAB's lists do not contain and which is therefore not in
    /// [`AllMargins::phase_margins`]; `None` otherwise.
    pub dc_gain_crossover: Option<f64>,
    /// Discrete loops: the gain margin `1/|L(-1)|` of the phase crossover at the Nyquist frequency `pi/T`, where
    /// the Nyquist curve meets the negative real axis and turns back along its mirror image (MATLAB's `margin`
    /// reports it; python-control 0.10.1 does not, so it is not in [`AllMargins::gain_margins`]); `None` when
    /// `L(-1)` is not negative.
    pub nyquist_gain_margin: Option<f64>,
    /// The sample time of a discrete loop (for the frequency `pi/T` of [`AllMargins::nyquist_gain_margin`]).
    pub ts: Option<f64>,
    /// How `L(jw)` was evaluated on the grid and during the refinement.
    pub evaluation: LoopEvaluation,
}

/// How the margin routines evaluate `L(jw)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopEvaluation {
    /// Directly: Horner on a transfer function's polynomials, an LU solve of `(jwI - A)` for a small
    /// state-space loop.
    Direct,
    /// In orthogonal upper Hessenberg coordinates, `O(n^2)` per frequency (Laub 1981), state-space loops of at
    /// least 40 states where no `O(n)` form passes the check.
    Hessenberg,
    /// Modal sum `D + sum r_i/(jw - lambda_i)`, `O(n)` per frequency, checked against the Hessenberg form.
    Modal,
    /// Pole-zero product `k prod (jw - z_i) / prod (jw - p_i)`, `O(n)` per frequency, checked against the
    /// Hessenberg form (where the eigenvector matrix is too ill-conditioned for the modal sum).
    PoleZeroProduct,
}

impl AllMargins {
    /// The minimum margins over every crossing including the end points that python-control leaves out (the
    /// gain crossover at `w = 0` of [`AllMargins::dc_gain_crossover`] and the phase crossover at the Nyquist
    /// frequency of [`AllMargins::nyquist_gain_margin`]), chosen by the same rules as [`AllMargins::minimum`]:
    /// MATLAB's `margin`. For 1/(z - 1), `T = 0.01`: gain margin 2 at `pi/T`.
    pub fn minimum_with_endpoints(&self) -> Margins {
        let mut all = self.clone();
        if let Some(pm) = self.dc_gain_crossover {
            all.pm_frequencies.insert(0, 0.0);
            all.phase_margins.insert(0, pm);
        }
        if let (Some(gm), Some(ts)) = (self.nyquist_gain_margin, self.ts) {
            all.gm_frequencies.push(std::f64::consts::PI / ts);
            all.gain_margins.push(gm);
        }
        all.minimum()
    }

    /// The minimum margins chosen as python-control does (see the module docs).
    pub fn minimum(&self) -> Margins {
        let mut m = Margins {
            gain_margin: f64::INFINITY,
            gm_frequency: f64::NAN,
            phase_margin: f64::INFINITY,
            pm_frequency: f64::NAN,
            stability_margin: f64::INFINITY,
            sm_frequency: f64::NAN,
            method: self.method,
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
    /// Natural frequencies and damping of the poles and zeros (for the grid), computed when first needed.
    feat: std::cell::OnceCell<Vec<(f64, f64)>>,
    feat_init: Box<dyn Fn() -> Vec<(f64, f64)> + 'a>,
    domain: Domain,
    closed_loop_stable: bool,
    /// Value of `L` at `w -> inf` (continuous) if finite, used for endpoint suprema.
    l_inf: Option<C64>,
    /// `(N, D)` of a continuous-time rational loop: the crossovers then come from polynomial roots.
    rational: Option<(&'a [f64], &'a [f64])>,
    /// A large state-space loop (at least [`HESSENBERG_MIN_STATES`] states): coarser grid, see [`Loop::grid`].
    large: bool,
    /// How `eval` evaluates.
    evaluation: LoopEvaluation,
}

impl Loop<'_> {
    fn features(&self) -> &[(f64, f64)] {
        self.feat.get_or_init(|| (self.feat_init)())
    }

    fn grid(&self) -> Vec<f64> {
        let (mut lo, mut hi) = feature_decades(self.features(), self.domain);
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
        let mut w = if self.large {
            // Hundreds of poles: 150 points per decade (1.5 % spacing) and clusters only around the poles and
            // zeros with damping below 0.05 (17 points out to 1.6 zeta w_n; every broader resonance is wider than
            // the base spacing), which keeps the grid to a few thousand O(n^2) evaluations.
            dense_frequencies_clustered(self.features(), lo, hi, 150, 0.05, 8)
        } else {
            dense_frequencies(self.features(), lo, hi, 400)
        };
        if let Domain::Discrete { ts } = self.domain {
            // The grid ends exactly at the Nyquist frequency, where L is real: a phase crossover there (L(-1) < 0)
            // is a crossing of the closed Nyquist curve.
            let nyq = std::f64::consts::PI / ts;
            w.retain(|x| *x < nyq * (1.0 - 1e-12));
            w.push(nyq);
        }
        w
    }
}

/// Number of states from which state-space loops are evaluated in Hessenberg form.
const HESSENBERG_MIN_STATES: usize = 40;

fn tol_w(w: f64) -> f64 {
    1e-14 * w.abs().max(1e-300)
}

fn all_margins_loop(lp: &Loop) -> AllMargins {
    if let Some((n, d)) = lp.rational {
        if let Some(out) = all_margins_polynomial(lp, n, d) {
            return out;
        }
    }
    all_margins_grid(lp)
}

/// Empty crossing lists with the loop's stability, and the phase crossover at `w = 0` when `L(0)` is finite
/// and on the negative real axis.
fn margins_with_dc_crossing(lp: &Loop) -> AllMargins {
    let mut out = AllMargins {
        gain_margins: vec![],
        gm_frequencies: vec![],
        phase_margins: vec![],
        pm_frequencies: vec![],
        stability_margins: vec![],
        sm_frequencies: vec![],
        closed_loop_stable: lp.closed_loop_stable,
        method: MarginMethod::FrequencyGrid,
        dc_gain_crossover: None,
        ts: lp.domain.ts(),
        nyquist_gain_margin: None,
        evaluation: lp.evaluation,
    };
    let l0 = (lp.eval)(0.0);
    if l0.re.is_finite() && l0.im.is_finite() && l0.re <= 0.0 && l0.im.abs() <= 1e-12 * l0.norm().max(1e-300) {
        out.gm_frequencies.push(0.0);
        out.gain_margins.push(1.0 / l0.norm());
    }
    // A gain crossover at w = 0 where L(0) = -1 (to 1e-10): PM 0, the closed loop has a pole at the DC point,
    // which the polynomial roots (x = w^2 = 0) and the grid (which starts above 0) would not see. L(0) = +1
    // (formally PM -180 deg, far from -1) is not reported, as python-control and MATLAB do not.
    // It is kept apart from the python-control-compatible lists.
    if l0.re.is_finite() && l0.im.is_finite() && (l0.norm() - 1.0).abs() <= 1e-10 && l0.re < 0.0 {
        out.dc_gain_crossover = Some(l0.im.atan2(l0.re).to_degrees().rem_euclid(360.0) - 180.0);
    }
    out
}

/// `sin arg z = Im z / |z|`, whose sign changes mark the phase crossovers; NaN where `z` is 0 or infinite.
fn sin_arg(z: C64) -> f64 {
    let r = abs_fast(z);
    if r == 0.0 || !r.is_finite() {
        f64::NAN
    } else {
        z.im / r
    }
}

impl AllMargins {
    /// Records the gain crossover `wc` (with `z = L(j wc)`) if `|z|` is 1 within `1e-6`.
    fn add_gain_crossover(&mut self, wc: f64, z: C64) {
        if (z.norm() - 1.0).abs() < 1e-6 {
            self.pm_frequencies.push(wc);
            self.phase_margins
                .push(z.im.atan2(z.re).to_degrees().rem_euclid(360.0) - 180.0);
        }
    }

    /// Records the phase crossover `w180 > 0` (with `z = L(j w180)`) if `z` is on the negative real axis.
    fn add_phase_crossover(&mut self, w180: f64, z: C64) {
        if w180 > 0.0 && z.re <= 0.0 && z.im.abs() <= 1e-6 * z.norm() {
            self.gm_frequencies.push(w180);
            self.gain_margins.push(1.0 / z.norm());
        }
    }
}

fn all_margins_grid(lp: &Loop) -> AllMargins {
    let w = lp.grid();
    let l: Vec<C64> = w.iter().map(|&x| (lp.eval)(x)).collect();
    let mut out = margins_with_dc_crossing(lp);
    let lnmag = |z: C64| z.norm().ln();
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
            out.add_gain_crossover(wc, (lp.eval)(wc));
        }
        // Phase crossover.
        let (pa, pb) = (sin_arg(l[k]), sin_arg(l[k + 1]));
        if pa.is_finite() && pb.is_finite() && (pb == 0.0 || pa * pb < 0.0) {
            let w180 = if pb == 0.0 {
                b
            } else {
                brent_root(&mut |x| sin_arg((lp.eval)(x)), a, b, pa, pb, tol_w(a))
            };
            out.add_phase_crossover(w180, (lp.eval)(w180));
        }
    }
    // In discrete time the Nyquist curve meets the real axis at w = pi/T (L is real there up to rounding) and
    // turns back along its mirror image: on the negative real axis that is a phase crossover (MATLAB's margin
    // reports it; python-control 0.10.1 drops it), which no sign change on [0, pi/T] shows.
    if let Domain::Discrete { ts } = lp.domain {
        let wn = std::f64::consts::PI / ts;
        let z = (lp.eval)(wn);
        // Kept apart from the python-control-compatible lists (see `AllMargins::nyquist_gain_margin`).
        if z.re.is_finite() && z.im.is_finite() && z.re < 0.0 && z.im.abs() <= 1e-9 * z.norm() {
            out.nyquist_gain_margin = Some(1.0 / z.norm());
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
        // The last grid point is the Nyquist frequency itself; compare with the one before.
        if let Some(&dl) = d.len().checked_sub(2).and_then(|k| d.get(k)) {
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

/// The even and odd parts of `p(jw)` as polynomials in `x = w^2` (descending coefficients, like `p`):
/// `p(jw) = e(w^2) + j w o(w^2)`.
fn even_odd(p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut e, mut o) = (vec![], vec![]);
    // k is the power of s; j^k alternates the sign of every second even (odd) term.
    for (k, &c) in p.iter().rev().enumerate() {
        let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
        if k % 2 == 0 {
            e.push(sign * c);
        } else {
            o.push(sign * c);
        }
    }
    e.reverse();
    o.reverse();
    (e, o)
}

/// `x p(x)`.
fn times_x(p: &[f64]) -> Vec<f64> {
    let mut out = p.to_vec();
    out.push(0.0);
    out
}

/// `|p(jw)|^2 = e^2 + x o^2` as a polynomial in `x = w^2`.
fn abs2(e: &[f64], o: &[f64]) -> Vec<f64> {
    poly::add(&poly::mul(e, e), &times_x(&poly::mul(o, o)))
}

/// `|z|` by the square root of `re^2 + im^2` (faster than `hypot`), falling back to `hypot` where the
/// squares overflow or underflow.
fn abs_fast(z: C64) -> f64 {
    let s = z.re * z.re + z.im * z.im;
    if s.is_finite() && s > 1e-290 {
        s.sqrt()
    } else {
        z.norm()
    }
}

/// `ln |z|` without `hypot` (see [`abs_fast`]).
fn ln_abs(z: C64) -> f64 {
    let s = z.re * z.re + z.im * z.im;
    if s.is_finite() && s > 1e-290 {
        0.5 * s.ln()
    } else {
        z.norm().ln()
    }
}

/// Positive frequencies `w = sqrt(x)` from the (nearly) real positive roots `x` of a polynomial (descending
/// coefficients). `None` when the polynomial vanishes identically (every frequency would be a root) or its
/// roots fail.
fn positive_sqrt_roots(p: &[f64]) -> Option<Vec<f64>> {
    let scale = p.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if !(scale > 0.0) || !scale.is_finite() {
        return None;
    }
    let desc = poly::scale(p, 1.0 / scale);
    // Polish the roots that may be real positive ones, and the small ones (whose eigenvalues have a large
    // relative error: an integrator's crossover at 1e-13 rad/s is such a root).
    let r = poly::roots_selected(&desc, &|z, big| z.re > 0.0 || z.norm() < 1e-3 * big).ok()?;
    Some(
        r.iter()
            // Rounding turns a real root into a pair with a small imaginary part; the refinement on the
            // loop itself decides whether a candidate is a crossing.
            .filter(|z| z.re > 0.0 && z.im.abs() <= 1e-3 * z.norm())
            .map(|z| z.re.sqrt())
            .collect(),
    )
}

/// Refines a root candidate `w0` of `f` by Brent's method on the smallest bracket `w0 (1 -+ delta)` with a
/// sign change; `None` if there is none up to `delta = 5 %`.
fn refine_root(f: &mut dyn FnMut(f64) -> f64, w0: f64) -> Option<f64> {
    let f0 = f(w0);
    if f0 == 0.0 {
        return Some(w0);
    }
    for delta in [1e-9, 1e-6, 1e-3, 5e-2] {
        let (a, b) = (w0 * (1.0 - delta), w0 * (1.0 + delta));
        let (fa, fb) = (f(a), f(b));
        if fa.is_finite() && f0.is_finite() && fa * f0 <= 0.0 {
            return Some(brent_root(f, a, w0, fa, f0, tol_w(a)));
        }
        if fb.is_finite() && f0.is_finite() && fb * f0 <= 0.0 {
            return Some(brent_root(f, w0, b, f0, fb, tol_w(w0)));
        }
    }
    None
}

/// The polynomial method (as python-control's `stability_margins` for transfer functions), for a continuous
/// loop `L = N/D`: with `N(jw) = e_n + j w o_n`, `D(jw) = e_d + j w o_d` in `x = w^2`,
///
/// - gain crossovers are the positive roots of `|N|^2 - |D|^2`,
/// - phase crossovers those of `Im N(jw) conj D(jw) / w = o_n e_d - e_n o_d` where `Re L <= 0`,
/// - stationary points of `|1 + L|^2 = 1 + h/g` (`h = |N|^2 + 2 Re N conj D`, `g = |D|^2`) those of
///   `h' g - h g'`.
///
/// Every root is then refined on `L(jw)` itself (Brent on `ln |L|` and `Im L / |L|`, parabolic search on
/// `|1 + L|`), so that rounding in the squared polynomials costs no accuracy. `None` (use the grid) when a
/// polynomial vanishes identically.
fn all_margins_polynomial(lp: &Loop, n: &[f64], d: &[f64]) -> Option<AllMargins> {
    let (en, on) = even_odd(n);
    let (ed, od) = even_odd(d);
    let n2 = abs2(&en, &on);
    let g = abs2(&ed, &od);
    let gain_poly = poly::sub(&n2, &g);
    let phase_poly = poly::sub(&poly::mul(&on, &ed), &poly::mul(&en, &od));
    // |N + D|^2 = g + h with h = |N|^2 + 2 Re N conj D; f' g - f g' = h' g - h g' without the cancellation of
    // f ~ g when |L| is small.
    let re_nd = poly::add(&poly::mul(&en, &ed), &times_x(&poly::mul(&on, &od)));
    let h = poly::add(&n2, &poly::scale(&re_nd, 2.0));
    let sm_poly = poly::sub(&poly::mul(&poly::deriv(&h), &g), &poly::mul(&h, &poly::deriv(&g)));
    // The gain polynomial vanishing means |L| = 1 everywhere: the grid handles that; the others may vanish.
    let roots_unless_zero = |p: &[f64]| {
        if poly::is_zero(p) {
            Some(vec![])
        } else {
            positive_sqrt_roots(p)
        }
    };
    let wg = positive_sqrt_roots(&gain_poly)?;
    let wp = roots_unless_zero(&phase_poly)?;
    let ws = roots_unless_zero(&sm_poly)?;
    let mut out = margins_with_dc_crossing(lp);
    for w0 in wg {
        let Some(wc) = refine_root(&mut |x| ln_abs((lp.eval)(x)), w0) else {
            continue;
        };
        out.add_gain_crossover(wc, (lp.eval)(wc));
    }
    for w0 in wp {
        let Some(w180) = refine_root(&mut |x| sin_arg((lp.eval)(x)), w0) else {
            continue;
        };
        out.add_phase_crossover(w180, (lp.eval)(w180));
    }
    let one = C64::new(1.0, 0.0);
    let dist = |x: f64| abs_fast((lp.eval)(x) + one);
    // The polished root is the stationary point (|1 + L| is flat there, so its error enters the margin
    // squared); it is a minimum when |1 + L| rises on both sides, by more than rounding (1e-12 relative)
    // within 0.6 % in frequency. Where it does not, a parabolic search in that bracket decides.
    let step = 10f64.powf(1.0 / 400.0);
    for w0 in ws {
        let (a, b) = (w0 / step, w0 * step);
        let (da, db) = (dist(a), dist(b));
        let mut x = w0;
        let mut v = dist(w0);
        if da < v && db < v {
            // A maximum.
            continue;
        }
        if !(da.min(db) - v > 1e-12 * v) {
            let (xg, vg) = golden_max(&mut |x| -dist(x), a, b);
            x = xg;
            v = -vg;
        }
        if v.is_finite() && da.min(db) - v > 1e-12 * v {
            out.sm_frequencies.push(x);
            out.stability_margins.push(v);
        }
    }
    dedup_sorted(&mut out.gm_frequencies, &mut out.gain_margins);
    dedup_sorted(&mut out.pm_frequencies, &mut out.phase_margins);
    dedup_sorted(&mut out.sm_frequencies, &mut out.stability_margins);
    out.method = MarginMethod::Polynomial;
    Some(out)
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

/// Routh-Hurwitz test of a real polynomial (descending coefficients): `Some(true)` when every root has a
/// negative real part, `Some(false)` when some has not, `None` when the Routh array meets a pivot within
/// `1e-8` (relative to its row) of zero, where rounding could flip the count; the caller then computes roots.
/// (Routh, *A treatise on the stability of a given state of motion*, 1877; Gantmacher, *The theory of
/// matrices* II, ch. XV.) A coefficient that is zero or of the other sign than the leading one already
/// means instability.
fn routh_hurwitz(p: &[f64]) -> Option<bool> {
    routh_hurwitz_decision(p)
}

/// Routh-Hurwitz stability of a real polynomial (descending coefficients): `Some(true)` when every root has a
/// negative real part, `Some(false)` when some has not, `None` when a pivot of the Routh array is within `1e-8`
/// (relative to its row) of zero, so that rounding could flip the count (then compute roots).
pub fn routh_hurwitz_decision(p: &[f64]) -> Option<bool> {
    let p = poly::trim(p);
    let lead = p[0];
    if lead == 0.0 {
        return None;
    }
    if p.iter().any(|&c| c * lead <= 0.0) {
        return Some(false);
    }
    let n = p.len() - 1;
    if n <= 2 {
        return Some(true);
    }
    let mut r0: Vec<f64> = p.iter().step_by(2).map(|c| c / lead).collect();
    let mut r1: Vec<f64> = p.iter().skip(1).step_by(2).map(|c| c / lead).collect();
    for _ in 0..n - 1 {
        let pivot = r1[0];
        let scale = r1.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        if !(pivot.abs() > 1e-8 * scale) {
            return None;
        }
        if pivot < 0.0 {
            return Some(false);
        }
        let next: Vec<f64> = (0..r0.len().saturating_sub(1))
            .map(|i| r0[i + 1] - r0[0] * r1.get(i + 1).copied().unwrap_or(0.0) / pivot)
            .collect();
        r0 = std::mem::replace(&mut r1, next);
        if r1.is_empty() {
            break;
        }
    }
    Some(true)
}

fn loop_from_tf(l: &Tf) -> Result<Loop<'_>> {
    check_finite("loop numerator", l.num())?;
    check_finite("loop denominator", l.den())?;
    let feat_init = Box::new(move || {
        let mut roots = l.poles().unwrap_or_default();
        roots.extend(l.zeros().unwrap_or_default());
        features(&roots, l.domain())
    });
    let cl = poly::add(l.den(), l.num());
    // Stability needs the sign of each real part: polish only the roots near the stability boundary.
    let closed_loop_stable = match (l.domain(), routh_hurwitz(&cl)) {
        (Domain::Continuous, Some(stable)) => stable,
        _ => {
            // Stability needs the sign of each real part: polish only the roots near the stability boundary.
            let near_boundary = |z: C64, _| match l.domain() {
                Domain::Continuous => z.re.abs() <= 1e-6 * z.norm(),
                Domain::Discrete { .. } => (z.norm() - 1.0).abs() <= 1e-6,
            };
            let cl_roots = poly::roots_selected(&cl, &near_boundary)?;
            cl_roots.iter().all(|&p| l.domain().is_stable_pole(p))
        }
    };
    let l_inf = if l.domain().is_continuous() {
        let r = l.relative_degree();
        // An improper loop grows without bound (S -> 0, T -> 1): a huge finite value stands for the limit.
        Some(C64::new(
            match r {
                0 => l.num()[0] / l.den()[0],
                r if r < 0 => 1e150 * (l.num()[0] / l.den()[0]).signum(),
                _ => 0.0,
            },
            0.0,
        ))
    } else {
        None
    };
    Ok(Loop {
        eval: Box::new(move |w| l.freq_eval(w)),
        feat: std::cell::OnceCell::new(),
        feat_init,
        domain: l.domain(),
        closed_loop_stable,
        l_inf,
        rational: if l.domain().is_continuous() {
            Some((l.num(), l.den()))
        } else {
            None
        },
        large: false,
        evaluation: LoopEvaluation::Direct,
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
    let large = l.n_states() >= HESSENBERG_MIN_STATES;
    // Large loops: the modal form (one eigen-decomposition) evaluates L in O(n) per frequency; its poles are the
    // eigenvalues, so they are not computed twice.
    let modal = if large { ModalSiso::new(l) } else { None };
    let mut roots = match &modal {
        Some(m) => m.poles.clone(),
        None => l.poles()?,
    };
    let n_poles = roots.len();
    if l.n_states() > 0 {
        // Invariant zeros of the pencil, not the roots of the transfer function's numerator (whose coefficients
        // carry no information for a few hundred states).
        roots.extend(crate::analysis::zeros(l).unwrap_or_default());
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
    // From HESSENBERG_MIN_STATES states on, the loop is evaluated in Hessenberg coordinates: O(n^2) per
    // frequency instead of O(n^3).
    let evaluation;
    let eval: Box<dyn Fn(f64) -> C64 + '_> = if large {
        let h = crate::analysis::HessenbergSs::new(l);
        let hess = move |w: f64| {
            h.eval(eval_point(dom, w))
                .map(|v| v[0])
                .unwrap_or(C64::new(f64::INFINITY, f64::NAN))
        };
        let (lo, hi) = feature_decades(&feat, dom);
        let (p, z) = roots.split_at(n_poles);
        let modal = modal.map(FastLoop::Modal).filter(|m| m.agrees_with(&hess, &feat, dom));
        let product = ProductSiso::new(p, z, 10f64.powf(0.5 * (lo + hi)), &hess, dom)
            .map(FastLoop::Product)
            .filter(|m| m.agrees_with(&hess, &feat, dom));
        evaluation = match (&modal, &product) {
            (Some(_), _) => LoopEvaluation::Modal,
            (None, Some(_)) => LoopEvaluation::PoleZeroProduct,
            (None, None) => LoopEvaluation::Hessenberg,
        };
        // Where the modal sum cancels (far above the poles, where |L| is tiny against its terms), the product
        // form; where neither can be trusted at a point, the Hessenberg form.
        Box::new(move |w| {
            let s = eval_point(dom, w);
            modal
                .as_ref()
                .and_then(|m| m.eval(s))
                .or_else(|| product.as_ref().and_then(|m| m.eval(s)))
                .unwrap_or_else(|| hess(w))
        })
    } else {
        evaluation = LoopEvaluation::Direct;
        Box::new(move |w| eval_ss(l, eval_point(dom, w))[0])
    };
    Ok(Loop {
        eval,
        feat: std::cell::OnceCell::from(feat),
        feat_init: Box::new(Vec::new),
        domain: dom,
        closed_loop_stable,
        l_inf: if dom.is_continuous() {
            Some(C64::new(d, 0.0))
        } else {
            None
        },
        rational: None,
        large,
        evaluation,
    })
}

/// A SISO loop in modal form, `L(s) = D + sum_i r_i / (s - lambda_i)` with `A = V diag(lambda) V^{-1}` and
/// residues `r_i = (C V)_i (V^{-1} B)_i` (Kailath 1980, sec. 6.2): `O(n)` per frequency instead of the
/// Hessenberg form's `O(n^2)`.
struct ModalSiso {
    poles: Vec<C64>,
    res: Vec<C64>,
    d: f64,
}

impl ModalSiso {
    fn new(l: &Ss) -> Option<ModalSiso> {
        let (poles, v) = crate::linalg::eigen(l.a()).ok()?;
        let n = poles.len();
        let mut vm: Vec<C64> = (0..n * n).map(|k| v[(k / n, k % n)]).collect();
        let mut x: Vec<C64> = (0..n).map(|i| C64::new(l.b()[(i, 0)], 0.0)).collect();
        if !crate::response::cplx::solve_in_place(n, &mut vm, 1, &mut x) {
            return None;
        }
        let res: Vec<C64> = (0..n)
            .map(|i| {
                let cv: C64 = (0..n).map(|k| v[(k, i)] * l.c()[(0, k)]).sum();
                cv * x[i]
            })
            .collect();
        let ok = res.iter().chain(&poles).all(|z| z.re.is_finite() && z.im.is_finite());
        ok.then_some(ModalSiso {
            poles,
            res,
            d: l.d()[(0, 0)],
        })
    }
}

/// A SISO loop in product form, `L(s) = k prod_i (s - z_i) / prod_i (s - p_i)` over its poles and invariant
/// zeros, summed as logarithms (no overflow for hundreds of factors); `k` is fitted to the Hessenberg evaluation
/// at one frequency. `O(n)` per frequency; the fallback where the modal form is ill-conditioned (a companion
/// realization of a high-degree transfer function).
struct ProductSiso {
    poles: Vec<C64>,
    zeros: Vec<C64>,
    ln_k: C64,
}

impl ProductSiso {
    fn new(poles: &[C64], zeros: &[C64], w0: f64, hess: &dyn Fn(f64) -> C64, dom: Domain) -> Option<ProductSiso> {
        let mut m = ProductSiso {
            poles: poles.to_vec(),
            zeros: zeros.to_vec(),
            ln_k: C64::new(0.0, 0.0),
        };
        let (g0, s0) = (hess(w0), eval_point(dom, w0));
        let ln_g0 = C64::new(g0.norm().ln(), g0.im.atan2(g0.re));
        m.ln_k = ln_g0 - m.ln_ratio(s0)?;
        (m.ln_k.re.is_finite() && m.ln_k.im.is_finite()).then_some(m)
    }

    /// `sum ln(s - z_i) - sum ln(s - p_i)`, `None` at a pole or zero.
    fn ln_ratio(&self, s: C64) -> Option<C64> {
        let ln = |d: C64| C64::new(d.norm().ln(), d.im.atan2(d.re));
        let v = self.zeros.iter().map(|z| ln(s - z)).sum::<C64>() - self.poles.iter().map(|p| ln(s - p)).sum::<C64>();
        (v.re.is_finite() && v.im.is_finite()).then_some(v)
    }
}

/// An `O(n)` evaluation of a large SISO loop, used by the grid margin method only where it reproduces the
/// Hessenberg evaluation to `1e-9` (relative) at the check frequencies of [`FastLoop::agrees_with`]; at a point
/// where it cannot be trusted ([`FastLoop::eval`] gives `None`) the Hessenberg form is evaluated instead.
enum FastLoop {
    Modal(ModalSiso),
    Product(ProductSiso),
}

impl FastLoop {
    /// `L(s)`, or `None` where the modal sum cancels (its terms' moduli add up to more than `1e4 |L|`) or `s`
    /// is a pole.
    fn eval(&self, s: C64) -> Option<C64> {
        match self {
            FastLoop::Modal(m) => {
                let (mut sum, mut mag) = (C64::new(m.d, 0.0), m.d.abs());
                for (r, p) in m.res.iter().zip(&m.poles) {
                    let t = r / (s - p);
                    sum += t;
                    mag += t.norm();
                }
                (sum.re.is_finite() && sum.im.is_finite() && mag <= 1e4 * sum.norm()).then_some(sum)
            }
            FastLoop::Product(m) => {
                let v = (m.ln_k + m.ln_ratio(s)?).exp();
                (v.re.is_finite() && v.im.is_finite()).then_some(v)
            }
        }
    }

    /// Whether this form and the Hessenberg evaluation agree to `1e-9` (relative) at the natural frequencies
    /// of up to 64 of the loop's poles and zeros (each moved by 1 %, off an undamped pole) and at 16 frequencies
    /// spread over their decades.
    fn agrees_with(&self, hess: &dyn Fn(f64) -> C64, feat: &[(f64, f64)], dom: Domain) -> bool {
        let (lo, hi) = feature_decades(feat, dom);
        let step = feat.len().div_ceil(64).max(1);
        let mut ws: Vec<f64> = feat
            .iter()
            .step_by(step)
            .map(|f| 1.01 * f.0)
            .filter(|w| *w > 0.0)
            .collect();
        ws.extend((0..16).map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / 15.0)));
        if let Domain::Discrete { ts } = dom {
            ws.retain(|w| *w < std::f64::consts::PI / ts);
        }
        ws.iter().all(|&w| {
            let exact = hess(w);
            match self.eval(eval_point(dom, w)) {
                Some(m) => (m - exact).norm() <= 1e-9 * exact.norm(),
                // such a point is evaluated in Hessenberg form anyway
                None => true,
            }
        })
    }
}

/// All margins of a SISO loop transfer function: the polynomial method up to degree
/// [`POLY_MARGIN_MAX_DEGREE`], the grid method on the balanced state-space realization above it (proper
/// loops; an improper loop of higher degree stays on the grid of its own evaluation). The method used is
/// [`AllMargins::method`].
pub fn all_margins_tf(l: &Tf) -> Result<AllMargins> {
    if l.order() > POLY_MARGIN_MAX_DEGREE && l.is_proper() {
        let ss = crate::balance::ssbal_model(&crate::convert::tf2ss(l)?)?;
        return all_margins(&ss);
    }
    let lp = loop_from_tf(l)?;
    if l.order() > POLY_MARGIN_MAX_DEGREE {
        return Ok(all_margins_grid(&lp));
    }
    Ok(all_margins_loop(&lp))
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

/// The global minimum of `|1 + L(jw)|` over all frequencies, end points included: the stability margin as the
/// distance of the Nyquist curve from `-1` (the reciprocal of the sensitivity peak `||S||_inf`).
///
/// The interior local minima of [`AllMargins::stability_margins`] miss a minimum at an end point and, on a
/// coarse grid, a narrow one; here `|1 + L|` is evaluated on the adaptive Nyquist grid
/// ([`crate::response::freq::auto_frequency_grid_tf`], dense at resonances and crossings), the smallest value
/// refined by golden-section search between its neighbours, and compared with the limits `w -> 0` (where `L`
/// is finite) and `w -> inf` (continuous, proper `L`) or the Nyquist frequency (discrete). Returns
/// `(min |1 + L|, w)`, `w = inf` for the high-frequency limit.
pub fn global_stability_margin_tf(l: &Tf) -> Result<(f64, f64)> {
    use crate::response::freq::{auto_frequency_grid_tf, AutoGridOptions};
    let opts = AutoGridOptions {
        nyquist: true,
        ..Default::default()
    };
    let w = auto_frequency_grid_tf(l, &opts)?;
    let domain = l.domain();
    let dist = |x: f64| (l.eval(eval_point(domain, x)) + C64::new(1.0, 0.0)).norm();
    let mut best = (f64::INFINITY, f64::NAN);
    let d: Vec<f64> = w.iter().map(|&x| dist(x)).collect();
    if let Some(k) = (0..d.len())
        .filter(|&k| d[k].is_finite())
        .min_by(|&a, &b| d[a].total_cmp(&d[b]))
    {
        let (a, b) = (w[k.saturating_sub(1)], w[(k + 1).min(w.len() - 1)]);
        let (x, v) = if b > a {
            golden_max(&mut |x| -dist(x), a, b)
        } else {
            (w[k], -d[k])
        };
        best = if -v <= d[k] { (-v, x) } else { (d[k], w[k]) };
    }
    let dc = dist(0.0);
    if dc.is_finite() && dc < best.0 {
        best = (dc, 0.0);
    }
    match domain {
        Domain::Continuous if l.is_proper() => {
            let nd = poly::degree(l.num());
            let dd = poly::degree(l.den());
            let (num, den) = (poly::trim(l.num()), poly::trim(l.den()));
            let l_inf = if nd == dd { num[0] / den[0] } else { 0.0 };
            let v = (l_inf + 1.0).abs();
            if v < best.0 {
                best = (v, f64::INFINITY);
            }
        }
        Domain::Discrete { ts } => {
            let wn = std::f64::consts::PI / ts;
            let v = dist(wn);
            if v.is_finite() && v < best.0 {
                best = (v, wn);
            }
        }
        _ => {}
    }
    if !best.0.is_finite() {
        return Err(LtiError::Unsupported(
            "global stability margin: |1 + L| is not finite at any frequency of the grid".into(),
        ));
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Routh-Hurwitz agrees with the roots on random polynomials of degrees 1-12 with roots over four decades
    /// near and on both sides of the imaginary axis (or declines to decide).
    #[test]
    fn routh_hurwitz_agrees_with_the_roots() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut decided = 0;
        for case in 0..5000 {
            let n = 1 + (rng.random::<f64>() * 12.0) as usize;
            let mut r: Vec<C64> = vec![];
            while r.len() < n {
                let mag = 10f64.powf(4.0 * rng.random::<f64>() - 2.0);
                let re = mag * (2.0 * rng.random::<f64>() - 1.0) * if rng.random::<f64>() < 0.3 { 1e-3 } else { 1.0 };
                if r.len() + 2 <= n && rng.random::<f64>() < 0.6 {
                    r.push(C64::new(re, mag));
                    r.push(C64::new(re, -mag));
                } else {
                    r.push(C64::new(re, 0.0));
                }
            }
            let p = poly::scale(&poly::from_roots(&r), 10f64.powf(6.0 * rng.random::<f64>() - 3.0));
            let stable = r.iter().all(|z| z.re < 0.0);
            if let Some(s) = routh_hurwitz(&p) {
                decided += 1;
                assert_eq!(s, stable, "case {case}: roots {r:?}, polynomial {p:?}");
            }
        }
        assert!(decided > 4000, "decided only {decided} of 5000");
        assert_eq!(routh_hurwitz(&[1.0, 0.0, 1.0]), Some(false));
        assert_eq!(routh_hurwitz(&[1.0, 2.0, 3.0, 10.0]), Some(false));
        assert_eq!(routh_hurwitz(&[1.0, 6.0, 11.0, 6.0]), Some(true));
    }

    /// Every grid entry `(w, v)` is among the polynomial's (frequency within `wtol`, value within 1e-7),
    /// and every polynomial entry not in the grid passes `genuine`.
    fn agree(gw: &[f64], gv: &[f64], pw: &[f64], pv: &[f64], wtol: f64, genuine: &dyn Fn(f64, f64) -> bool) -> bool {
        let near = |a: f64, b: f64, tol: f64| {
            (a.is_infinite() && b.is_infinite()) || (a - b).abs() <= tol * b.abs().max(1e-12)
        };
        let found = |w: f64, v: f64, ow: &[f64], ov: &[f64]| {
            ow.iter().zip(ov).any(|(x, y)| near(*x, w, wtol) && near(*y, v, 1e-7))
        };
        gw.iter().zip(gv).all(|(w, v)| found(*w, *v, pw, pv))
            && pw.iter().zip(pv).all(|(w, v)| found(*w, *v, gw, gv) || genuine(*w, *v))
    }

    /// The polynomial method and the dense-grid scan find the same gain and phase crossings on random loops
    /// of orders 1-9 (random real and complex poles and zeros over four decades, a fifth with an integrator,
    /// random gain and sign), and
    /// every minimum of |1 + L| the grid finds.
    #[test]
    fn polynomial_method_agrees_with_the_grid_scan() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut compared = 0;
        for case in 0..2000 {
            let np = 1 + (rng.random::<f64>() * 8.0) as usize;
            let nz = (rng.random::<f64>() * np as f64) as usize;
            let roots = |k: usize, rng: &mut ChaCha8Rng| {
                let mut r: Vec<C64> = vec![];
                while r.len() < k {
                    let mag = 10f64.powf(4.0 * rng.random::<f64>() - 2.0);
                    let sign = if rng.random::<f64>() < 0.85 { -1.0 } else { 1.0 };
                    if r.len() + 2 <= k && rng.random::<f64>() < 0.5 {
                        let zeta = 0.02 + 0.9 * rng.random::<f64>();
                        let re = sign * zeta * mag;
                        let im = mag * (1.0 - zeta * zeta).sqrt();
                        r.push(C64::new(re, im));
                        r.push(C64::new(re, -im));
                    } else {
                        r.push(C64::new(sign * mag, 0.0));
                    }
                }
                r
            };
            let p = roots(np, &mut rng);
            let z = roots(nz, &mut rng);
            let gain = 10f64.powf(4.0 * rng.random::<f64>() - 2.0) * if rng.random::<f64>() < 0.8 { 1.0 } else { -1.0 };
            let num = poly::scale(&poly::from_roots(&z), gain);
            let mut den = poly::from_roots(&p);
            if rng.random::<f64>() < 0.2 {
                // An integrator.
                den.push(0.0);
            }
            let l = Tf::new(&num, &den).unwrap();
            let lp = loop_from_tf(&l).unwrap();
            let grid = all_margins_grid(&lp);
            let Some(pm) = all_margins_polynomial(&lp, l.num(), l.den()) else {
                continue;
            };
            compared += 1;
            // The grid misses crossings below its lowest decade and minima of |1 + L| that dip less than
            // 1e-9 below their grid neighbours (python-control's polynomial method finds them, as this one
            // does): every grid crossing is among the polynomial's with the same value, and every extra one is
            // genuine (a sign change within 1e-6 in frequency, or a local minimum).
            let one = C64::new(1.0, 0.0);
            let lnmag = |x: f64| l.freq_eval(x).norm().ln();
            let im = |x: f64| l.freq_eval(x).im;
            let dist = |x: f64| (l.freq_eval(x) + one).norm();
            let crossing =
                |f: &dyn Fn(f64) -> f64, w: f64| w == 0.0 || f(w * (1.0 - 1e-6)) * f(w * (1.0 + 1e-6)) <= 0.0;
            let minimum = |w: f64, v: f64| dist(w * 1.001) > v && dist(w / 1.001) > v;
            let ok = agree(
                &grid.pm_frequencies,
                &grid.phase_margins,
                &pm.pm_frequencies,
                &pm.phase_margins,
                1e-8,
                &|w, _| crossing(&lnmag, w),
            ) && agree(
                &grid.gm_frequencies,
                &grid.gain_margins,
                &pm.gm_frequencies,
                &pm.gain_margins,
                1e-7,
                &|w, _| crossing(&im, w),
            ) && agree(
                &grid.sm_frequencies,
                &grid.stability_margins,
                &pm.sm_frequencies,
                &pm.stability_margins,
                1e-5,
                &minimum,
            );
            assert!(
                ok,
                "case {case}: L = {num:?} / {den:?}\npolynomial {pm:?}\ngrid {grid:?}"
            );
        }
        assert!(compared >= 1990, "only {compared} loops compared");
    }
}
