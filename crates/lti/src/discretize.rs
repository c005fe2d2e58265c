//! Matrix exponential and discretization.
//!
//! [`expm`] is the scaling-and-squaring algorithm with diagonal Pade approximants of degree 3, 5, 7, 9 or 13 of
//! Higham, "The scaling and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl.
//! 26(4), 2005 (MATLAB's `expm`, scipy's `expm`): the degree and the number of squarings `s` are chosen from
//! `||A||_1` against the thresholds `theta_m` so that the backward error is below the unit roundoff. A matrix
//! whose 1-norm at least halves under Parlett-Reinsch balancing by powers of two is exponentiated balanced,
//! `e^A = D e^{D^-1 A D} D^-1` (exact scaling).
//!
//! [`c2d_zoh`] discretizes with a zero-order hold by the block exponential
//! `expm([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]]` (Van Loan, "Computing integrals involving the matrix
//! exponential", IEEE TAC 23(3), 1978).
//!
//! [`c2d`] offers every method of MATLAB's `c2d` / scipy's `cont2discrete` / python-control's `sample_system`:
//!
//! - **zoh** (input held over each sample): `Ad = e^{A T}`, `Bd = (int_0^T e^{A s} ds) B`, `Cd = C`, `Dd = D`.
//! - **foh** (triangle hold, input linear between samples; Franklin, Powell and Workman, *Digital Control of
//!   Dynamic Systems*, 3rd ed., sec. 6.3.2): with `expm([[A T, B T, 0], [0, 0, I], [0, 0, 0]]) =
//!   [[Phi, G1, G2], [0, I, I], [0, 0, I]]`, `Ad = Phi`, `Bd = G1 + Phi G2 - G2`, `Cd = C`, `Dd = D + C G2`
//!   (the same state coordinates as scipy's `cont2discrete(.., 'foh')`).
//! - **tustin** (bilinear, `s = (2/T) (z - 1)/(z + 1)`), in scipy's form `Ad = (I - A T/2)^{-1} (I + A T/2)`,
//!   `Bd = (I - A T/2)^{-1} B T`, `Cd = C (I - A T/2)^{-1}`, `Dd = D + C Bd / 2`; with a prewarp frequency `w` the
//!   sample time in these formulas is replaced by `T' = 2 tan(w T/2) / w`, so that the frequency response at `w`
//!   is matched exactly (as `sample_system(.., prewarp_frequency=w)` and MATLAB's `'PrewarpFrequency'`).
//! - **impulse** (impulse invariance): `Ad = e^{A T}`, `Bd = T e^{A T} B`, `Cd = C`, `Dd = T C B`, so that the
//!   discrete impulse response is `T` times the sampled continuous one (scipy's `'impulse'`); defined only for
//!   `D = 0`.
//!
//! [`d2c`] inverts the zoh: it takes the principal matrix logarithm of `[[Ad, Bd], [0, I]]`, which equals
//! `[[A, B], [0, 0]] T`. [`logm`] computes it by inverse scaling and squaring (Kenney and Laub 1989; Cheng,
//! Higham, Kenney and Laub, "Approximating the logarithm of a matrix to specified accuracy", SIAM J. Matrix Anal.
//! Appl. 22(4), 2001): repeated square roots by the scaled product Denman-Beavers iteration until
//! `||X - I||_1 <= 0.25`, then the `[8/8]` Pade approximant of `log(I + Y)` evaluated in partial fractions with
//! 8-point Gauss-Legendre nodes, `log(I + Y) ~ sum_j w_j Y (I + x_j Y)^{-1}`, and finally `log A = 2^k log X`.
//! A real logarithm exists only if no eigenvalue lies on the closed negative real axis; [`logm`] checks that.

use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::{Ss, Tf};

const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

fn pade_coeffs(m: usize) -> &'static [f64] {
    match m {
        3 => &[120.0, 60.0, 12.0, 1.0],
        5 => &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
        7 => &[17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0],
        9 => &[
            17643225600.0,
            8821612800.0,
            2075673600.0,
            302702400.0,
            30270240.0,
            2162160.0,
            110880.0,
            3960.0,
            90.0,
            1.0,
        ],
        _ => &B13,
    }
}

