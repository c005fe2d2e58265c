//! System norms: H2 (through the Gramians) and H-infinity (Hamiltonian imaginary-axis eigenvalue iteration).
//!
//! # H2
//! For a stable continuous model with `D = 0`, `||G||_2^2 = trace(C W_c C^T) = trace(B^T W_o B)`, `W_c` solving
//! `A W_c + W_c A^T + B B^T = 0`. With `D != 0` (continuous) or an unstable model the norm is infinite.
//! Discrete time: `||G||_2^2 = trace(C W_c C^T + D D^T)` with `A W_c A^T - W_c + B B^T = 0`.
//!
//! # H-infinity
//! `||G||_inf = sup_w sigma_max(G(j w))` for a stable model (infinite otherwise). We use the algorithm of
//! N. A. Bruinsma and M. Steinbuch, "A fast algorithm to compute the H-infinity norm of a transfer function
//! matrix", Systems & Control Letters 14 (1990) 287-293, a quadratically convergent refinement of
//! S. Boyd and V. Balakrishnan's bisection (1990): `gamma > sigma_max(D)` is exceeded by `sigma_max(G(j w))` at
//! some `w` iff the Hamiltonian
//!
//! ```text
//!     H(gamma) = [ A - B R^-1 D^T C           -gamma B R^-1 B^T        ]
//!                [ gamma C^T S^-1 C        -(A - B R^-1 D^T C)^T       ],
//!     R = D^T D - gamma^2 I,  S = D D^T - gamma^2 I,
//! ```
//!
//! has eigenvalues `j w` on the imaginary axis. Starting from a lower bound (the gain at 0, at infinity and at
//! the pole frequencies), each step takes `gamma = (1 + 2 tol) gamma_lb`, collects the imaginary-axis
//! eigenvalues `w_1 < .. < w_k`, and raises `gamma_lb` to the largest `sigma_max(G(j (w_i + w_{i+1})/2))`;
//! it stops when no imaginary eigenvalue remains (then `gamma_lb <= norm < (1 + 2 tol) gamma_lb`). The value
//! is finally polished by a golden-section search of `sigma_max(G(j w))` over the last bracket
//! `[w_i, w_{i+1}]` that contained the peak.
//!
//! Discrete models are mapped to continuous ones by the bilinear (Cayley) transform `z = (1 + s)/(1 - s)`,
//! which maps the unit circle onto the imaginary axis and preserves the H-infinity norm:
//! `A_c = (A + I)^-1 (A - I)`, `B_c = sqrt(2) (A + I)^-1 B`, `C_c = sqrt(2) C (A + I)^-1`,
//! `D_c = D - C (A + I)^-1 B`; a peak at `w_c` is at `theta = 2 atan(w_c)`, i.e. `w = theta / ts` rad/s.

use super::gram::{gram, GramKind};
use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::{Ss, C64};

/// `G(x) = C (x I - A)^{-1} B + D` at a complex point; errors when `x` is (numerically) a pole.
pub(crate) fn eval_point(sys: &Ss, x: C64) -> Result<faer::Mat<C64>> {
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    let dc = faer::Mat::<C64>::from_fn(p, m, |i, j| C64::new(sys.d()[(i, j)], 0.0));
    if n == 0 {
        return Ok(dc);
    }
    let a = sys.a();
    let k = faer::Mat::<C64>::from_fn(n, n, |i, j| {
        let v = C64::new(-a[(i, j)], 0.0);
        if i == j {
            v + x
        } else {
            v
        }
    });
    let b = faer::Mat::<C64>::from_fn(n, m, |i, j| C64::new(sys.b()[(i, j)], 0.0));
    use faer::linalg::solvers::Solve;
    let lu = k.partial_piv_lu();
    let sol = lu.solve(&b);
    let c = faer::Mat::<C64>::from_fn(p, n, |i, j| C64::new(sys.c()[(i, j)], 0.0));
    let g = &c * &sol + &dc;
    for i in 0..p {
        for j in 0..m {
            if !(g[(i, j)].re.is_finite() && g[(i, j)].im.is_finite()) {
                return Err(LtiError::Singular {
                    what: format!("x I - A at x = {x}"),
                    rcond: 0.0,
                });
            }
        }
    }
    Ok(g)
}

/// Frequency response matrix `G(j w)` (continuous) or `G(e^{j w ts})` (discrete) at `w` rad/s.
pub fn freq_eval(sys: &Ss, w: f64) -> Result<faer::Mat<C64>> {
    let x = match sys.domain() {
        Domain::Continuous => C64::new(0.0, w),
        Domain::Discrete { ts } => C64::from_polar(1.0, w * ts),
    };
    eval_point(sys, x)
}

