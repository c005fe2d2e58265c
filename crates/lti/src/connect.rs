//! Interconnections of state-space models and minimal realizations.
//!
//! - [`series`]`(g1, g2)` is `G2 G1` (the output of `g1` drives `g2`), with state `[x1; x2]`:
//!   `A = [A1 0; B2 C1 A2]`, `B = [B1; B2 D1]`, `C = [D2 C1, C2]`, `D = D2 D1`.
//! - [`parallel`]`(g1, g2)` is `G1 + G2`: block-diagonal `A`, `B = [B1; B2]`, `C = [C1 C2]`, `D = D1 + D2`.
//! - [`feedback`]`(g, h, sign)` closes `e = r + sign * H y`, `y = G e` (`sign = -1`: negative feedback, MATLAB's
//!   default): with `F = (I - sign D1 D2)^-1` (an error when singular: an algebraic loop without solution),
//!   `y = F (C1 x1 + sign D1 C2 x2 + D1 r)` and `e = r + sign (C2 x2 + D2 y)`, giving
//!   `A = [A1 + B1 E1, B1 E2; B2 Y1, A2 + B2 Y2]`, `B = [B1 E3; B2 Y3]`, `C = [Y1, Y2]`, `D = Y3`, where
//!   `y = Y1 x1 + Y2 x2 + Y3 r`, `e = E1 x1 + E2 x2 + E3 r`.
//! - [`append`] (block-diagonal, inputs and outputs stacked) and [`stack_outputs`] (same input, outputs stacked).
//! - [`minreal_tf`]: pole-zero cancellation within a tolerance; [`minreal_ss`]: Kalman decomposition by
//!   orthogonal staircase forms (Rosenbrock 1970; Varga, "Minimal realization procedures based on balancing
//!   and related techniques", 1991): the controllable part of `(A, B)` by the controllability staircase, then
//!   the observable part of that by the dual staircase. Each staircase step compresses the current input
//!   block by an SVD (rank decided against `tol`), so no powers of `A` are formed.

use crate::analysis;
use crate::balance;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::poly;
use crate::{Ss, Tf, C64};

fn check_domain(g1: &Ss, g2: &Ss) -> Result<()> {
    g1.domain().check_same(&g2.domain())
}

/// Series connection `G2 G1` (`g1` first); `g1`'s outputs must match `g2`'s inputs.
pub fn series(g1: &Ss, g2: &Ss) -> Result<Ss> {
    check_domain(g1, g2)?;
    if g1.n_outputs() != g2.n_inputs() {
        return Err(LtiError::dim(
            "series: outputs of g1 vs inputs of g2",
            g2.n_inputs(),
            g1.n_outputs(),
        ));
    }
    let (n1, n2) = (g1.n_states(), g2.n_states());
    let a = linalg::block2(g1.a(), &Mat::zeros(n1, n2), &(g2.b() * g1.c()), g2.a());
    let b = linalg::vcat(g1.b(), &(g2.b() * g1.d()));
    let c = linalg::hcat(&(g2.d() * g1.c()), g2.c());
    let d = g2.d() * g1.d();
    Ss::with_domain(a, b, c, d, g1.domain())
}

/// Parallel connection `G1 + G2` (same input and output counts).
pub fn parallel(g1: &Ss, g2: &Ss) -> Result<Ss> {
    check_domain(g1, g2)?;
    if g1.n_inputs() != g2.n_inputs() || g1.n_outputs() != g2.n_outputs() {
        return Err(LtiError::dim(
            "parallel: g2 size (outputs x inputs)",
            format!("{}x{}", g1.n_outputs(), g1.n_inputs()),
            format!("{}x{}", g2.n_outputs(), g2.n_inputs()),
        ));
    }
    let (n1, n2) = (g1.n_states(), g2.n_states());
    let a = linalg::block2(g1.a(), &Mat::zeros(n1, n2), &Mat::zeros(n2, n1), g2.a());
    let b = linalg::vcat(g1.b(), g2.b());
    let c = linalg::hcat(g1.c(), g2.c());
    let d = g1.d() + g2.d();
    Ss::with_domain(a, b, c, d, g1.domain())
}