/// Matrix exponential `e^A` (Higham 2005 scaling and squaring).
pub fn expm(a: &Mat) -> Result<Mat> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::dim(
            "expm",
            "a square matrix",
            format!("{}x{}", a.nrows(), a.ncols()),
        ));
    }
    if !linalg::all_finite(a) {
        return Err(LtiError::NonFinite {
            what: "matrix passed to expm".into(),
            value: f64::NAN,
        });
    }
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    if linalg::norm1(a) == 0.0 {
        return Ok(linalg::eye(n));
    }
    // Balancing by powers of two (exact): e^A = D e^{D^-1 A D} D^-1. It shrinks ||A||_1 for badly scaled
    // matrices (the actuator's entries span 1e-5..1e7), so fewer squarings and a smaller backward error.
    let mut bal = a.clone();
    let d = crate::poly::balance_in_place(&mut bal);
    if linalg::norm1(&bal) < 0.5 * linalg::norm1(a) {
        let e = expm_unbalanced(&bal)?;
        return Ok(Mat::from_fn(n, n, |i, j| e[(i, j)] * d[i] / d[j]));
    }
    expm_unbalanced(a)
}

fn expm_unbalanced(a: &Mat) -> Result<Mat> {
    let n = a.nrows();
    let norm = linalg::norm1(a);
    let eye = linalg::eye(n);
    if norm == 0.0 {
        return Ok(eye);
    }
    let thetas = [
        (3usize, 1.495_585_217_958_292e-2),
        (5, 2.539_398_330_063_23e-1),
        (7, 9.504_178_996_162_932e-1),
        (9, 2.097_847_961_257_068),
    ];
    for (m, th) in thetas {
        if norm <= th {
            return pade_odd(a, m, &eye);
        }
    }
    let theta13 = 5.371_920_351_148_152;
    let s = ((norm / theta13).log2().ceil()).max(0.0) as i32;
    let a_s = linalg::scale(a, 2f64.powi(-s));
    let mut r = pade13(&a_s, &eye)?;
    for _ in 0..s {
        r = &r * &r;
    }
    Ok(r)
}

fn pade_odd(a: &Mat, m: usize, eye: &Mat) -> Result<Mat> {
    let b = pade_coeffs(m);
    let a2 = a * a;
    let mut u = linalg::scale(eye, b[1]);
    let mut v = linalg::scale(eye, b[0]);
    let mut pow = eye.clone();
    for k in 1..=(m / 2) {
        pow = &pow * &a2;
        u = &u + &linalg::scale(&pow, b[2 * k + 1]);
        v = &v + &linalg::scale(&pow, b[2 * k]);
    }
    let u = a * &u;
    linalg::solve(&(&v - &u), &(&v + &u))
}

fn pade13(a: &Mat, eye: &Mat) -> Result<Mat> {
    let b = &B13;
    let a2 = a * a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let s = linalg::scale;
    let u_inner = &(&s(&a6, b[13]) + &s(&a4, b[11])) + &s(&a2, b[9]);
    let u = a * &(&(&(&a6 * &u_inner) + &s(&a6, b[7])) + &(&(&s(&a4, b[5]) + &s(&a2, b[3])) + &s(eye, b[1])));
    let v_inner = &(&s(&a6, b[12]) + &s(&a4, b[10])) + &s(&a2, b[8]);
    let v = &(&(&a6 * &v_inner) + &s(&a6, b[6])) + &(&(&s(&a4, b[4]) + &s(&a2, b[2])) + &s(eye, b[0]));
    linalg::solve(&(&v - &u), &(&v + &u))
}

/// Zero-order-hold discretization matrices `(Ad, Bd)` of `(A, B)` over `ts` seconds.
pub fn zoh_matrices(a: &Mat, b: &Mat, ts: f64) -> Result<(Mat, Mat)> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(LtiError::invalid(
            "ts",
            format!("sample time must be positive and finite, got {ts}"),
        ));
    }
    let n = a.nrows();
    let m = b.ncols();
    let mut big = Mat::zeros(n + m, n + m);
    for i in 0..n {
        for j in 0..n {
            big[(i, j)] = a[(i, j)] * ts;
        }
        for j in 0..m {
            big[(i, n + j)] = b[(i, j)] * ts;
        }
    }
    let e = expm(&big)?;
    Ok((linalg::sub(&e, 0, n, 0, n), linalg::sub(&e, 0, n, n, n + m)))
}

