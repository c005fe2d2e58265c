//! Matrix exponential and discretization.
//!
//! [`expm`] is the scaling-and-squaring algorithm with diagonal Pade approximants of degree 3, 5, 7, 9 or 13 of
//! Higham, "The scaling and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl.
//! 26(4), 2005 (MATLAB's `expm`, scipy's `expm`): the degree and the number of squarings `s` are chosen from
//! `||A||_1` against the thresholds `theta_m` so that the backward error is below the unit roundoff.
//!
//! [`c2d_zoh`] discretizes with a zero-order hold by the block exponential
//! `expm([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]]` (Van Loan, 1978).

use crate::domain::Domain;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::Ss;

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
