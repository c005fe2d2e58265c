//! Real Schur form with eigenvalue reordering.
//!
//! faer 0.24 computes eigenvalues through a real Schur form but does not expose it, nor any reordering, so this
//! module implements the classical algorithms on a plain column-major buffer:
//!
//! - Householder reduction to upper Hessenberg form (Golub & Van Loan, Alg. 7.4.2), accumulating `Z`;
//! - the Francis implicit double-shift QR iteration with the deflation criterion of Ahues & Tisseur and the
//!   exceptional shifts of LAPACK's `dlahqr`;
//! - standardization of 2x2 blocks (`dlanv2`: real eigenvalue pairs are split into 1x1 blocks, complex pairs get
//!   equal diagonals);
//! - reordering by swaps of adjacent 1x1/2x2 blocks (Bai & Demmel 1993, as LAPACK `dlaexc`/`dtrexc`/`dtrsen`):
//!   the swap solves a small Sylvester equation, applies the orthogonal factor of `[-X; I]` and is rejected when
//!   the swapped block would not be decoupled to working precision.
//!
//! The result satisfies `A = Z T Z^T` with `Z` orthogonal and `T` upper quasi-triangular with exact zeros below
//! the 2x2 blocks.

// Dense numerical kernels index several arrays with the same loop variable.
#![allow(clippy::needless_range_loop)]

use crate::error::{LtiError, Result};
use crate::linalg::Mat;
use crate::C64;

/// Column-major square buffer.
#[derive(Clone, Debug)]
pub(crate) struct Sq {
    pub n: usize,
    pub d: Vec<f64>,
}

impl Sq {
    pub fn zeros(n: usize) -> Self {
        Sq { n, d: vec![0.0; n * n] }
    }
    pub fn eye(n: usize) -> Self {
        let mut s = Sq::zeros(n);
        for i in 0..n {
            s.d[i * n + i] = 1.0;
        }
        s
    }
    pub fn from_mat(a: &Mat) -> Self {
        let n = a.nrows();
        let mut s = Sq::zeros(n);
        for j in 0..n {
            for i in 0..n {
                s.d[j * n + i] = a[(i, j)];
            }
        }
        s
    }
    pub fn to_mat(&self) -> Mat {
        let n = self.n;
        Mat::from_fn(n, n, |i, j| self.d[j * n + i])
    }
    #[inline(always)]
    pub fn g(&self, i: usize, j: usize) -> f64 {
        self.d[j * self.n + i]
    }
    #[inline(always)]
    pub fn s(&mut self, i: usize, j: usize, v: f64) {
        self.d[j * self.n + i] = v;
    }
}

/// Real Schur decomposition `A = Z T Z^T`.
#[derive(Clone, Debug)]
pub struct RealSchur {
    /// Upper quasi-triangular factor.
    pub t: Mat,
    /// Orthogonal factor.
    pub z: Mat,
}

impl RealSchur {
    /// Eigenvalues in the order of the diagonal blocks of `T`.
    pub fn eigenvalues(&self) -> Vec<C64> {
        let t = Sq::from_mat(&self.t);
        eig_of_blocks(&t)
    }
}

/// Computes the real Schur form of `a`.
pub fn real_schur(a: &Mat) -> Result<RealSchur> {
    let (t, z) = schur_sq(a)?;
    Ok(RealSchur {
        t: t.to_mat(),
        z: z.to_mat(),
    })
}

/// Computes the real Schur form and reorders it so that the eigenvalues for which `select` is true lead.
/// Returns the form and the number of leading eigenvalues selected (a complex pair counts twice).
pub fn ordered_schur(a: &Mat, select: impl Fn(C64) -> bool) -> Result<(RealSchur, usize)> {
    let (mut t, mut z) = schur_sq(a)?;
    let k = reorder(&mut t, &mut z, &select)?;
    Ok((
        RealSchur {
            t: t.to_mat(),
            z: z.to_mat(),
        },
        k,
    ))
}