/// Zero-order-hold discretization of a continuous model (MATLAB `c2d(sys, Ts, 'zoh')`).
pub fn c2d_zoh(sys: &Ss, ts: f64) -> Result<Ss> {
    if !sys.domain().is_continuous() {
        return Err(LtiError::invalid("c2d", "model is already discrete"));
    }
    let (ad, bd) = zoh_matrices(sys.a(), sys.b(), ts)?;
    Ss::with_domain(ad, bd, sys.c().clone(), sys.d().clone(), Domain::discrete(ts)?)
}

/// Discretization method of [`c2d`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum C2dMethod {
    /// Zero-order hold: input constant over each sample.
    Zoh,
    /// First-order (triangle) hold: input linear between samples.
    Foh,
    /// Bilinear (Tustin) transform, optionally prewarped to match the response at `prewarp` rad/s.
    Tustin {
        /// Frequency (rad/s) at which the discrete response equals the continuous one; `None` for plain Tustin.
        prewarp: Option<f64>,
    },
    /// Impulse invariance (`D` must be zero).
    Impulse,
}

impl C2dMethod {
    /// Parses `zoh`, `foh`, `tustin` (also `bilinear`) or `impulse`; Tustin without prewarp.
    pub fn parse(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "zoh" => Ok(C2dMethod::Zoh),
            "foh" | "triangle" => Ok(C2dMethod::Foh),
            "tustin" | "bilinear" => Ok(C2dMethod::Tustin { prewarp: None }),
            "impulse" => Ok(C2dMethod::Impulse),
            other => Err(LtiError::invalid(
                "method",
                format!("unknown discretization method {other:?} (zoh, foh, tustin, impulse)"),
            )),
        }
    }
}

fn check_ts(ts: f64) -> Result<()> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(LtiError::invalid(
            "ts",
            format!("sample time must be positive and finite, got {ts}"),
        ));
    }
    Ok(())
}

/// First-order-hold matrices `(Phi, G1, G2)` of `(A, B)` over `ts`: `Phi = e^{A T}`,
/// `G1 = int_0^T e^{A s} ds B`, `G2 = (1/T) int_0^T int_0^s e^{A r} dr ds B`, from one block exponential
/// `expm([[A T, B T, 0], [0, 0, I], [0, 0, 0]])`.
///
/// A state recurrence with input linear between samples is `x[k+1] = Phi x[k] + G1 u[k] + G2 (u[k+1] - u[k])`.
pub fn foh_matrices(a: &Mat, b: &Mat, ts: f64) -> Result<(Mat, Mat, Mat)> {
    check_ts(ts)?;
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n {
        return Err(LtiError::dim(
            "foh_matrices",
            format!("A {n}x{n}, B {n}xm"),
            format!("A {}x{}, B {}x{}", a.nrows(), a.ncols(), b.nrows(), b.ncols()),
        ));
    }
    let mut big = Mat::zeros(n + 2 * m, n + 2 * m);
    for i in 0..n {
        for j in 0..n {
            big[(i, j)] = a[(i, j)] * ts;
        }
        for j in 0..m {
            big[(i, n + j)] = b[(i, j)] * ts;
        }
    }
    for j in 0..m {
        big[(n + j, n + m + j)] = 1.0;
    }
    let e = expm(&big)?;
    Ok((
        linalg::sub(&e, 0, n, 0, n),
        linalg::sub(&e, 0, n, n, n + m),
        linalg::sub(&e, 0, n, n + m, n + 2 * m),
    ))
}

