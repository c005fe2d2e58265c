//! Continuous and discrete algebraic Riccati equations.
//!
//! - CARE `0 = A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q`, or in G form `0 = Q + A^T X + X A - X G X`:
//!   Laub's method. The Hamiltonian `H = [[F, -G], [-Qs, -F^T]]` (`F = A - B R^-1 S^T`, `G = B R^-1 B^T`,
//!   `Qs = Q - S R^-1 S^T`) is symplectically balanced, brought to real Schur form, its stable eigenvalues are
//!   reordered to the top, and `X = U21 U11^-1` from the leading Schur vectors.
//! - DARE `0 = A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q`: the extended symplectic pencil
//!   of scipy/Van Dooren (which needs neither `A` nor `R` invertible) is compressed by an orthogonal basis of the
//!   complement of `[B; -S; R]`, mapped by a Cayley transform `mu = (lambda - 1)/(lambda + 1)` (or its inverse,
//!   whichever matrix is better conditioned) to a matrix whose left-half-plane invariant subspace is the deflating
//!   subspace inside the unit circle, and that subspace is computed by the ordered Schur form.
//! - Both are followed by Newton refinement (Kleinman for CARE, Hewer for DARE; each step a Lyapunov or Stein
//!   solve by Bartels-Stewart) while the residual is above a few ulps and decreases.
//!
//! Each solve reports the relative residual `||Res||_F / (sum of the Frobenius norms of the terms)` and a
//! condition estimate `(||Q|| + 2 ||A|| ||X|| + ||G|| ||X||^2) / (||X|| sep)` (continuous; the discrete analogue
//! with `||A||^2`), where `sep` is the separation of the closed-loop Lyapunov (Stein) operator, estimated by a few
//! steps of inverse iteration.

// Dense numerical kernels index several arrays with the same loop variable.
#![allow(clippy::needless_range_loop)]

use super::schur::{eig_of_blocks, ordered_schur, real_schur, Sq};
use super::sylvester::{SchurFactor, SquareQr};
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::C64;

/// A solution of an algebraic Riccati equation with its quality figures.
#[derive(Clone, Debug)]
pub struct RiccatiSolution {
    /// The stabilizing solution `X` (symmetric).
    pub x: Mat,
    /// The gain: `R^-1 (B^T X + S^T)` (CARE), `(R + B^T X B)^-1 (B^T X A + S^T)` (DARE); `G X` for the G form.
    pub gain: Mat,
    /// Eigenvalues of the closed loop `A - B K` (`A - G X` for the G form).
    pub closed_loop_poles: Vec<C64>,
    /// Relative residual `||Res||_F / (||Q||_F + ...)` (norms of all the terms of the equation).
    pub residual: f64,
    /// Absolute residual `||Res||_F`.
    pub residual_abs: f64,
    /// Condition estimate of the equation at `X` (relative perturbation amplification).
    pub condition: f64,
    /// Newton refinement steps taken.
    pub refinement_steps: usize,
}

fn check_square(what: &str, a: &Mat, n: usize) -> Result<()> {
    if a.nrows() != n || a.ncols() != n {
        return Err(LtiError::dim(
            what,
            format!("{n}x{n}"),
            format!("{}x{}", a.nrows(), a.ncols()),
        ));
    }
    check_fin(what, a)
}

fn check_fin(what: &str, a: &Mat) -> Result<()> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(LtiError::NonFinite {
                    what: format!("{what}[{i}][{j}]"),
                    value: a[(i, j)],
                });
            }
        }
    }
    Ok(())
}

/// Symmetrizes a matrix that must be symmetric to rounding; names it otherwise.
fn sym_checked(what: &str, q: &Mat) -> Result<Mat> {
    let n = q.nrows();
    let scale = linalg::norm_max(q).max(f64::MIN_POSITIVE);
    let mut worst = 0.0f64;
    for j in 0..n {
        for i in 0..j {
            worst = worst.max((q[(i, j)] - q[(j, i)]).abs());
        }
    }
    if worst > 1e-10 * scale {
        return Err(LtiError::invalid(
            what,
            format!("must be symmetric: largest asymmetry |{what}ij - {what}ji| = {worst:.3e}"),
        ));
    }
    Ok(linalg::symmetrize(q))
}

fn check_r_pd(r: &Mat) -> Result<Mat> {
    let r = sym_checked("R", r)?;
    let ev = linalg::sym_eigenvalues(&r)?;
    let min = ev.first().copied().unwrap_or(1.0);
    let max = ev.last().copied().unwrap_or(1.0).abs();
    if min <= max * f64::EPSILON * r.nrows() as f64 || min <= 0.0 {
        return Err(LtiError::invalid(
            "R",
            format!("must be positive definite: smallest eigenvalue {min:.6e} (largest {max:.6e})"),
        ));
    }
    Ok(r)
}

fn fro(a: &Mat) -> f64 {
    linalg::norm_fro(a)
}

