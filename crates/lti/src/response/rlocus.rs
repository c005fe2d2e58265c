//! Root locus and pole-zero map.
//!
//! The closed-loop poles of `1 + k L(s) = 0`, `L = N/D`, are the roots of `D(s) + k N(s)`: eigenvalues of the
//! balanced companion matrix (as `numpy.roots`, backward stable; no Newton polishing, which would spoil the
//! symmetric spread of multiple-root clusters where branches meet). Where the leading coefficient cancels the missing roots
//! have gone to infinity and are reported as `inf`.
//!
//! **Branches** are kept continuous by matching the roots at each gain to those at the previous gain: the pair
//! with the smallest distance is matched first, then the next among the remaining, and so on (greedy assignment).
//!
//! **Automatic gains** ([`rlocus`]): `k = 0`, the gains of the breakaway/break-in points (the roots `s` of
//! `N'(s) D(s) - N(s) D'(s) = 0` where `k = -D(s)/N(s)` is real and positive), and a logarithmic range spanning
//! four decades below and above the gains `|D(j w_n)/N(j w_n)|` at which the loop gain is 1 near each pole and
//! zero. The grid is then refined by bisection (geometric in `k`) wherever a branch moves more than 5 % of the
//! root scale between neighbouring gains, which makes it dense where branches meet (the roots move like
//! `sqrt(k - k_b)` there) or move fast. At most 4000 gains.

use crate::error::{LtiError, Result};
use crate::poly;
use crate::{Ss, Tf, C64};

/// Root locus data.
#[derive(Debug, Clone, PartialEq)]
pub struct RootLocus {
    /// Gains, increasing.
    pub gains: Vec<f64>,
    /// Closed-loop poles, `roots[g][b]` on branch `b` at `gains[g]` (branches continuous in `g`).
    pub roots: Vec<Vec<C64>>,
    /// Open-loop poles (branch starts).
    pub poles: Vec<C64>,
    /// Open-loop zeros (branch ends).
    pub zeros: Vec<C64>,
    /// Breakaway / break-in points `(k, s)` with `k > 0`.
    pub breakaway: Vec<(f64, C64)>,
}

/// Pole-zero map data.
#[derive(Debug, Clone, PartialEq)]
pub struct PzMap {
    /// Poles.
    pub poles: Vec<C64>,
    /// Zeros (transmission zeros for a SISO model).
    pub zeros: Vec<C64>,
}

/// Roots as the eigenvalues of the balanced companion matrix, without Newton polishing: backward stable, so
/// that clusters of multiple roots keep their symmetric spread (a polished cluster reconstructs its polynomial
/// worse).
fn companion_roots(p: &[f64]) -> Result<Vec<C64>> {
    let p = poly::trim(p);
    let nz = p.iter().rev().take_while(|&&c| c == 0.0).count();
    let core = &p[..p.len() - nz];
    let mut out = vec![C64::new(0.0, 0.0); nz];
    let n = core.len().saturating_sub(1);
    if n == 0 {
        return Ok(out);
    }
    let mut comp = crate::linalg::zeros(n, n);
    for j in 0..n {
        comp[(0, j)] = -core[j + 1] / core[0];
    }
    for i in 1..n {
        comp[(i, i - 1)] = 1.0;
    }
    poly::balance_in_place(&mut comp);
    let mut r = crate::linalg::eigenvalues(&comp)?;
    poly::pair_conjugates(&mut r);
    out.extend(r);
    Ok(out)
}

fn closed_loop_roots(num: &[f64], den: &[f64], k: f64) -> Result<Vec<C64>> {
    let n = den.len() - 1;
    let p = poly::add(den, &poly::scale(num, k));
    let pt = poly::trim(&p);
    let mut r = if pt.len() <= 1 { vec![] } else { companion_roots(&pt)? };
    while r.len() < n {
        r.push(C64::new(f64::INFINITY, 0.0));
    }
    Ok(r)
}

fn dist(a: C64, b: C64) -> f64 {
    if a.re.is_infinite() && b.re.is_infinite() {
        0.0
    } else {
        (a - b).norm()
    }
}

/// Reorders `cur` so that `cur[b]` is the root nearest to `prev[b]` (greedy global assignment).
pub fn match_roots(prev: &[C64], cur: &[C64]) -> Vec<C64> {
    let n = prev.len().min(cur.len());
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(n * n);
    for (i, &a) in prev.iter().enumerate() {
        for (j, &b) in cur.iter().enumerate() {
            pairs.push((dist(a, b), i, j));
        }
    }
    pairs.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap_or(std::cmp::Ordering::Equal));
    let mut out = vec![C64::new(f64::NAN, f64::NAN); prev.len()];
    let mut used_p = vec![false; prev.len()];
    let mut used_c = vec![false; cur.len()];
    for (_, i, j) in pairs {
        if !used_p[i] && !used_c[j] {
            out[i] = cur[j];
            used_p[i] = true;
            used_c[j] = true;
        }
    }
    out
}