/// Discretizes a continuous model with sample time `ts` by the given method (see the module docs for the
/// formulas; MATLAB `c2d`, scipy `cont2discrete`, python-control `sample_system`).
///
/// Errors: a discrete model, a non-positive `ts`, a non-positive prewarp frequency or one at or above the Nyquist
/// frequency `pi/ts`, `D != 0` for the impulse method, or `I - A T/2` singular for Tustin.
pub fn c2d(sys: &Ss, ts: f64, method: C2dMethod) -> Result<Ss> {
    if !sys.domain().is_continuous() {
        return Err(LtiError::invalid("c2d", "model is already discrete"));
    }
    check_ts(ts)?;
    let dom = Domain::discrete(ts)?;
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let n = sys.n_states();
    match method {
        C2dMethod::Zoh => c2d_zoh(sys, ts),
        C2dMethod::Foh => {
            let (phi, g1, g2) = foh_matrices(a, b, ts)?;
            let bd = &(&g1 - &g2) + &(&phi * &g2);
            let dd = d + &(c * &g2);
            Ss::with_domain(phi, bd, c.clone(), dd, dom)
        }
        C2dMethod::Tustin { prewarp } => {
            let t = match prewarp {
                None => ts,
                Some(w) => {
                    if !(w.is_finite() && w > 0.0 && w * ts < std::f64::consts::PI) {
                        return Err(LtiError::invalid(
                            "prewarp",
                            format!(
                                "prewarp frequency must be in (0, pi/ts) = (0, {:.6e}) rad/s, got {w}",
                                std::f64::consts::PI / ts
                            ),
                        ));
                    }
                    2.0 * (w * ts / 2.0).tan() / w
                }
            };
            let eye = linalg::eye(n);
            let ima = &eye - &linalg::scale(a, t / 2.0);
            let ipa = &eye + &linalg::scale(a, t / 2.0);
            let rc = if n > 0 { linalg::rcond(&ima)? } else { 1.0 };
            if rc < 1e3 * f64::EPSILON {
                return Err(LtiError::Singular {
                    what: "I - A T/2 in the Tustin transform (A has an eigenvalue at 2/T)".into(),
                    rcond: rc,
                });
            }
            let ad = linalg::solve(&ima, &ipa)?;
            let bd = linalg::solve(&ima, &linalg::scale(b, t))?;
            let cd = linalg::solve_right(&ima, c)?;
            let dd = d + &linalg::scale(&(c * &bd), 0.5);
            Ss::with_domain(ad, bd, cd, dd, dom)
        }
        C2dMethod::Impulse => {
            if linalg::norm_max(d) != 0.0 {
                return Err(LtiError::Unsupported(format!(
                    "impulse-invariant discretization needs D = 0 (max |D| = {:.3e})",
                    linalg::norm_max(d)
                )));
            }
            let ad = expm(&linalg::scale(a, ts))?;
            let bd = linalg::scale(&(&ad * b), ts);
            let dd = linalg::scale(&(c * b), ts);
            Ss::with_domain(ad, bd, c.clone(), dd, dom)
        }
    }
}

/// [`c2d`] of a transfer function, through its controllable canonical realization and back.
pub fn c2d_tf(tf: &Tf, ts: f64, method: C2dMethod) -> Result<Tf> {
    let ss = crate::convert::tf2ss(tf)?;
    crate::convert::ss2tf(&c2d(&ss, ts, method)?)
}

/// Inverse of the zero-order hold: the continuous model whose zoh discretization is `sys` (MATLAB
/// `d2c(sys, 'zoh')`), from the principal logarithm of `[[Ad, Bd], [0, I]]`:
/// `A = L11 / T`, `B = L12 / T`, `C = Cd`, `D = Dd`.
///
/// Errors when `Ad` has an eigenvalue on the closed negative real axis (no real logarithm: the discrete model
/// is not the zoh image of any real continuous model), naming the eigenvalue.
pub fn d2c(sys: &Ss) -> Result<Ss> {
    let ts = sys
        .ts()
        .ok_or_else(|| LtiError::invalid("d2c", "model is already continuous"))?;
    let n = sys.n_states();
    let m = sys.n_inputs();
    for ev in linalg::eigenvalues(sys.a())? {
        if ev.re <= 0.0 && ev.im.abs() <= 1e-12 * ev.norm().max(1e-300) {
            return Err(LtiError::invalid(
                "ad",
                format!(
                    "eigenvalue {:.6e}{:+.6e}j lies on the closed negative real axis: no real continuous model \
                     has this zoh discretization",
                    ev.re, ev.im
                ),
            ));
        }
    }
    let mut big = linalg::eye(n + m);
    for i in 0..n {
        for j in 0..n {
            big[(i, j)] = sys.a()[(i, j)];
        }
        for j in 0..m {
            big[(i, n + j)] = sys.b()[(i, j)];
        }
    }
    let l = logm(&big)?;
    let a = linalg::scale(&linalg::sub(&l, 0, n, 0, n), 1.0 / ts);
    let b = linalg::scale(&linalg::sub(&l, 0, n, n, n + m), 1.0 / ts);
    Ss::new(a, b, sys.c().clone(), sys.d().clone())
}

/// [`d2c`] of a discrete transfer function, through state space.
pub fn d2c_tf(tf: &Tf) -> Result<Tf> {
    let ss = crate::convert::tf2ss(tf)?;
    crate::convert::ss2tf(&d2c(&ss)?)
}