/// The quadratic coefficient `G` of the CARE, explicit (G form) or factored as `B R^-1 B^T`: the factored form
/// evaluates `X G X = (X B)(R^-1 B^T X)` without forming `G`, which matters when `X B` cancels (large `X`).
pub(crate) enum Quad<'a> {
    /// Explicit `G`.
    G(&'a Mat),
    /// `G = B (R^-1 B^T)`.
    Factor {
        /// `B`.
        b: &'a Mat,
        /// `R^-1 B^T`.
        rinv_bt: &'a Mat,
    },
}

impl Quad<'_> {
    fn gx(&self, x: &Mat) -> Mat {
        match self {
            Quad::G(g) => *g * x,
            Quad::Factor { b, rinv_bt } => *b * (*rinv_bt * x),
        }
    }
    fn xgx(&self, x: &Mat) -> Mat {
        match self {
            Quad::G(g) => x * (*g * x),
            Quad::Factor { b, rinv_bt } => (x * *b) * (*rinv_bt * x),
        }
    }
}

/// Continuous-time Riccati residual `F^T X + X F - X G X + Q` (symmetrized) and its relative size.
fn care_residual(f: &Mat, quad: &Quad, q: &Mat, x: &Mat) -> (Mat, f64) {
    let ftx = linalg::transpose(f) * x;
    let xgx = quad.xgx(x);
    let mut res = &ftx + linalg::transpose(&ftx) - &xgx + q;
    res = linalg::symmetrize(&res);
    let denom = fro(q) + 2.0 * fro(&ftx) + fro(&xgx);
    let abs = fro(&res);
    (res, if denom > 0.0 { abs / denom } else { abs })
}

/// The Hamiltonian `[[F, -G], [-Q, -F^T]]` under the symplectic scaling `D = diag(d, 1/d)`, as a
/// [`crate::balance::DiagonalScaling`]: scaling `d_i` by `s` multiplies the column norm of index `i` (its
/// `F` and `Q` parts) by `s` and divides the row norm (its `F` and `G` parts) by `s`.
struct ScaledHamiltonian<'a> {
    f: &'a Mat,
    g: &'a Mat,
    q: &'a Mat,
    d: Vec<f64>,
}

impl crate::balance::DiagonalScaling for ScaledHamiltonian<'_> {
    fn coordinates(&self) -> usize {
        self.f.nrows()
    }
    fn norms(&self, i: usize) -> (f64, f64) {
        let (f, g, q, d) = (self.f, self.g, self.q, &self.d);
        let mut c = 0.0;
        let mut r = 0.0;
        for k in 0..f.nrows() {
            if k != i {
                c += (f[(k, i)] * d[i] / d[k]).abs();
                r += (f[(i, k)] * d[k] / d[i]).abs();
            }
            c += (q[(k, i)] * d[k] * d[i]).abs();
            r += (g[(i, k)] / (d[i] * d[k])).abs();
        }
        (c, r)
    }
    fn scale(&mut self, i: usize, s: f64) {
        self.d[i] *= s;
    }
}

/// Symplectic diagonal scaling `D = diag(d, 1/d)` of the Hamiltonian (powers of two, so exact), chosen by the
/// workspace's one balancing kernel ([`crate::balance::diagonal_balance`]) to equilibrate `F`, `G` and `Q`:
/// `F' = D^-1 F D`, `G' = D^-1 G D^-1`, `Q' = D Q D`, and the scaled solution is `X' = D X D`.
fn symplectic_balance(f: &Mat, g: &Mat, q: &Mat) -> Vec<f64> {
    let mut h = ScaledHamiltonian {
        f,
        g,
        q,
        d: vec![1.0; f.nrows()],
    };
    crate::balance::diagonal_balance(&mut h, 20);
    h.d
}

/// Solves the CARE `0 = A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q` (`s = None` means `S = 0`).
pub fn care(a: &Mat, b: &Mat, q: &Mat, r: &Mat, s: Option<&Mat>) -> Result<RiccatiSolution> {
    let n = a.nrows();
    check_square("A", a, n)?;
    if b.nrows() != n {
        return Err(LtiError::dim("B", format!("{n} rows"), format!("{} rows", b.nrows())));
    }
    check_fin("B", b)?;
    let m = b.ncols();
    check_square("Q", q, n)?;
    check_square("R", r, m)?;
    let q = sym_checked("Q", q)?;
    let r = check_r_pd(r)?;
    if let Some(s) = s {
        if s.nrows() != n || s.ncols() != m {
            return Err(LtiError::dim(
                "S",
                format!("{n}x{m}"),
                format!("{}x{}", s.nrows(), s.ncols()),
            ));
        }
        check_fin("S", s)?;
    }
    // R^-1 B^T (and R^-1 S^T) by LU solves (R is positive definite)
    let rinv_bt = linalg::solve(&r, &linalg::transpose(b))?;
    let g = linalg::symmetrize(&(b * &rinv_bt));
    let quad = Quad::Factor { b, rinv_bt: &rinv_bt };
    let Some(s) = s else {
        // no cross term: F = A, Qs = Q, and the core's residual is that of the original equation
        let core = care_core(a, &g, &q, Some((a, b)), &quad)?;
        let gain = &rinv_bt * &core.x;
        return Ok(core.into_solution(gain));
    };
    let rinv_st = linalg::solve(&r, &linalg::transpose(s))?;
    let f = a - b * &rinv_st;
    let qs = linalg::symmetrize(&(&q - s * &rinv_st));
    let core = care_core(&f, &g, &qs, Some((a, b)), &quad)?;
    let x = core.x;
    let gain = &rinv_bt * &x + &rinv_st;
    // residual in the original form
    let xb_s = &x * b + s;
    let atx = linalg::transpose(a) * &x;
    let quad = &xb_s * &gain;
    let res = linalg::symmetrize(&(&atx + linalg::transpose(&atx) - &quad + &q));
    let abs = fro(&res);
    let denom = fro(&q) + 2.0 * fro(&atx) + fro(&quad);
    Ok(RiccatiSolution {
        closed_loop_poles: core.poles,
        x,
        gain,
        residual: if denom > 0.0 { abs / denom } else { abs },
        residual_abs: abs,
        condition: core.condition,
        refinement_steps: core.steps,
    })
}