/// H2 norm; `inf` for an unstable model and for a continuous model with `D != 0` (see the module docs).
pub fn h2norm(sys: &Ss) -> Result<f64> {
    if !sys.is_stable()? {
        return Ok(f64::INFINITY);
    }
    let d = sys.d();
    let dd: f64 = (0..d.nrows())
        .map(|i| (0..d.ncols()).map(|j| d[(i, j)].powi(2)).sum::<f64>())
        .sum();
    if sys.domain().is_continuous() && dd > 0.0 {
        return Ok(f64::INFINITY);
    }
    if sys.n_states() == 0 {
        return Ok(dd.sqrt());
    }
    let wc = gram(sys, GramKind::Controllability)?;
    let t = linalg::trace(&(&(sys.c() * &wc) * &linalg::transpose(sys.c())));
    Ok((t.max(0.0) + if sys.domain().is_discrete() { dd } else { 0.0 }).sqrt())
}

/// The H-infinity norm and the frequency where it is attained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// `sup_w sigma_max(G(j w))` (`inf` for an unstable model or a pole on the stability boundary).
    pub norm: f64,
    /// Peak frequency in rad/s (`inf` when the supremum is approached at infinite frequency; for discrete
    /// models within `[0, pi / ts]`).
    pub peak_frequency: f64,
    /// Number of Hamiltonian iterations used.
    pub iterations: usize,
}

fn sigma_max_at(sys: &Ss, w: f64) -> Result<f64> {
    let g = freq_eval(sys, w)?;
    let sv = g
        .singular_values()
        .map_err(|e| LtiError::LinAlg(format!("singular values of G(jw): {e:?}")))?;
    Ok(sv.first().copied().unwrap_or(0.0))
}

/// H-infinity norm (Bruinsma-Steinbuch) with relative tolerance `tol` (default `1e-10`).
pub fn hinfnorm(sys: &Ss, tol: Option<f64>) -> Result<HinfNorm> {
    let tol = tol.unwrap_or(1e-10);
    if !(tol.is_finite() && tol > 0.0) {
        return Err(LtiError::invalid(
            "tol",
            format!("H-infinity tolerance must be positive, got {tol}"),
        ));
    }
    if !sys.is_stable()? {
        let peak = sys
            .poles()?
            .iter()
            .filter(|p| !sys.domain().is_stable_pole_tol(**p, sys.stability_tolerance()))
            .map(|p| match sys.domain() {
                Domain::Continuous => p.im.abs(),
                Domain::Discrete { ts } => p.arg().abs() / ts,
            })
            .next()
            .unwrap_or(0.0);
        return Ok(HinfNorm {
            norm: f64::INFINITY,
            peak_frequency: peak,
            iterations: 0,
        });
    }
    match sys.domain() {
        Domain::Continuous => hinf_continuous(sys, tol),
        Domain::Discrete { ts } => {
            let n = sys.n_states();
            if n == 0 {
                let r = hinf_continuous(sys, tol)?;
                return Ok(HinfNorm {
                    peak_frequency: 0.0,
                    ..r
                });
            }
            let api = Mat::from_fn(n, n, |i, j| sys.a()[(i, j)] + if i == j { 1.0 } else { 0.0 });
            let ami = Mat::from_fn(n, n, |i, j| sys.a()[(i, j)] - if i == j { 1.0 } else { 0.0 });
            let inv = linalg::inverse(&api)?;
            let r2 = std::f64::consts::SQRT_2;
            let ac = &inv * &ami;
            let bc = linalg::scale(&(&inv * sys.b()), r2);
            let cc = linalg::scale(&(sys.c() * &inv), r2);
            let dc = sys.d() - &(&(sys.c() * &inv) * sys.b());
            let cs = Ss::new(ac, bc, cc, dc)?;
            let r = hinf_continuous(&cs, tol)?;
            let theta = if r.peak_frequency.is_infinite() {
                std::f64::consts::PI
            } else {
                2.0 * r.peak_frequency.atan()
            };
            Ok(HinfNorm {
                norm: r.norm,
                peak_frequency: theta / ts,
                iterations: r.iterations,
            })
        }
    }
}