fn check_loop(l: &Tf) -> Result<()> {
    if !l.is_proper() {
        return Err(LtiError::Unsupported("root locus of an improper loop".into()));
    }
    Ok(())
}

/// Closed-loop poles at the given gains, branches matched continuously (in the order of `gains`).
pub fn rlocus_at(l: &Tf, gains: &[f64]) -> Result<Vec<Vec<C64>>> {
    check_loop(l)?;
    crate::error::check_finite("gains", gains)?;
    let raw = gains
        .iter()
        .map(|&k| closed_loop_roots(l.num(), l.den(), k))
        .collect::<Result<Vec<_>>>()?;
    Ok(match_branches(&raw))
}

/// Orders the roots of each gain (`raw[g]`, in any order) so that branch `b` is continuous in `g`.
fn match_branches(raw: &[Vec<C64>]) -> Vec<Vec<C64>> {
    let mut out: Vec<Vec<C64>> = Vec::with_capacity(raw.len());
    for r in raw {
        let r = match out.last() {
            Some(prev) => match_roots(prev, r),
            None => r.clone(),
        };
        out.push(r);
    }
    out
}

/// Breakaway and break-in points: roots of `N' D - N D'` with real positive `k = -D/N`.
pub fn breakaway_points(l: &Tf) -> Result<Vec<(f64, C64)>> {
    let (n, d) = (l.num(), l.den());
    let q = poly::sub(&poly::mul(&poly::deriv(n), d), &poly::mul(n, &poly::deriv(d)));
    let q = poly::trim(&q);
    if q.len() <= 1 {
        return Ok(vec![]);
    }
    let mut out = vec![];
    for s in poly::roots(&q)? {
        let ns = poly::eval_c(n, s);
        if ns.norm() == 0.0 {
            continue;
        }
        let k = -(poly::eval_c(d, s) / ns);
        if k.re > 0.0 && k.im.abs() <= 1e-6 * k.norm() {
            out.push((k.re, s));
        }
    }
    out.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
    Ok(out)
}

/// Root locus over an automatic, adaptively refined gain grid (see the module docs).
pub fn rlocus(l: &Tf) -> Result<RootLocus> {
    check_loop(l)?;
    let poles = l.poles()?;
    let zeros = l.zeros()?;
    let breakaway = breakaway_points(l)?;
    // Reference gains where |k L(j wn)| = 1 near each feature.
    let mut kref: Vec<f64> = vec![];
    for r in poles.iter().chain(zeros.iter()) {
        let wn = r.norm();
        if wn > 0.0 {
            let s = C64::new(0.0, wn);
            let v = (poly::eval_c(l.den(), s) / poly::eval_c(l.num(), s)).norm();
            if v.is_finite() && v > 0.0 {
                kref.push(v);
            }
        }
    }
    let v1 = (poly::eval_c(l.den(), C64::new(0.0, 1.0)) / poly::eval_c(l.num(), C64::new(0.0, 1.0))).norm();
    if v1.is_finite() && v1 > 0.0 {
        kref.push(v1);
    }
    if kref.is_empty() {
        kref.push(1.0);
    }
    // Within the finite range (a high-degree denominator makes |D(j wn)| overflow near 1e308).
    let kmin = (kref.iter().cloned().fold(f64::INFINITY, f64::min) * 1e-4).clamp(1e-300, 1e299);
    let kmax = (kref.iter().cloned().fold(0.0, f64::max) * 1e4).clamp(kmin * 10.0, 1e300);
    let (lo, hi) = (kmin.log10(), kmax.log10());
    let nbase = 60;
    let mut gains: Vec<f64> = vec![0.0];
    for i in 0..=nbase {
        gains.push(10f64.powf(lo + (hi - lo) * i as f64 / nbase as f64));
    }
    for (k, _) in &breakaway {
        gains.push(*k);
    }
    gains.retain(|g| g.is_finite());
    gains.sort_by(f64::total_cmp);
    gains.dedup();
    let scale = poles
        .iter()
        .chain(zeros.iter())
        .map(|r| r.norm())
        .fold(0.0, f64::max)
        .max(1e-3);
    // Adaptive refinement: the roots of a gain are computed once (an O(n^3) eigenvalue problem each) and the
    // branches re-matched over the whole sequence after every pass (O(n^2 log n) per gain).
    let mut raw = gains
        .iter()
        .map(|&k| closed_loop_roots(l.num(), l.den(), k))
        .collect::<Result<Vec<_>>>()?;
    let mut roots = match_branches(&raw);
    for _pass in 0..12 {
        let (mut new_g, mut new_raw) = (vec![gains[0]], vec![raw[0].clone()]);
        let mut inserted = false;
        for i in 1..gains.len() {
            let moved = roots[i - 1]
                .iter()
                .zip(&roots[i])
                .map(|(a, b)| {
                    let d = dist(*a, *b);
                    if d.is_finite() {
                        d / (0.05 * (scale + 0.5 * (a.norm() + b.norm()).min(1e6 * scale)))
                    } else {
                        0.0
                    }
                })
                .fold(0.0, f64::max);
            if moved > 1.0 && gains.len() + new_g.len() < 4000 {
                let (a, b) = (gains[i - 1], gains[i]);
                let mid = if a > 0.0 { (a * b).sqrt() } else { b * 1e-3 };
                if mid > a && mid < b {
                    new_g.push(mid);
                    new_raw.push(closed_loop_roots(l.num(), l.den(), mid)?);
                    inserted = true;
                }
            }
            new_g.push(gains[i]);
            new_raw.push(std::mem::take(&mut raw[i]));
        }
        gains = new_g;
        raw = new_raw;
        roots = match_branches(&raw);
        if !inserted {
            break;
        }
    }
    Ok(RootLocus {
        gains,
        roots,
        poles,
        zeros,
        breakaway,
    })
}