/// Solves the CARE in G form `0 = Q + A^T X + X A - X G X` (`G` symmetric positive semidefinite). The gain
/// field holds `G X`; the closed loop is `A - G X`.
pub fn care_g(a: &Mat, g: &Mat, q: &Mat) -> Result<RiccatiSolution> {
    let n = a.nrows();
    check_square("A", a, n)?;
    check_square("G", g, n)?;
    check_square("Q", q, n)?;
    let g = sym_checked("G", g)?;
    let q = sym_checked("Q", q)?;
    let core = care_core(a, &g, &q, None, &Quad::G(&g))?;
    let gain = &g * &core.x;
    Ok(core.into_solution(gain))
}

/// Refinement target: relative residual at which Newton stops.
fn refine_tol(n: usize) -> f64 {
    f64::EPSILON * (n as f64).max(4.0)
}

/// The closed-loop eigenvalues of `acl` and the real Schur factor of `acl^T` (reused by the condition estimate);
/// the factor is `None` (and faer's eigensolver answers) only when the Schur iteration fails.
fn closed_loop_spectrum(acl: &Mat) -> Result<(Vec<C64>, Option<SchurFactor>)> {
    match SchurFactor::new(&linalg::transpose(acl)) {
        Ok(fac) => Ok((eig_of_blocks(&fac.t), Some(fac))),
        Err(_) => Ok((linalg::eigenvalues(acl)?, None)),
    }
}

/// What [`care_core`] finds.
struct CareCore {
    /// The stabilizing solution.
    x: Mat,
    /// Newton steps taken.
    steps: usize,
    /// Eigenvalues of `F - G X`.
    poles: Vec<C64>,
    /// Condition estimate of the balanced equation.
    condition: f64,
    /// `||F^T X + X F - X G X + Q||_F` and its relative size (see [`care_residual`]).
    residual_abs: f64,
    residual: f64,
}

impl CareCore {
    /// The solution with its gain, the residual being that of the core's equation.
    fn into_solution(self, gain: Mat) -> RiccatiSolution {
        RiccatiSolution {
            x: self.x,
            gain,
            closed_loop_poles: self.poles,
            residual: self.residual,
            residual_abs: self.residual_abs,
            condition: self.condition,
            refinement_steps: self.steps,
        }
    }
}

/// The symplectically scaled Hamiltonian's ordered Schur form and what the CARE needs of it.
struct SchurStep {
    /// The scaling `D` (`F_b = D^-1 F D`, `G_b = D^-1 G D^-1`, `Q_b = D Q D`, `X_b = D X D`).
    d: Vec<f64>,
    fb: Mat,
    gb: Mat,
    qb: Mat,
    sch: super::schur::RealSchur,
    /// Eigenvalues in the open left half plane.
    k: usize,
    /// Smallest `|Re lambda|` and its eigenvalue.
    dist: f64,
    closest: C64,
    /// Distance to the axis below which an eigenvalue counts as on it.
    axis_tol: f64,
    u11: Mat,
    u21: Mat,
    qr: SquareQr,
}

fn schur_step(f: &Mat, g: &Mat, q: &Mat, d: Vec<f64>) -> Result<SchurStep> {
    let n = f.nrows();
    let fb = Mat::from_fn(n, n, |i, j| f[(i, j)] * d[j] / d[i]);
    let gb = Mat::from_fn(n, n, |i, j| g[(i, j)] / (d[i] * d[j]));
    let qb = Mat::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]);
    let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => fb[(i, j)],
        (true, false) => -gb[(i, j - n)],
        (false, true) => -qb[(i - n, j)],
        (false, false) => -fb[(j - n, i - n)],
    });
    let hn = fro(&h);
    let (sch, k) = ordered_schur(&h, |l| l.re < 0.0)?;
    let (dist, closest) =
        sch.eigenvalues()
            .iter()
            .map(|l| (l.re.abs(), *l))
            .fold(
                (f64::INFINITY, C64::new(0.0, 0.0)),
                |acc, v| if v.0 < acc.0 { v } else { acc },
            );
    let axis_tol = 1e2 * f64::EPSILON * hn.max(1.0) * (n as f64).sqrt();
    let u11 = linalg::sub(&sch.z, 0, n, 0, n);
    let u21 = linalg::sub(&sch.z, n, 2 * n, 0, n);
    // U11 is a block of an orthogonal matrix (||U11||_2 <= 1); its QR factorization gives X = U21 U11^-1 and the
    // 1-norm condition of R (that of U11 within a factor n), which decides whether the stable invariant subspace
    // is a graph (X exists)
    let qr = SquareQr::new(&u11);
    Ok(SchurStep {
        d,
        fb,
        gb,
        qb,
        sch,
        k,
        dist,
        closest,
        axis_tol,
        u11,
        u21,
        qr,
    })
}