pub(crate) fn schur_sq(a: &Mat) -> Result<(Sq, Sq)> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::dim(
            "Schur form",
            "a square matrix",
            format!("{}x{}", n, a.ncols()),
        ));
    }
    let mut h = Sq::from_mat(a);
    if h.d.iter().any(|v| !v.is_finite()) {
        return Err(LtiError::NonFinite {
            what: "matrix passed to the Schur form".into(),
            value: f64::NAN,
        });
    }
    let mut z = Sq::eye(n);
    // runtime dispatch to the widest SIMD level the CPU has (the kernels are inlined into it and auto-vectorized)
    pulp::Arch::new().dispatch(SchurKernel { h: &mut h, z: &mut z })?;
    Ok((h, z))
}

/// Hessenberg reduction and Francis QR as one [`pulp::WithSimd`] operation, so that both are compiled for (and
/// auto-vectorized at) the SIMD level that `pulp` selects at run time.
struct SchurKernel<'a> {
    h: &'a mut Sq,
    z: &'a mut Sq,
}

impl pulp::WithSimd for SchurKernel<'_> {
    type Output = Result<()>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Result<()> {
        hessenberg(self.h, self.z);
        francis(self.h, self.z)
    }
}

/// `sqrt(a^2 + b^2)`: the plain formula where it cannot overflow or underflow (libm's `hypot` costs several
/// times more and sits in the innermost loop of the QR sweep), `hypot` otherwise.
#[inline(always)]
pub(crate) fn norm2(a: f64, b: f64) -> f64 {
    let big = a.abs().max(b.abs());
    if big < 1e150 && big > 1e-150 {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// Householder vector: for `x = [alpha, rest]`, returns `(beta, tau)` and overwrites `rest` with `v[1..]`
/// (`v[0] = 1`) so that `(I - tau v v^T) x = [beta, 0..]`.
#[inline(always)]
pub(crate) fn larfg(alpha: f64, rest: &mut [f64]) -> (f64, f64) {
    let xn = rest.iter().map(|v| v * v).sum::<f64>().sqrt();
    if xn == 0.0 {
        return (alpha, 0.0);
    }
    let beta = -alpha.signum() * norm2(alpha, xn);
    let tau = (beta - alpha) / beta;
    let s = 1.0 / (alpha - beta);
    for v in rest.iter_mut() {
        *v *= s;
    }
    (beta, tau)
}

/// [`larfg`] for the reflectors of length 2 or 3 of the QR sweep, whose computation is on the sweep's critical
/// path: one square root and one division (`r = 1 / (beta (alpha - beta))`, then `1 / (alpha - beta) = beta r`
/// and `tau = -(alpha - beta)^2 r`) where no intermediate can overflow or underflow; [`larfg`] otherwise.
#[inline(always)]
fn larfg_short(alpha: f64, rest: &mut [f64]) -> (f64, f64) {
    let ss: f64 = rest.iter().map(|v| v * v).sum();
    let big = rest.iter().fold(alpha.abs(), |m, v| m.max(v.abs()));
    if !(1e-140..=1e140).contains(&big) {
        return larfg(alpha, rest);
    }
    if ss == 0.0 {
        return (alpha, 0.0);
    }
    let beta = -alpha.signum() * (alpha * alpha + ss).sqrt();
    let d = alpha - beta;
    let r = 1.0 / (beta * d);
    let s = beta * r;
    for v in rest.iter_mut() {
        *v *= s;
    }
    (beta, -d * d * r)
}

#[inline(always)]
fn hessenberg(h: &mut Sq, z: &mut Sq) {
    let n = h.n;
    if n < 3 {
        return;
    }
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for k in 0..n - 2 {
        let m = n - k - 1; // length of the column below the diagonal
        let alpha = h.g(k + 1, k);
        for i in 1..m {
            v[i] = h.g(k + 1 + i, k);
        }
        let (beta, tau) = larfg(alpha, &mut v[1..m]);
        v[0] = 1.0;
        if tau == 0.0 {
            continue;
        }
        h.s(k + 1, k, beta);
        for i in 1..m {
            h.s(k + 1 + i, k, 0.0);
        }
        // left: rows k+1.., columns k+1..
        left_reflect(&mut h.d, n, k + 1, k + 1, &v[..m], tau);
        // right: all rows, columns k+1..
        right_reflect(&mut h.d, n, n, k + 1, &v[..m], tau, &mut w);
        right_reflect(&mut z.d, n, n, k + 1, &v[..m], tau, &mut w);
    }
}

/// `M[r0..r0+len, c0..] -= tau v (v^T M[r0..r0+len, c0..])` on a column-major buffer with leading dimension `ld`
/// (all columns from `c0` on; `len = v.len()`).
#[inline(always)]
pub(crate) fn left_reflect(d: &mut [f64], ld: usize, r0: usize, c0: usize, v: &[f64], tau: f64) {
    for col in d[c0 * ld..].chunks_exact_mut(ld) {
        let col = &mut col[r0..r0 + v.len()];
        let s: f64 = col.iter().zip(v).map(|(a, b)| a * b).sum::<f64>() * tau;
        for (c, vi) in col.iter_mut().zip(v) {
            *c -= s * vi;
        }
    }
}

/// `M[0..rows, c0..c0+len] -= tau (M v) v^T` on a column-major buffer with leading dimension `ld`.
#[inline(always)]
pub(crate) fn right_reflect(d: &mut [f64], ld: usize, rows: usize, c0: usize, v: &[f64], tau: f64, w: &mut [f64]) {
    let w = &mut w[..rows];
    w.iter_mut().for_each(|x| *x = 0.0);
    for (l, vl) in v.iter().enumerate() {
        let col = &d[(c0 + l) * ld..(c0 + l) * ld + rows];
        for (wi, ci) in w.iter_mut().zip(col) {
            *wi += ci * vl;
        }
    }
    for (l, vl) in v.iter().enumerate() {
        let f = tau * vl;
        let col = &mut d[(c0 + l) * ld..(c0 + l) * ld + rows];
        for (ci, wi) in col.iter_mut().zip(w.iter()) {
            *ci -= f * wi;
        }
    }
}

/// Plane rotation of rows `i1`, `i2` over columns `c0..c1`: `x' = c x + s y`, `y' = c y - s x`.
#[inline(always)]
fn rot_rows(h: &mut Sq, i1: usize, i2: usize, c0: usize, c1: usize, c: f64, s: f64) {
    let n = h.n;
    for j in c0..c1 {
        let x = h.d[j * n + i1];
        let y = h.d[j * n + i2];
        h.d[j * n + i1] = c * x + s * y;
        h.d[j * n + i2] = c * y - s * x;
    }
}

/// Plane rotation of columns `j1`, `j2` over rows `r0..r1`.
#[inline(always)]
fn rot_cols(h: &mut Sq, j1: usize, j2: usize, r0: usize, r1: usize, c: f64, s: f64) {
    let n = h.n;
    for i in r0..r1 {
        let x = h.d[j1 * n + i];
        let y = h.d[j2 * n + i];
        h.d[j1 * n + i] = c * x + s * y;
        h.d[j2 * n + i] = c * y - s * x;
    }
}

/// Standardizes the 2x2 block `[[a, b], [c, d]]` (LAPACK `dlanv2`); returns the new block and `(cs, sn)` with
/// `[[a, b], [c, d]] = [[cs, -sn], [sn, cs]] [[aa, bb], [cc, dd]] [[cs, sn], [-sn, cs]]`.
#[inline(always)]
fn lanv2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> ([f64; 4], f64, f64) {
    let eps = f64::EPSILON;
    let (mut cs, mut sn);
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
        cs = 1.0;
        sn = 0.0;
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let mut z = p / scale * p + bcmax / scale * bcmis;
        if z >= 4.0 * eps {
            // real eigenvalues
            z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= bcmax / z * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            let sigma = b + c;
            let tau = sigma.hypot(temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * if sigma >= 0.0 { 1.0 } else { -1.0 };
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let temp = 0.5 * (a + d);
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // real eigenvalues after all
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = (sab * sac).copysign(c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = temp + p;
                        d = temp - p;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs;
                    cs = -sn;
                    sn = t;
                }
            }
        }
    }
    ([a, b, c, d], cs, sn)
}

/// Standardizes the 2x2 block at rows/columns `i, i+1` of `t`, updating the rest of `t` and `z`.
#[inline(always)]
fn standardize_block(t: &mut Sq, z: &mut Sq, i: usize) {
    let n = t.n;
    let (blk, cs, sn) = lanv2(t.g(i, i), t.g(i, i + 1), t.g(i + 1, i), t.g(i + 1, i + 1));
    t.s(i, i, blk[0]);
    t.s(i, i + 1, blk[1]);
    t.s(i + 1, i, blk[2]);
    t.s(i + 1, i + 1, blk[3]);
    if i + 2 < n {
        rot_rows(t, i, i + 1, i + 2, n, cs, sn);
    }
    rot_cols(t, i, i + 1, 0, i, cs, sn);
    rot_cols(z, i, i + 1, 0, n, cs, sn);
}

#[inline(always)]
fn francis(h: &mut Sq, z: &mut Sq) -> Result<()> {
    let n = h.n;
    if n == 0 {
        return Ok(());
    }
    if n == 1 {
        return Ok(());
    }
    // clear below the first subdiagonal
    for j in 0..n {
        for i in j + 2..n {
            h.s(i, j, 0.0);
        }
    }
    let ulp = f64::EPSILON;
    let safmin = f64::MIN_POSITIVE;
    let smlnum = safmin * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let mut i = n as isize - 1;
    let mut total_its = 0usize;
    while i >= 0 {
        let iu = i as usize;
        let mut l = 0usize;
        let mut converged = false;
        let mut its = 0usize;
        while its <= itmax {
            // look for a single small subdiagonal element
            let mut k = iu;
            while k > l {
                let hk = h.g(k, k - 1).abs();
                if hk <= smlnum {
                    break;
                }
                let mut tst = h.g(k - 1, k - 1).abs() + h.g(k, k).abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h.g(k - 1, k - 2).abs();
                    }
                    if k + 1 < n {
                        tst += h.g(k + 1, k).abs();
                    }
                }
                if hk <= ulp * tst {
                    let ab = hk.max(h.g(k - 1, k).abs());
                    let ba = hk.min(h.g(k - 1, k).abs());
                    let aa = h.g(k, k).abs().max((h.g(k - 1, k - 1) - h.g(k, k)).abs());
                    let bb = h.g(k, k).abs().min((h.g(k - 1, k - 1) - h.g(k, k)).abs());
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h.s(l, l - 1, 0.0);
            }
            if l + 1 >= iu {
                converged = true;
                break;
            }
            its += 1;
            total_its += 1;
            // shifts
            let (h11, h21, h12, h22);
            if its % 30 == 10 {
                let s = h.g(l + 1, l).abs() + h.g(l + 2, l + 1).abs();
                h11 = 0.75 * s + h.g(l, l);
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else if its % 30 == 20 {
                let s = h.g(iu, iu - 1).abs() + h.g(iu - 1, iu - 2).abs();
                h11 = 0.75 * s + h.g(iu, iu);
                h12 = -0.4375 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h.g(iu - 1, iu - 1);
                h21 = h.g(iu, iu - 1);
                h12 = h.g(iu - 1, iu);
                h22 = h.g(iu, iu);
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                rt1r = 0.0;
                rt1i = 0.0;
                rt2r = 0.0;
                rt2i = 0.0;
            } else {
                let (h11, h21, h12, h22) = (h11 / s, h21 / s, h12 / s, h22 / s);
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    let a = tr + rtdisc;
                    let b = tr - rtdisc;
                    let r = if (a - h22).abs() <= (b - h22).abs() {
                        a * s
                    } else {
                        b * s
                    };
                    rt1r = r;
                    rt2r = r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }
            // look for two consecutive small subdiagonals
            let mut m = iu - 2;
            let mut v = [0.0f64; 3];
            loop {
                // (scalings by reciprocals: this search runs down the window every sweep)
                let h21 = h.g(m + 1, m);
                let inv_s = 1.0 / ((h.g(m, m) - rt2r).abs() + rt2i.abs() + h21.abs());
                let h21s = h21 * inv_s;
                v[0] = h21s * h.g(m, m + 1) + (h.g(m, m) - rt1r) * ((h.g(m, m) - rt2r) * inv_s) - rt1i * (rt2i * inv_s);
                v[1] = h21s * (h.g(m, m) + h.g(m + 1, m + 1) - rt1r - rt2r);
                v[2] = h21s * h.g(m + 2, m + 1);
                let inv_s = 1.0 / (v[0].abs() + v[1].abs() + v[2].abs());
                v[0] *= inv_s;
                v[1] *= inv_s;
                v[2] *= inv_s;
                if m == l {
                    break;
                }
                let h00 = h.g(m, m - 1).abs() * (v[1].abs() + v[2].abs());
                let h01 = v[0].abs() * (h.g(m - 1, m - 1).abs() + h.g(m, m).abs() + h.g(m + 1, m + 1).abs());
                if h00 <= ulp * h01 {
                    break;
                }
                m -= 1;
            }
            // double-shift QR sweep
            for k in m..iu {
                let nr = 3.min(iu - k + 1);
                if k > m {
                    for (r, vr) in v.iter_mut().enumerate().take(nr) {
                        *vr = h.g(k + r, k - 1);
                    }
                }
                let alpha = v[0];
                let (beta, t1) = larfg_short(alpha, &mut v[1..nr]);
                v[0] = beta;
                if k > m {
                    h.s(k, k - 1, beta);
                    h.s(k + 1, k - 1, 0.0);
                    if k + 2 <= iu {
                        h.s(k + 2, k - 1, 0.0);
                    }
                } else if m > l {
                    let x = h.g(k, k - 1);
                    h.s(k, k - 1, x * (1.0 - t1));
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    for col in h.d[k * n..].chunks_exact_mut(n) {
                        let c = &mut col[k..k + 3];
                        let sum = c[0] + v2 * c[1] + v3 * c[2];
                        c[0] -= sum * t1;
                        c[1] -= sum * t2;
                        c[2] -= sum * t3;
                    }
                    let rmax = (k + 3).min(iu);
                    apply3_cols(&mut h.d, n, 0, rmax + 1, k, v2, v3, t1, t2, t3);
                    apply3_cols(&mut z.d, n, 0, n, k, v2, v3, t1, t2, t3);
                } else {
                    for col in h.d[k * n..].chunks_exact_mut(n) {
                        let c = &mut col[k..k + 2];
                        let sum = c[0] + v2 * c[1];
                        c[0] -= sum * t1;
                        c[1] -= sum * t2;
                    }
                    apply2_cols(&mut h.d, n, 0, iu + 1, k, v2, t1, t2);
                    apply2_cols(&mut z.d, n, 0, n, k, v2, t1, t2);
                }
            }
        }
        if !converged {
            return Err(LtiError::NotConverged {
                method: "Francis QR (real Schur form)".into(),
                iterations: total_its,
                residual: h.g(iu, iu.saturating_sub(1)).abs(),
            });
        }
        if l + 1 == iu {
            standardize_block(h, z, l);
        }
        i = l as isize - 1;
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn apply3_cols(d: &mut [f64], n: usize, r0: usize, r1: usize, k: usize, v2: f64, v3: f64, t1: f64, t2: f64, t3: f64) {
    let (a, rest) = d.split_at_mut((k + 1) * n);
    let (b, c) = rest.split_at_mut(n);
    let ca = &mut a[k * n + r0..k * n + r1];
    let cb = &mut b[r0..r1];
    let cc = &mut c[r0..r1];
    for ((x, y), w) in ca.iter_mut().zip(cb.iter_mut()).zip(cc.iter_mut()) {
        let sum = *x + v2 * *y + v3 * *w;
        *x -= sum * t1;
        *y -= sum * t2;
        *w -= sum * t3;
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn apply2_cols(d: &mut [f64], n: usize, r0: usize, r1: usize, k: usize, v2: f64, t1: f64, t2: f64) {
    let (a, b) = d.split_at_mut((k + 1) * n);
    let ca = &mut a[k * n + r0..k * n + r1];
    let cb = &mut b[r0..r1];
    for (x, y) in ca.iter_mut().zip(cb.iter_mut()) {
        let sum = *x + v2 * *y;
        *x -= sum * t1;
        *y -= sum * t2;
    }
}

/// Size of the diagonal block starting at `k`.
#[inline]
pub(crate) fn block_size(t: &Sq, k: usize) -> usize {
    if k + 1 < t.n && t.g(k + 1, k) != 0.0 {
        2
    } else {
        1
    }
}

pub(crate) fn eig_of_blocks(t: &Sq) -> Vec<C64> {
    let n = t.n;
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if block_size(t, k) == 2 {
            let (a, b, c, d) = (t.g(k, k), t.g(k, k + 1), t.g(k + 1, k), t.g(k + 1, k + 1));
            let tr = 0.5 * (a + d);
            let disc = 0.25 * (a - d) * (a - d) + b * c;
            if disc < 0.0 {
                let im = (-disc).sqrt();
                out.push(C64::new(tr, im));
                out.push(C64::new(tr, -im));
            } else {
                let r = disc.sqrt();
                out.push(C64::new(tr + r, 0.0));
                out.push(C64::new(tr - r, 0.0));
            }
            k += 2;
        } else {
            out.push(C64::new(t.g(k, k), 0.0));
            k += 1;
        }
    }
    out
}

fn block_eig(t: &Sq, k: usize) -> C64 {
    if block_size(t, k) == 2 {
        let (a, b, c, d) = (t.g(k, k), t.g(k, k + 1), t.g(k + 1, k), t.g(k + 1, k + 1));
        let disc = 0.25 * (a - d) * (a - d) + b * c;
        C64::new(0.5 * (a + d), (-disc).max(0.0).sqrt())
    } else {
        C64::new(t.g(k, k), 0.0)
    }
}

/// Solves a linear system of at most 4 unknowns (`m[r][c]`, right-hand side `b`) by Gaussian elimination with
/// complete pivoting; pivots below `eps * max|m|` are perturbed as in LAPACK `dlasy2`. Returns the solution and
/// whether a pivot was perturbed (the system is singular to working precision).
pub(crate) fn tiny_solve(m: [[f64; 4]; 4], b: [f64; 4], nn: usize) -> ([f64; 4], bool) {
    // monomorphized per size so that the loops unroll
    match nn {
        0 => ([0.0; 4], false),
        1 => tiny_solve_n::<1>(m, b),
        2 => tiny_solve_n::<2>(m, b),
        3 => tiny_solve_n::<3>(m, b),
        _ => tiny_solve_n::<4>(m, b),
    }
}

#[inline(always)]
fn tiny_solve_n<const NN: usize>(mut m: [[f64; 4]; 4], mut b: [f64; 4]) -> ([f64; 4], bool) {
    let mut cmax = 0.0f64;
    for row in &m[..NN] {
        for v in &row[..NN] {
            cmax = cmax.max(v.abs());
        }
    }
    let smin = (f64::EPSILON * cmax).max(f64::MIN_POSITIVE * 1e3);
    let mut perturbed = false;
    let mut perm = [0usize, 1, 2, 3];
    for c in 0..NN {
        // complete pivoting: the largest remaining entry (selects rather than branches)
        let (mut pr, mut pc, mut best) = (c, c, -1.0f64);
        for r in c..NN {
            for cc in c..NN {
                let v = m[r][cc].abs();
                let better = v > best;
                best = if better { v } else { best };
                pr = if better { r } else { pr };
                pc = if better { cc } else { pc };
            }
        }
        if pr != c {
            m.swap(c, pr);
            b.swap(c, pr);
        }
        if pc != c {
            for row in &mut m[..NN] {
                row.swap(c, pc);
            }
            perm.swap(c, pc);
        }
        if m[c][c].abs() < smin {
            m[c][c] = smin;
            perturbed = true;
        }
        let inv = 1.0 / m[c][c];
        for r in c + 1..NN {
            let f = m[r][c] * inv;
            for cc in c + 1..NN {
                m[r][cc] -= f * m[c][cc];
            }
            b[r] -= f * b[c];
        }
    }
    let mut y = [0.0f64; 4];
    for c in (0..NN).rev() {
        let mut s = b[c];
        for cc in c + 1..NN {
            s -= m[c][cc] * y[cc];
        }
        y[c] = s / m[c][c];
    }
    let mut xv = [0.0f64; 4];
    for c in 0..NN {
        xv[perm[c]] = y[c];
    }
    (xv, perturbed)
}

/// Solves the tiny Sylvester equation `T11 X - X T22 = T12` (sizes `p x p`, `q x q`, `p, q <= 2`).
fn tiny_sylvester(t11: &[[f64; 2]; 2], p: usize, t22: &[[f64; 2]; 2], q: usize, rhs: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let nn = p * q;
    let mut m = [[0.0f64; 4]; 4];
    let mut b = [0.0f64; 4];
    for j in 0..q {
        for i in 0..p {
            let r = i + p * j;
            b[r] = rhs[i][j];
            for k in 0..p {
                m[r][k + p * j] += t11[i][k];
            }
            for l in 0..q {
                m[r][i + p * l] -= t22[l][j];
            }
        }
    }
    let (xv, _) = tiny_solve(m, b, nn);
    let mut x = [[0.0; 2]; 2];
    for j in 0..q {
        for i in 0..p {
            x[i][j] = xv[i + p * j];
        }
    }
    x
}

/// Swaps the adjacent blocks of sizes `n1` (at `j1`) and `n2` (at `j1 + n1`). Returns false (and leaves `t`, `z`
/// untouched) when the swap is too ill-conditioned.
fn swap_blocks(t: &mut Sq, z: &mut Sq, j1: usize, n1: usize, n2: usize) -> bool {
    let n = t.n;
    if n1 == 1 && n2 == 1 {
        let j2 = j1 + 1;
        let t11 = t.g(j1, j1);
        let t22 = t.g(j2, j2);
        let f = t.g(j1, j2);
        let g = t22 - t11;
        let r = f.hypot(g);
        let (cs, sn) = if r == 0.0 { (1.0, 0.0) } else { (f / r, g / r) };
        if j2 + 1 < n {
            rot_rows(t, j1, j2, j2 + 1, n, cs, sn);
        }
        rot_cols(t, j1, j2, 0, j1, cs, sn);
        t.s(j1, j1, t22);
        t.s(j2, j2, t11);
        // the (j1, j2) entry: rotation of [[t11, f], [0, t22]] keeps it as f
        rot_cols(z, j1, j2, 0, n, cs, sn);
        return true;
    }
    let nd = n1 + n2;
    let mut dd = [[0.0f64; 4]; 4];
    for (i, row) in dd.iter_mut().enumerate().take(nd) {
        for (j, v) in row.iter_mut().enumerate().take(nd) {
            *v = t.g(j1 + i, j1 + j);
        }
    }
    let dnorm = dd.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let thresh = (10.0 * f64::EPSILON * dnorm).max(f64::MIN_POSITIVE / f64::EPSILON);
    let mut t11 = [[0.0; 2]; 2];
    let mut t22 = [[0.0; 2]; 2];
    let mut t12 = [[0.0; 2]; 2];
    for i in 0..n1 {
        for j in 0..n1 {
            t11[i][j] = dd[i][j];
        }
        for j in 0..n2 {
            t12[i][j] = dd[i][n1 + j];
        }
    }
    for i in 0..n2 {
        for j in 0..n2 {
            t22[i][j] = dd[n1 + i][n1 + j];
        }
    }
    let x = tiny_sylvester(&t11, n1, &t22, n2, &t12);
    // basis of the invariant subspace for T22's eigenvalues: [-X; I] (nd x n2); orthogonal Q with Q[:, :n2] spanning it
    let mut basis = [[0.0f64; 2]; 4];
    for i in 0..n1 {
        for j in 0..n2 {
            basis[i][j] = -x[i][j];
        }
    }
    for j in 0..n2 {
        basis[n1 + j][j] = 1.0;
    }
    let q = small_q(&basis, nd, n2);
    // D' = Q^T D Q
    let mut tmp = [[0.0f64; 4]; 4];
    for i in 0..nd {
        for j in 0..nd {
            tmp[i][j] = (0..nd).map(|k| dd[i][k] * q[k][j]).sum();
        }
    }
    let mut d2 = [[0.0f64; 4]; 4];
    for i in 0..nd {
        for j in 0..nd {
            d2[i][j] = (0..nd).map(|k| q[k][i] * tmp[k][j]).sum();
        }
    }
    for row in d2.iter().take(nd).skip(n2) {
        for v in row.iter().take(n2) {
            if v.abs() > thresh {
                return false;
            }
        }
    }
    // apply to T: rows j1..j1+nd (columns j1..n), columns j1..j1+nd (rows 0..j1+nd), and Z
    let mut buf = [0.0f64; 4];
    for j in j1..n {
        for (i, b) in buf.iter_mut().enumerate().take(nd) {
            *b = (0..nd).map(|k| q[k][i] * t.g(j1 + k, j)).sum();
        }
        for (i, b) in buf.iter().enumerate().take(nd) {
            t.s(j1 + i, j, *b);
        }
    }
    for (mat, rows) in [(&mut *t, j1 + nd), (&mut *z, n)] {
        for r in 0..rows {
            for (j, b) in buf.iter_mut().enumerate().take(nd) {
                *b = (0..nd).map(|k| mat.g(r, j1 + k) * q[k][j]).sum();
            }
            for (j, b) in buf.iter().enumerate().take(nd) {
                mat.s(r, j1 + j, *b);
            }
        }
    }
    for i in n2..nd {
        for j in 0..n2 {
            t.s(j1 + i, j1 + j, 0.0);
        }
    }
    if n2 == 2 {
        standardize_block(t, z, j1);
    }
    if n1 == 2 {
        standardize_block(t, z, j1 + n2);
    }
    true
}

/// Orthogonal `nd x nd` matrix whose first `k` columns span the columns of `b` (`nd x k`), by Householder QR.
fn small_q(b: &[[f64; 2]; 4], nd: usize, k: usize) -> [[f64; 4]; 4] {
    let mut a = [[0.0f64; 2]; 4];
    a[..nd].copy_from_slice(&b[..nd]);
    let mut q = [[0.0f64; 4]; 4];
    for (i, row) in q.iter_mut().enumerate().take(nd) {
        row[i] = 1.0;
    }
    for c in 0..k {
        let mut v = [0.0f64; 4];
        for i in c..nd {
            v[i] = a[i][c];
        }
        let alpha = v[c];
        let (beta, tau) = {
            let (_, rest) = v.split_at_mut(c + 1);
            larfg(alpha, &mut rest[..nd - c - 1])
        };
        v[c] = 1.0;
        if tau == 0.0 {
            continue;
        }
        let _ = beta;
        // a = H a
        for cc in c..k {
            let s: f64 = (c..nd).map(|i| v[i] * a[i][cc]).sum::<f64>() * tau;
            for i in c..nd {
                a[i][cc] -= s * v[i];
            }
        }
        // q = q H
        for row in q.iter_mut().take(nd) {
            let s: f64 = (c..nd).map(|i| row[i] * v[i]).sum::<f64>() * tau;
            for i in c..nd {
                row[i] -= s * v[i];
            }
        }
    }
    q
}

/// Moves the block at `ifst` up towards `ilst` (`ilst <= ifst`) by adjacent swaps; stops early (returning
/// false) if the moving 2x2 block splits into two real eigenvalues on the way.
fn move_block_up(t: &mut Sq, z: &mut Sq, ifst: usize, ilst: usize) -> Result<bool> {
    let mut here = ifst;
    while here > ilst {
        let nb = block_size(t, here);
        let prev = if here >= 2 && t.g(here - 1, here - 2) != 0.0 {
            2
        } else {
            1
        };
        let start = here - prev;
        if !swap_blocks(t, z, start, prev, nb) {
            return Err(LtiError::NoSolution {
                reason: format!(
                    "eigenvalue reordering failed: the blocks at {start} and {here} cannot be swapped stably \
                     (nearly equal eigenvalues)"
                ),
            });
        }
        here = start;
        if nb == 2 && block_size(t, here) == 1 {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Reorders `t` (and `z`) so that the selected eigenvalues lead; returns their count.
pub(crate) fn reorder(t: &mut Sq, z: &mut Sq, select: &impl Fn(C64) -> bool) -> Result<usize> {
    let n = t.n;
    let mut ks = 0usize;
    loop {
        let mut k = ks;
        let mut found = None;
        while k < n {
            if select(block_eig(t, k)) {
                found = Some(k);
                break;
            }
            k += block_size(t, k);
        }
        let Some(k) = found else { break };
        if k == ks {
            ks += block_size(t, ks);
        } else {
            move_block_up(t, z, k, ks)?;
        }
    }
    Ok(ks)
}