/// Pole-zero map of a transfer function.
pub fn pzmap_tf(tf: &Tf) -> Result<PzMap> {
    Ok(PzMap {
        poles: tf.poles()?,
        zeros: tf.zeros()?,
    })
}

/// Pole-zero map of a SISO state-space model (zeros of its transfer function); for MIMO models the zeros are
/// left empty (use the invariant zeros of `crate::analysis`).
pub fn pzmap(sys: &Ss) -> Result<PzMap> {
    let zeros = if sys.is_siso() && sys.n_states() > 0 {
        crate::convert::ss2tf(sys)?.zeros()?
    } else {
        vec![]
    };
    Ok(PzMap {
        poles: sys.poles()?,
        zeros,
    })
}

/// A rectangular window of the complex plane for a root-locus or pole-zero plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotWindow {
    /// Smallest real part shown.
    pub re_min: f64,
    /// Largest real part shown.
    pub re_max: f64,
    /// Smallest imaginary part shown.
    pub im_min: f64,
    /// Largest imaginary part shown.
    pub im_max: f64,
}

impl PlotWindow {
    /// Whether `z` lies inside the window (boundary included).
    pub fn contains(&self, z: C64) -> bool {
        z.re >= self.re_min && z.re <= self.re_max && z.im >= self.im_min && z.im <= self.im_max
    }
}

/// The axis window of a root locus: the bounding box of every finite open-loop pole and zero, and of the
/// finite breakaway points, widened by 20 % of its size on each side (at least `0.2` times the largest root
/// modulus, or 1 when every root is at the origin), so that each pole and zero is inside with a margin;
/// symmetric about the real axis, and always containing a part of the imaginary axis (`re_max >= 0.1 * span`).
/// Non-finite entries (roots gone to infinity) are ignored.
pub fn rlocus_window(locus: &RootLocus) -> PlotWindow {
    let pts: Vec<C64> = locus
        .poles
        .iter()
        .chain(&locus.zeros)
        .copied()
        .chain(locus.breakaway.iter().map(|b| b.1))
        .filter(|z| z.re.is_finite() && z.im.is_finite())
        .collect();
    window_around(&pts)
}

/// [`rlocus_window`] from the open-loop poles and zeros of a loop transfer function directly.
pub fn rlocus_window_tf(l: &Tf) -> Result<PlotWindow> {
    let mut pts = l.poles()?;
    pts.extend(l.zeros()?);
    pts.retain(|z| z.re.is_finite() && z.im.is_finite());
    Ok(window_around(&pts))
}

fn window_around(pts: &[C64]) -> PlotWindow {
    let big = pts.iter().map(|z| z.norm()).fold(0.0f64, f64::max);
    let (mut r0, mut r1, mut i1) = (0.0f64, 0.0f64, 0.0f64);
    for z in pts {
        r0 = r0.min(z.re);
        r1 = r1.max(z.re);
        i1 = i1.max(z.im.abs());
    }
    let span = (r1 - r0).max(2.0 * i1).max(if big > 0.0 { big } else { 1.0 });
    let pad = 0.2 * span;
    PlotWindow {
        re_min: r0 - pad,
        re_max: (r1 + pad).max(0.1 * span),
        im_min: -(i1 + pad),
        im_max: i1 + pad,
    }
}