/// The stabilizing solution `X` of `F^T X + X F - X G X + Q = 0`, the Newton steps taken, the eigenvalues of
/// the closed loop `F - G X` (which equals `A - B K` of the original problem, cross term included) and the
/// condition estimate of the equation after the symplectic balancing.
fn care_core(f: &Mat, g: &Mat, q: &Mat, ab: Option<(&Mat, &Mat)>, quad: &Quad) -> Result<CareCore> {
    let n = f.nrows();
    if n == 0 {
        return Ok(CareCore {
            x: Mat::zeros(0, 0),
            steps: 0,
            poles: vec![],
            condition: 1.0,
            residual_abs: 0.0,
            residual: 0.0,
        });
    }
    let mut st = schur_step(f, g, q, symplectic_balance(f, g, q))?;
    if st.k == n && (f64::EPSILON * 10.0..=1e-3).contains(&st.qr.rcond) {
        // U11 is ill conditioned: cond(U11)^2 is about 1 + ||Xb||^2, so rescale to unit diagonal of the balanced
        // solution, `d_i <- d_i / sqrt(Xb_ii)` (powers of two), and solve again; keep the better of the two
        let xb = st.qr.solve_right(&st.u21);
        let dmax = (0..n).map(|i| xb[(i, i)].abs()).fold(0.0, f64::max);
        let d2: Vec<f64> = (0..n)
            .map(|i| {
                let v = xb[(i, i)].abs();
                if v.is_finite() && v > f64::EPSILON * dmax {
                    st.d[i] * (-0.5 * v.log2()).round().exp2()
                } else {
                    st.d[i]
                }
            })
            .collect();
        let mut st2 = schur_step(f, g, q, d2)?;
        if st2.k == n && st2.qr.rcond > st.qr.rcond {
            // the distance of the spectrum to the axis is judged on the balanced Hamiltonian (the rescaled one
            // can have a much larger norm)
            (st2.dist, st2.closest, st2.axis_tol) = (st.dist, st.closest, st.axis_tol);
            st = st2;
        }
    }
    let SchurStep {
        d,
        fb,
        gb,
        qb,
        sch,
        k,
        dist,
        closest,
        axis_tol,
        u11,
        u21,
        qr,
    } = st;
    if k != n || qr.rcond < f64::EPSILON * 10.0 {
        return Err(diagnose_care(f, g, q, ab, dist, closest, k, n));
    }
    // Well-conditioned U11 (the usual case): X from the QR, and the refinement below works in the balanced
    // coordinates, where the closed loop's Schur factor comes from the QR. Otherwise X from an LU solve and the
    // refinement in the original coordinates, each factor computed.
    let well = qr.rcond > 1e-3;
    let xb = if well {
        qr.solve_right(&u21)
    } else {
        linalg::solve_right(&u11, &u21)?
    };
    // undo the balancing: Xb = D X D
    let mut x = Mat::from_fn(n, n, |i, j| xb[(i, j)] / (d[i] * d[j]));
    x = linalg::symmetrize(&x);
    // The closed loop in the refinement coordinates `E` (`D` or `I`), `M = E^-1 Acl E`; for `E = D` it is
    // `U11 T11 U11^-1`, with the spectrum of T11 and the real Schur factor from the QR of U11 (no second QR
    // iteration).
    let e: Vec<f64> = if well { d.clone() } else { vec![1.0; n] };
    let balanced = |acl: &Mat| Mat::from_fn(n, n, |i, j| acl[(i, j)] * e[j] / e[i]);
    let closed_loop = |x: &Mat| balanced(&(f - quad.gx(x)));
    let t11 = Sq::from_mat(&linalg::sub(&sch.t, 0, n, 0, n));
    let mut acl_b = closed_loop(&x);
    // The factor must be a real Schur factorization of the closed loop of the computed X to the backward accuracy
    // of an eigensolver, `||M^T - U T U^T|| <= 1e3 eps ||M||`: that fails when U11 is ill conditioned or the
    // Hamiltonian is defective (eigenvalues on the axis perturbed by sqrt(eps)), and the factor is then computed.
    let be_tol = |m: &Mat| 1e3 * f64::EPSILON * fro(m).max(f64::MIN_POSITIVE);
    let mut fac = well
        .then(|| SchurFactor::from_invariant_subspace(&qr, &t11))
        .filter(|fac| fro(&(linalg::transpose(&acl_b) - fac.reconstruct())) <= be_tol(&acl_b));
    let mut cl = match &fac {
        Some(fac) => eig_of_blocks(&fac.t),
        None => {
            let (cl, computed) = closed_loop_spectrum(&acl_b)?;
            fac = computed;
            cl
        }
    };
    // Kleinman/Newton refinement. Each step solves `Acl^T Dx + Dx Acl = -Res(X)`, in the balanced coordinates
    // `M^T (D Dx D) + (D Dx D) M = -D Res D`, on the real Schur factor of `M^T`, which the condition estimate needs
    // anyway. One step is taken whenever the residual is above a few ulps (it typically gains one to two digits
    // over the Schur solution); further steps while it is above `refine_tol` and still decreasing. While the
    // corrections together move `M` by less than the backward error of an eigensolver (`1e3 eps ||M||`) the factor
    // is kept (chord steps, and the spectrum is that of the refined `X` to the same accuracy); past that it is
    // recomputed.
    let (mut res, mut rel) = care_residual(f, quad, q, &x);
    let mut steps = 0;
    let tol = refine_tol(n);
    let mut drift = 0.0;
    // Far from the solution (relative residual above sqrt(eps), an inaccurate Schur solution of an ill-conditioned
    // problem) Newton need not decrease the residual at every step: up to three steps in a row may increase it,
    // and the best iterate is kept.
    let far = f64::EPSILON.sqrt();
    let mut best: Option<(Mat, Mat, f64)> = None;
    let mut worse_in_row = 0;
    while (rel > tol || steps == 0 && rel > 2.0 * f64::EPSILON) && steps < 30 {
        let Some(factor) = fac.as_ref() else { break };
        let rhs = Mat::from_fn(n, n, |i, j| -res[(i, j)] * e[i] * e[j]);
        let (yb, _) = factor.lyap(&rhs);
        let delta = Mat::from_fn(n, n, |i, j| yb[(i, j)] / (e[i] * e[j]));
        let xn = linalg::symmetrize(&(&x + &delta));
        let (rn, reln) = care_residual(f, quad, q, &xn);
        if !reln.is_finite() {
            break;
        }
        if reln >= rel {
            if rel <= far || worse_in_row >= 3 {
                break;
            }
            worse_in_row += 1;
            if best.as_ref().is_none_or(|b| rel < b.2) {
                best = Some((x.clone(), res.clone(), rel));
            }
        } else {
            worse_in_row = 0;
        }
        steps += 1;
        // stop when the decrease stalls at rounding level
        let stalled = reln > 0.9 * rel && reln < far;
        drift += fro(&balanced(&quad.gx(&delta)));
        x = xn;
        res = rn;
        rel = reln;
        if best.as_ref().is_some_and(|b| rel < b.2) {
            best = None;
        }
        acl_b = closed_loop(&x);
        if drift > be_tol(&acl_b) {
            (cl, fac) = closed_loop_spectrum(&acl_b)?;
            drift = 0.0;
        }
        if stalled {
            break;
        }
    }
    if let Some((bx, bres, brel)) = best.filter(|b| b.2 < rel) {
        (x, res, rel) = (bx, bres, brel);
        acl_b = closed_loop(&x);
        (cl, fac) = closed_loop_spectrum(&acl_b)?;
    }
    // final check: the closed loop must be stable, with no eigenvalue within rounding of the axis (an
    // uncontrollable mode on the axis stays there whatever X)
    let worst = cl.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let cl_tol = 1e2 * f64::EPSILON * fro(&acl_b);
    if worst >= -cl_tol || dist <= axis_tol && worst > -axis_tol {
        return Err(diagnose_care(f, g, q, ab, dist, closest, k, n));
    }
    // condition of the equation in the refinement coordinates (`F_E = E^-1 F E`, `G_E = E^-1 G E^-1`,
    // `Q_E = E Q E`, `X_E = E X E`)
    let condition = if well {
        let xbal = Mat::from_fn(n, n, |i, j| x[(i, j)] * d[i] * d[j]);
        care_condition(fac.as_ref(), &fb, &gb, &qb, &xbal)
    } else {
        care_condition(fac.as_ref(), f, g, q, &x)
    };
    Ok(CareCore {
        x,
        steps,
        poles: cl,
        condition,
        residual_abs: fro(&res),
        residual: rel,
    })
}