/// Gauss-Legendre nodes (on [0, 1]) and weights for the [8/8] Pade approximant of `log(1 + x)`.
#[allow(clippy::excessive_precision)]
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// Principal matrix logarithm of a real matrix with no eigenvalue on the closed negative real axis, by inverse
/// scaling and squaring (see the module docs). Errors name the offending eigenvalue, or report the residual
/// when the square-root iteration does not converge.
pub fn logm(a: &Mat) -> Result<Mat> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::dim(
            "logm",
            "a square matrix",
            format!("{}x{}", a.nrows(), a.ncols()),
        ));
    }
    if !linalg::all_finite(a) {
        return Err(LtiError::NonFinite {
            what: "matrix passed to logm".into(),
            value: f64::NAN,
        });
    }
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    for ev in linalg::eigenvalues(a)? {
        if ev.re <= 0.0 && ev.im.abs() <= 1e-14 * ev.norm().max(1e-300) {
            return Err(LtiError::invalid(
                "logm",
                format!(
                    "eigenvalue {:.6e}{:+.6e}j on the closed negative real axis: no real principal logarithm",
                    ev.re, ev.im
                ),
            ));
        }
    }
    let eye = linalg::eye(n);
    let mut x = a.clone();
    let mut k = 0u32;
    while linalg::norm1(&(&x - &eye)) > 0.25 {
        x = sqrtm_db(&x)?;
        k += 1;
        if k > 64 {
            return Err(LtiError::NotConverged {
                method: "logm (repeated square roots)".into(),
                iterations: k as usize,
                residual: linalg::norm1(&(&x - &eye)),
            });
        }
    }
    // Two extra roots push ||Y|| far inside the Pade region at little cost in accuracy.
    for _ in 0..2 {
        x = sqrtm_db(&x)?;
        k += 1;
    }
    let y = &x - &eye;
    let mut r = Mat::zeros(n, n);
    for &(xi, wi) in &GL8 {
        for node in [0.5 * (1.0 - xi), 0.5 * (1.0 + xi)] {
            let w = 0.5 * wi;
            let m = &eye + &linalg::scale(&y, node);
            let s = linalg::solve(&m, &y)?;
            r = &r + &linalg::scale(&s, w);
        }
    }
    Ok(linalg::scale(&r, 2f64.powi(k as i32)))
}

/// Principal square root by the scaled product Denman-Beavers iteration (Cheng et al. 2001, eq. (3.3)):
/// `M_0 = X_0 = A`, `X_{k+1} = mu X_k (I + mu^-2 M_k^-1) / 2`, `M_{k+1} = (I + (mu^2 M_k + mu^-2 M_k^-1)/2) / 2`,
/// with determinant scaling `mu = |det M_k|^{-1/(2n)}` while `M_k` is far from `I`.
fn sqrtm_db(a: &Mat) -> Result<Mat> {
    let n = a.nrows();
    let eye = linalg::eye(n);
    let mut m = a.clone();
    let mut x = a.clone();
    let mut res = f64::INFINITY;
    for it in 0..100 {
        let minv = linalg::inverse(&m)?;
        let mu = if res > 1e-2 {
            let det = linalg::det(&m)?.abs();
            let mu = det.powf(-1.0 / (2.0 * n as f64));
            if mu.is_finite() && mu > 0.0 {
                mu
            } else {
                1.0
            }
        } else {
            1.0
        };
        let mu2 = mu * mu;
        x = linalg::scale(&(&x * &(&eye + &linalg::scale(&minv, 1.0 / mu2))), 0.5 * mu);
        m = linalg::scale(
            &(&eye + &linalg::scale(&(&linalg::scale(&m, mu2) + &linalg::scale(&minv, 1.0 / mu2)), 0.5)),
            0.5,
        );
        res = linalg::norm1(&(&m - &eye));
        if res <= (n as f64) * 4.0 * f64::EPSILON || (res < 1e-10 && it > 40) {
            return Ok(x);
        }
        if res < 1e-13 {
            // One more step is enough once quadratic convergence has set in.
            let minv = linalg::inverse(&m)?;
            x = linalg::scale(&(&x * &(&eye + &minv)), 0.5);
            return Ok(x);
        }
    }
    Err(LtiError::NotConverged {
        method: "matrix square root (Denman-Beavers)".into(),
        iterations: 100,
        residual: res,
    })
}