/// Feedback connection `y = G e`, `e = r + sign H y` (`sign = -1` negative feedback, `+1` positive).
/// `h` maps the outputs of `g` back to its inputs. Errors when `I - sign D_g D_h` is singular.
pub fn feedback(g: &Ss, h: &Ss, sign: f64) -> Result<Ss> {
    check_domain(g, h)?;
    if sign != 1.0 && sign != -1.0 {
        return Err(LtiError::invalid(
            "sign",
            format!("feedback sign must be +1 or -1, got {sign}"),
        ));
    }
    let (m, p) = (g.n_inputs(), g.n_outputs());
    if h.n_inputs() != p || h.n_outputs() != m {
        return Err(LtiError::dim(
            "feedback: h size (outputs x inputs)",
            format!("{m}x{p}"),
            format!("{}x{}", h.n_outputs(), h.n_inputs()),
        ));
    }
    let (a1, b1, c1, d1) = (g.a(), g.b(), g.c(), g.d());
    let (a2, b2, c2, d2) = (h.a(), h.b(), h.c(), h.d());
    let d1d2 = d1 * d2;
    let loop_m = Mat::from_fn(p, p, |i, j| if i == j { 1.0 } else { 0.0 } - sign * d1d2[(i, j)]);
    let (f, _) = linalg::inverse_with_rcond(&loop_m).map_err(|e| match e {
        LtiError::Singular { rcond, .. } => LtiError::Singular {
            what: format!("algebraic loop I - ({sign}) D_g D_h"),
            rcond,
        },
        other => other,
    })?;
    let y1 = &f * c1;
    let y2 = linalg::scale(&(&(&f * d1) * c2), sign);
    let y3 = &f * d1;
    let e1 = linalg::scale(&(d2 * &y1), sign);
    let e2 = linalg::scale(&(c2 + &(d2 * &y2)), sign);
    let e3 = Mat::from_fn(m, m, |i, j| if i == j { 1.0 } else { 0.0 } + sign * (d2 * &y3)[(i, j)]);
    let a = linalg::block2(&(a1 + &(b1 * &e1)), &(b1 * &e2), &(b2 * &y1), &(a2 + &(b2 * &y2)));
    let b = linalg::vcat(&(b1 * &e3), &(b2 * &y3));
    let c = linalg::hcat(&y1, &y2);
    Ss::with_domain(a, b, c, y3, g.domain())
}

/// Block-diagonal append: inputs `[u1; u2]`, outputs `[y1; y2]`, no coupling.
pub fn append(g1: &Ss, g2: &Ss) -> Result<Ss> {
    check_domain(g1, g2)?;
    let (n1, n2) = (g1.n_states(), g2.n_states());
    let a = linalg::block2(g1.a(), &Mat::zeros(n1, n2), &Mat::zeros(n2, n1), g2.a());
    let b = linalg::block2(
        g1.b(),
        &Mat::zeros(n1, g2.n_inputs()),
        &Mat::zeros(n2, g1.n_inputs()),
        g2.b(),
    );
    let c = linalg::block2(
        g1.c(),
        &Mat::zeros(g1.n_outputs(), n2),
        &Mat::zeros(g2.n_outputs(), n1),
        g2.c(),
    );
    let d = linalg::block2(
        g1.d(),
        &Mat::zeros(g1.n_outputs(), g2.n_inputs()),
        &Mat::zeros(g2.n_outputs(), g1.n_inputs()),
        g2.d(),
    );
    Ss::with_domain(a, b, c, d, g1.domain())
}

/// Output stacking `[G1; G2]`: one shared input vector, outputs `[y1; y2]` (same input count).
pub fn stack_outputs(g1: &Ss, g2: &Ss) -> Result<Ss> {
    check_domain(g1, g2)?;
    if g1.n_inputs() != g2.n_inputs() {
        return Err(LtiError::dim(
            "stack_outputs: inputs of g2",
            g1.n_inputs(),
            g2.n_inputs(),
        ));
    }
    let (n1, n2) = (g1.n_states(), g2.n_states());
    let a = linalg::block2(g1.a(), &Mat::zeros(n1, n2), &Mat::zeros(n2, n1), g2.a());
    let b = linalg::vcat(g1.b(), g2.b());
    let c = linalg::block2(
        g1.c(),
        &Mat::zeros(g1.n_outputs(), n2),
        &Mat::zeros(g2.n_outputs(), n1),
        g2.c(),
    );
    let d = linalg::vcat(g1.d(), g2.d());
    Ss::with_domain(a, b, c, d, g1.domain())
}

/// The result of [`minreal_tf`].
#[derive(Debug, Clone)]
pub struct MinrealTf {
    /// The reduced transfer function (same gain at high frequency: leading-coefficient ratio kept).
    pub tf: Tf,
    /// The cancelled `(zero, pole)` pairs.
    pub cancelled: Vec<(C64, C64)>,
}

/// Pole-zero cancellation: each zero `z` is cancelled against the nearest remaining pole `p` when
/// `|z - p| < t`, with `t = tol` if given, otherwise python-control's default
/// `t = 1000 max(eps, |z| sqrt(eps))`. The gain (ratio of the leading coefficients) is kept, and the result
/// is rebuilt from the remaining roots.
pub fn minreal_tf(tf: &Tf, tol: Option<f64>) -> Result<MinrealTf> {
    if let Some(t) = tol {
        if !(t.is_finite() && t >= 0.0) {
            return Err(LtiError::invalid(
                "tol",
                format!("cancellation tolerance must be finite and >= 0, got {t}"),
            ));
        }
    }
    if poly::is_zero(tf.num()) {
        return Ok(MinrealTf {
            tf: Tf::with_domain(&[0.0], &[1.0], tf.domain())?,
            cancelled: vec![],
        });
    }
    let zeros = tf.zeros()?;
    let mut poles = tf.poles()?;
    let mut kept = vec![];
    let mut cancelled = vec![];
    let sqrt_eps = f64::EPSILON.sqrt();
    for z in zeros {
        let t = tol.unwrap_or_else(|| 1000.0 * f64::EPSILON.max(z.norm() * sqrt_eps));
        let best = poles
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (z - p).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((i, d)) if d < t => {
                cancelled.push((z, poles[i]));
                poles.remove(i);
            }
            _ => kept.push(z),
        }
    }
    let k = tf.num()[0] / tf.den()[0];
    // Conjugate-pair cancellation can be asymmetric within the tolerance; from_roots keeps the real part.
    let num = poly::scale(&poly::from_roots(&kept), k);
    let den = poly::from_roots(&poles);
    Ok(MinrealTf {
        tf: Tf::with_domain(&num, &den, tf.domain())?,
        cancelled,
    })
}