/// PBH margin of `lambda` ([`crate::analysis::pbh_margin`]): `[A - lambda I, B]` (`rows = false`) or
/// `[A - lambda I; C]` (`rows`); 0 when the singular values fail (the diagnosis then names the mode).
fn pbh(a: &Mat, bc: &Mat, lambda: C64, rows: bool) -> f64 {
    use crate::analysis::{pbh_margin, PbhSide};
    let side = if rows {
        PbhSide::Observability
    } else {
        PbhSide::Controllability
    };
    pbh_margin(a, bc, lambda, side).unwrap_or(0.0)
}

fn fmt_c(l: C64) -> String {
    if l.im == 0.0 {
        format!("{:.6e}", l.re)
    } else {
        format!("{:.6e}{:+.6e}i", l.re, l.im)
    }
}

#[allow(clippy::too_many_arguments)]
fn diagnose_care(
    f: &Mat,
    g: &Mat,
    q: &Mat,
    ab: Option<(&Mat, &Mat)>,
    dist: f64,
    closest: C64,
    k: usize,
    n: usize,
) -> LtiError {
    let scale = fro(f).max(fro(g)).max(fro(q)).max(1.0);
    let tol = 1e-8 * scale;
    let Ok(ev) = linalg::eigenvalues(f) else {
        return LtiError::NoSolution {
            reason: "eigenvalues of A failed".into(),
        };
    };
    let bmat = match ab {
        Some((_, b)) => b.clone(),
        None => g.clone(),
    };
    // stabilizability: uncontrollable modes with Re >= 0
    for &l in &ev {
        if l.re >= -tol {
            let s = pbh(f, &bmat, l, false);
            if s <= tol {
                return LtiError::NoSolution {
                    reason: format!(
                        "(A, B) is not stabilizable: mode {} is uncontrollable (PBH sigma_min = {s:.3e})",
                        fmt_c(l)
                    ),
                };
            }
        }
    }
    // detectability on the imaginary axis
    for &l in &ev {
        if l.re.abs() <= tol {
            let s = pbh(f, q, l, true);
            if s <= tol {
                return LtiError::NoSolution {
                    reason: format!(
                        "(Q, A) is not detectable: imaginary-axis mode {} is unobservable (PBH sigma_min = {s:.3e})",
                        fmt_c(l)
                    ),
                };
            }
        }
    }
    LtiError::NoSolution {
        reason: format!(
            "the Hamiltonian matrix has eigenvalues on (or numerically at) the imaginary axis: {k} of {} eigenvalues \
             in the open left half plane (need {n}); smallest distance |Re lambda| = {dist:.3e} at lambda = {}",
            2 * n,
            fmt_c(closest)
        ),
    }
}