fn hinf_continuous(sys: &Ss, tol: f64) -> Result<HinfNorm> {
    let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
    let d = sys.d();
    let sd = linalg::singular_values(d)?.first().copied().unwrap_or(0.0);
    if n == 0 {
        return Ok(HinfNorm {
            norm: sd,
            peak_frequency: 0.0,
            iterations: 0,
        });
    }
    // Initial lower bound: gain at infinity, at 0 and at the pole frequencies (Bruinsma-Steinbuch, step 1).
    let mut lb = sd;
    let mut wpeak = f64::INFINITY;
    let mut cands = vec![0.0];
    for pl in sys.poles()? {
        let w = if pl.im != 0.0 {
            // The resonance frequency of the pair; |pole| for well damped pairs.
            let r = pl.norm();
            let ratio = (pl.im / pl.re).abs();
            if ratio > 0.1 {
                r.max(pl.im.abs())
            } else {
                r
            }
        } else {
            pl.re.abs()
        };
        cands.push(w);
    }
    for w in cands {
        let g = sigma_max_at(sys, w)?;
        if g > lb {
            lb = g;
            wpeak = w;
        }
    }
    if lb == 0.0 {
        return Ok(HinfNorm {
            norm: 0.0,
            peak_frequency: 0.0,
            iterations: 0,
        });
    }
    let a = sys.a();
    let b = sys.b();
    let c = sys.c();
    let dt = linalg::transpose(d);
    let mut iterations = 0;
    let mut bracket: Option<(f64, f64)> = None;
    loop {
        iterations += 1;
        if iterations > 500 {
            return Err(LtiError::NotConverged {
                method: "H-infinity norm (Bruinsma-Steinbuch)".into(),
                iterations,
                residual: lb,
            });
        }
        let gamma = (1.0 + 2.0 * tol) * lb;
        let g2 = gamma * gamma;
        let r = Mat::from_fn(m, m, |i, j| (&dt * d)[(i, j)] - if i == j { g2 } else { 0.0 });
        let s = Mat::from_fn(p, p, |i, j| (d * &dt)[(i, j)] - if i == j { g2 } else { 0.0 });
        let ri = linalg::inverse(&r)?;
        let si = linalg::inverse(&s)?;
        let a11 = a - &(&(&(b * &ri) * &dt) * c);
        let h12 = linalg::scale(&(&(b * &ri) * &linalg::transpose(b)), -gamma);
        let h21 = linalg::scale(&(&(&linalg::transpose(c) * &si) * c), gamma);
        let h22 = linalg::scale(&linalg::transpose(&a11), -1.0);
        let h = linalg::block2(&a11, &h12, &h21, &h22);
        let eig = linalg::eigenvalues(&h)?;
        let hn = linalg::norm_fro(&h).max(f64::MIN_POSITIVE);
        let mut ws: Vec<f64> = eig
            .iter()
            .filter(|e| e.im > 0.0 && e.re.abs() <= 1e-8 * e.norm().max(hn * 1e-8).max(1e-300))
            .map(|e| e.im)
            .collect();
        // A zero eigenvalue (w = 0) also counts.
        if eig.iter().any(|e| e.norm() <= 1e-10 * hn) {
            ws.push(0.0);
        }
        ws.sort_by(|x, y| x.total_cmp(y));
        ws.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * x.abs().max(1.0));
        if ws.is_empty() {
            break;
        }
        let mut best = lb;
        let mut bw = wpeak;
        // Probes: midpoints of consecutive imaginary-axis frequencies (each with its bracket), and the
        // frequencies themselves.
        let mut probes: Vec<(f64, Option<(f64, f64)>)> = ws
            .windows(2)
            .map(|p| (0.5 * (p[0] + p[1]), Some((p[0], p[1]))))
            .collect();
        probes.extend(ws.iter().map(|&w| (w, None)));
        for (w, br) in probes {
            let g = sigma_max_at(sys, w)?;
            if g > best {
                best = g;
                bw = w;
                bracket = br;
            }
        }
        if best <= lb * (1.0 + tol) {
            if best > lb {
                lb = best;
                wpeak = bw;
            }
            break;
        }
        lb = best;
        wpeak = bw;
    }
    // The iteration leaves gamma_lb within the relative tolerance of the peak; polish the value by a
    // golden-section search of sigma_max over the last bracket [w_i, w_{i+1}] that contains the peak.
    if let Some((lo, hi)) = bracket {
        let (w, g) = golden_max(|w| sigma_max_at(sys, w), lo, hi, wpeak)?;
        if g > lb {
            lb = g;
            wpeak = w;
        }
    }
    Ok(HinfNorm {
        norm: lb,
        peak_frequency: wpeak,
        iterations,
    })
}

/// Golden-section maximization of a unimodal function on `[lo, hi]` (60 steps), also comparing `start`.
fn golden_max(f: impl Fn(f64) -> Result<f64>, lo: f64, hi: f64, start: f64) -> Result<(f64, f64)> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - r * (b - a);
    let mut x2 = a + r * (b - a);
    let mut f1 = f(x1)?;
    let mut f2 = f(x2)?;
    let mut best = (start, f(start)?);
    for _ in 0..60 {
        if f1 > best.1 {
            best = (x1, f1);
        }
        if f2 > best.1 {
            best = (x2, f2);
        }
        if b - a <= 1e-15 * b.abs().max(1e-300) {
            break;
        }
        if f1 < f2 {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + r * (b - a);
            f2 = f(x2)?;
        } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - r * (b - a);
            f1 = f(x1)?;
        }
    }
    Ok(best)
}