/// Controllability staircase of `(A, B)`: orthogonal `Z` with `Z^T A Z = [A_c *; 0 A_u]`, `Z^T B = [B_c; 0]`;
/// returns `(Z, n_c)`. Rank decisions: singular values above `tol`.
pub fn controllability_staircase(a: &Mat, b: &Mat, tol: f64) -> Result<(Mat, usize)> {
    let n = a.nrows();
    let mut at = a.clone();
    let mut z = linalg::eye(n);
    let mut k = 0usize;
    let mut blk = b.clone(); // the "input" block acting on states k..n
    while k < n {
        let (u, s, _) = linalg::svd_full(&blk)?;
        let r = s.iter().filter(|&&x| x > tol).count();
        if r == 0 {
            break;
        }
        // Q = diag(I_k, U)
        let q = Mat::from_fn(n, n, |i, j| {
            if i < k || j < k {
                if i == j {
                    1.0
                } else {
                    0.0
                }
            } else {
                u[(i - k, j - k)]
            }
        });
        at = &(&linalg::transpose(&q) * &at) * &q;
        z = &z * &q;
        let k_new = k + r;
        if k_new >= n {
            k = n;
            break;
        }
        blk = linalg::sub(&at, k_new, n, k, k_new);
        k = k_new;
    }
    Ok((z, k))
}

/// Minimal realization by the Kalman decomposition (orthogonal staircases, see the module documentation).
/// The model is first state-scaled ([`balance::ssbal`]); `tol` is relative to `||[A B]||_F` (resp.
/// `||[A; C]||_F`) of the scaled model, default `1e-10`. The result's transfer function equals the model's.
pub fn minreal_ss(sys: &Ss, tol: Option<f64>) -> Result<Ss> {
    let rel = tol.unwrap_or(1e-10);
    if !(rel.is_finite() && rel >= 0.0) {
        return Err(LtiError::invalid(
            "tol",
            format!("minreal tolerance must be finite and >= 0, got {rel}"),
        ));
    }
    if sys.n_states() == 0 {
        return Ok(sys.clone());
    }
    let scaled = balance::apply_scaling(sys, &balance::balance_abc(sys.a(), sys.b(), sys.c()))?;
    // Controllable part.
    let nab = linalg::norm_fro(&linalg::hcat(scaled.a(), scaled.b())).max(f64::MIN_POSITIVE);
    let (z, nc) = controllability_staircase(scaled.a(), scaled.b(), rel * nab)?;
    let n = sys.n_states();
    let zc = linalg::sub(&z, 0, n, 0, nc);
    let zct = linalg::transpose(&zc);
    let ac = &(&zct * scaled.a()) * &zc;
    let bc = &zct * scaled.b();
    let cc = scaled.c() * &zc;
    if nc == 0 {
        return Ss::static_gain(sys.d().clone(), sys.domain());
    }
    // Observable part of the controllable part, through the dual staircase.
    let act = linalg::transpose(&ac);
    let cct = linalg::transpose(&cc);
    let nac = linalg::norm_fro(&linalg::vcat(&ac, &cc)).max(f64::MIN_POSITIVE);
    let (w, no) = controllability_staircase(&act, &cct, rel * nac)?;
    if no == 0 {
        return Ss::static_gain(sys.d().clone(), sys.domain());
    }
    let wo = linalg::sub(&w, 0, nc, 0, no);
    let wot = linalg::transpose(&wo);
    let am = &(&wot * &ac) * &wo;
    let bm = &wot * &bc;
    let cm = &cc * &wo;
    Ss::with_domain(am, bm, cm, sys.d().clone(), sys.domain())
}

/// Minimal realization of a SISO transfer function through state space: `tf2ss`, [`minreal_ss`], `ss2tf`.
pub fn minreal_tf_via_ss(tf: &Tf, tol: Option<f64>) -> Result<Tf> {
    let ss = crate::convert::tf2ss(tf)?;
    crate::convert::ss2tf(&minreal_ss(&ss, tol)?)
}

/// Whether a model's realization is minimal (see [`analysis::is_minimal`]).
pub fn is_minimal(sys: &Ss) -> Result<bool> {
    analysis::is_minimal(sys)
}