/// Estimates `1 / ||Omega^-1||_F` for `Omega(Y) = Acl^T Y + Y Acl` (`Acl^T Y Acl - Y` when `discrete`) by two
/// steps of power iteration of `Omega^-1` on symmetric matrices. The iteration runs in the Schur basis of the
/// factor, where the operator is quasi-triangular and has the same norm.
fn sep_estimate(fac: &SchurFactor, n: usize, discrete: bool) -> f64 {
    let mut y: Vec<f64> = (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            1.0 / (i + j + 1) as f64 + if i == j { 1.0 } else { 0.0 }
        })
        .collect();
    let norm = |y: &[f64]| y.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut nrm = norm(&y);
    y.iter_mut().for_each(|v| *v /= nrm);
    let mut est = 0.0f64;
    for _ in 0..2 {
        fac.solve_schur_basis(&mut y, discrete);
        for j in 0..n {
            for i in 0..j {
                let s = 0.5 * (y[j * n + i] + y[i * n + j]);
                y[j * n + i] = s;
                y[i * n + j] = s;
            }
        }
        nrm = norm(&y);
        if !nrm.is_finite() || nrm == 0.0 {
            return 0.0;
        }
        est = est.max(nrm);
        y.iter_mut().for_each(|v| *v /= nrm);
    }
    1.0 / est
}

/// Condition estimate of the CARE from the Schur factor of `Acl^T` (`None`: the factor could not be computed).
fn care_condition(acl_t: Option<&SchurFactor>, f: &Mat, g: &Mat, q: &Mat, x: &Mat) -> f64 {
    let n = f.nrows();
    if n == 0 {
        return 1.0;
    }
    let Some(fac) = acl_t else {
        return f64::INFINITY;
    };
    let sep = sep_estimate(fac, n, false);
    let xn = fro(x).max(f64::MIN_POSITIVE);
    (fro(q) + 2.0 * fro(f) * xn + fro(g) * xn * xn) / (xn * sep)
}

/// Solves the DARE `0 = A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q` (`s = None`: `S = 0`).
/// `R` may be singular as long as `R + B^T X B` is not.
pub fn dare(a: &Mat, b: &Mat, q: &Mat, r: &Mat, s: Option<&Mat>) -> Result<RiccatiSolution> {
    let n = a.nrows();
    check_square("A", a, n)?;
    if b.nrows() != n {
        return Err(LtiError::dim("B", format!("{n} rows"), format!("{} rows", b.nrows())));
    }
    check_fin("B", b)?;
    let m = b.ncols();
    check_square("Q", q, n)?;
    check_square("R", r, m)?;
    let q = sym_checked("Q", q)?;
    let r = sym_checked("R", r)?;
    let rev = linalg::sym_eigenvalues(&r)?;
    if let Some(&min) = rev.first() {
        let max = rev.last().copied().unwrap_or(0.0).abs().max(fro(b).powi(2)).max(1.0);
        if min < -1e3 * f64::EPSILON * max {
            return Err(LtiError::invalid(
                "R",
                format!("must be positive semidefinite: smallest eigenvalue {min:.6e}"),
            ));
        }
    }
    let s = match s {
        Some(s) => {
            if s.nrows() != n || s.ncols() != m {
                return Err(LtiError::dim(
                    "S",
                    format!("{n}x{m}"),
                    format!("{}x{}", s.nrows(), s.ncols()),
                ));
            }
            check_fin("S", s)?;
            s.clone()
        }
        None => Mat::zeros(n, m),
    };
    if n == 0 {
        return Ok(RiccatiSolution {
            x: Mat::zeros(0, 0),
            gain: Mat::zeros(m, 0),
            closed_loop_poles: vec![],
            residual: 0.0,
            residual_abs: 0.0,
            condition: 1.0,
            refinement_steps: 0,
        });
    }
    let x0 = dare_pencil(a, b, &q, &r, &s)?;
    let (x, steps) = dare_refine(a, b, &q, &r, &s, x0)?;
    let (res, rel, gain) = dare_residual(a, b, &q, &r, &s, &x)?;
    let acl = a - b * &gain;
    let (cl, acl_factor) = closed_loop_spectrum(&acl)?;
    let worst = cl.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if worst >= 1.0 {
        return Err(diagnose_dare(
            a,
            b,
            &q,
            f64::NAN,
            C64::new(f64::NAN, 0.0),
            n,
            n,
            Some(worst),
        ));
    }
    let condition = dare_condition(acl_factor.as_ref(), a, b, &q, &r, &x);
    Ok(RiccatiSolution {
        x,
        gain,
        closed_loop_poles: cl,
        residual: rel,
        residual_abs: fro(&res),
        condition,
        refinement_steps: steps,
    })
}

/// Residual, relative residual and gain of the DARE at `x`.
fn dare_residual(a: &Mat, b: &Mat, q: &Mat, r: &Mat, s: &Mat, x: &Mat) -> Result<(Mat, f64, Mat)> {
    let xb = x * b;
    let w = linalg::symmetrize(&(r + linalg::transpose(b) * &xb));
    let atxb_s = linalg::transpose(a) * &xb + s;
    let gain = linalg::solve(&w, &linalg::transpose(&atxb_s)).map_err(|_| LtiError::NoSolution {
        reason: "R + B^T X B is singular at the computed X".into(),
    })?;
    let atxa = linalg::transpose(a) * x * a;
    let quad = &atxb_s * &gain;
    let res = linalg::symmetrize(&(&atxa - x - &quad + q));
    let abs = fro(&res);
    let denom = fro(q) + fro(&atxa) + fro(x) + fro(&quad);
    Ok((res, if denom > 0.0 { abs / denom } else { abs }, gain))
}

fn dare_pencil(a: &Mat, b: &Mat, q: &Mat, r: &Mat, s: &Mat) -> Result<Mat> {
    let n = a.nrows();
    let m = b.ncols();
    let nn = 2 * n + m;
    // extended pencil  Hx - lambda Jx
    let mut hx = Mat::zeros(nn, nn);
    let mut jx = Mat::zeros(nn, nn);
    for i in 0..n {
        for j in 0..n {
            hx[(i, j)] = a[(i, j)];
            hx[(n + i, j)] = -q[(i, j)];
            jx[(n + i, n + j)] = a[(j, i)];
        }
        hx[(n + i, n + i)] = 1.0;
        jx[(i, i)] = 1.0;
        for k in 0..m {
            hx[(i, 2 * n + k)] = b[(i, k)];
            hx[(n + i, 2 * n + k)] = -s[(i, k)];
            hx[(2 * n + k, i)] = s[(i, k)];
            jx[(2 * n + k, n + i)] = -b[(i, k)];
        }
    }
    for k in 0..m {
        for l in 0..m {
            hx[(2 * n + k, 2 * n + l)] = r[(k, l)];
        }
    }
    // orthogonal complement of the last m columns
    let last = linalg::sub(&hx, 0, nn, 2 * n, nn);
    let (u, sv, _) = linalg::svd_full(&last)?;
    let smax = sv.first().copied().unwrap_or(0.0);
    if m > 0 && sv.last().copied().unwrap_or(0.0) <= smax * f64::EPSILON * nn as f64 {
        return Err(LtiError::invalid(
            "B, S, R",
            "[B; -S; R] must have full column rank (the DARE pencil is singular)",
        ));
    }
    let nperp = linalg::sub(&u, 0, nn, m, nn);
    let ntr = linalg::transpose(&nperp);
    let mm = &ntr * linalg::sub(&hx, 0, nn, 0, 2 * n);
    let ll = &ntr * linalg::sub(&jx, 0, nn, 0, 2 * n);
    let plus = &mm + &ll;
    let minus = &mm - &ll;
    let rp = linalg::rcond(&plus)?;
    let rm = linalg::rcond(&minus)?;
    // mu = (lambda - 1)/(lambda + 1): Hc = (M + L)^-1 (M - L); or mu' = (lambda + 1)/(lambda - 1): (M - L)^-1 (M + L)
    let (hc, forward) = if rp >= rm {
        (linalg::solve(&plus, &minus), true)
    } else {
        (linalg::solve(&minus, &plus), false)
    };
    let hc = hc.map_err(|_| LtiError::NoSolution {
        reason: format!(
            "the symplectic pencil has eigenvalues at both -1 and +1 (reciprocal conditions {rp:.3e}, {rm:.3e})"
        ),
    })?;
    let (sch, k) = ordered_schur(&hc, |l| l.re < 0.0)?;
    let ev = sch.eigenvalues();
    // distance of lambda from the unit circle
    let to_lambda = |mu: C64| -> C64 {
        let one = C64::new(1.0, 0.0);
        if forward {
            (one + mu) / (one - mu)
        } else {
            (mu + one) / (mu - one)
        }
    };
    let (dist, closest) = ev
        .iter()
        .map(|&mu| {
            let l = to_lambda(mu);
            ((l.norm() - 1.0).abs(), l)
        })
        .fold((f64::INFINITY, C64::new(0.0, 0.0)), |acc, v| {
            if v.0 < acc.0 || acc.0.is_nan() {
                v
            } else {
                acc
            }
        });
    if k != n {
        return Err(diagnose_dare(a, b, q, dist, closest, k, n, None));
    }
    let u11 = linalg::sub(&sch.z, 0, n, 0, n);
    let u21 = linalg::sub(&sch.z, n, 2 * n, 0, n);
    let rc = linalg::rcond(&u11)?;
    if rc < f64::EPSILON * 10.0 {
        return Err(diagnose_dare(a, b, q, dist, closest, k, n, None));
    }
    let x = linalg::solve_right(&u11, &u21)?;
    Ok(linalg::symmetrize(&x))
}

fn dare_refine(a: &Mat, b: &Mat, q: &Mat, r: &Mat, s: &Mat, x0: Mat) -> Result<(Mat, usize)> {
    let n = a.nrows();
    let mut x = x0;
    let (mut res, mut rel, mut gain) = dare_residual(a, b, q, r, s, &x)?;
    let tol = refine_tol(n);
    let mut steps = 0;
    while rel > tol && steps < 30 {
        let acl = a - b * &gain;
        let fac = SchurFactor::new(&linalg::transpose(&acl))?;
        let (delta, _) = fac.stein(&linalg::scale(&res, -1.0));
        let xn = linalg::symmetrize(&(&x + &delta));
        let Ok((rn, reln, gn)) = dare_residual(a, b, q, r, s, &xn) else {
            break;
        };
        if reln >= rel || reln.is_nan() {
            break;
        }
        steps += 1;
        let stalled = reln > 0.9 * rel;
        x = xn;
        res = rn;
        rel = reln;
        gain = gn;
        if stalled {
            break;
        }
    }
    let _ = res;
    Ok((x, steps))
}

/// Condition estimate of the DARE from the Schur factor of `Acl^T` (`None`: the factor could not be computed).
fn dare_condition(acl_t: Option<&SchurFactor>, a: &Mat, b: &Mat, q: &Mat, r: &Mat, x: &Mat) -> f64 {
    let n = a.nrows();
    let Some(fac) = acl_t else {
        return f64::INFINITY;
    };
    let sep = sep_estimate(fac, n, true);
    let xn = fro(x).max(f64::MIN_POSITIVE);
    // G = B (R + B^T X B)^-1 B^T as the quadratic coefficient
    let w = r + linalg::transpose(b) * x * b;
    let g = linalg::solve(&w, &linalg::transpose(b))
        .map(|v| b * v)
        .unwrap_or_else(|_| Mat::zeros(n, n));
    let an = fro(a);
    (fro(q) + an * an * xn + fro(&g) * an * an * xn * xn) / (xn * sep)
}

#[allow(clippy::too_many_arguments)]
fn diagnose_dare(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    dist: f64,
    closest: C64,
    k: usize,
    n: usize,
    unstable: Option<f64>,
) -> LtiError {
    let scale = fro(a).max(fro(b)).max(fro(q)).max(1.0);
    let tol = 1e-8 * scale;
    let Ok(ev) = linalg::eigenvalues(a) else {
        return LtiError::NoSolution {
            reason: "eigenvalues of A failed".into(),
        };
    };
    for &l in &ev {
        if l.norm() >= 1.0 - tol {
            let s = pbh(a, b, l, false);
            if s <= tol {
                return LtiError::NoSolution {
                    reason: format!(
                        "(A, B) is not stabilizable: mode {} (|lambda| = {:.6}) is uncontrollable (PBH sigma_min = {s:.3e})",
                        fmt_c(l),
                        l.norm()
                    ),
                };
            }
        }
    }
    for &l in &ev {
        if (l.norm() - 1.0).abs() <= tol {
            let s = pbh(a, q, l, true);
            if s <= tol {
                return LtiError::NoSolution {
                    reason: format!(
                        "(Q, A) is not detectable: unit-circle mode {} is unobservable (PBH sigma_min = {s:.3e})",
                        fmt_c(l)
                    ),
                };
            }
        }
    }
    if let Some(w) = unstable {
        return LtiError::NoSolution {
            reason: format!("the computed closed loop is not stable (largest |pole| = {w:.6}): the symplectic pencil has eigenvalues on or near the unit circle"),
        };
    }
    LtiError::NoSolution {
        reason: format!(
            "the symplectic pencil has eigenvalues on (or numerically at) the unit circle: {k} of {} finite-or-infinite \
             eigenvalues inside (need {n}); smallest distance ||lambda| - 1| = {dist:.3e} at lambda = {}",
            2 * n,
            fmt_c(closest)
        ),
    }
}

/// Real Schur form used by the closed-form checks in tests (re-exported for convenience).
pub fn schur(a: &Mat) -> Result<super::schur::RealSchur> {
    real_schur(a)
}
