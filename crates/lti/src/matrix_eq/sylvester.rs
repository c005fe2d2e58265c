//! Bartels-Stewart solvers for Sylvester, Lyapunov and Stein equations on real Schur forms.
//!
//! With `A = U T U^T` and `B = V W V^T` (real Schur forms), `A X + X B = C` becomes `T Y + Y W = U^T C V` with
//! `X = U Y V^T`; the quasi-triangular equation is solved block by block (1x1 and 2x2 diagonal blocks), as
//! LAPACK `dtrsyl`. A Lyapunov equation `A X + X A^T = C` uses `W = T^T`, which is brought to upper
//! quasi-triangular form by reversing the index order. The Stein equation `A X A^T - X = C` is solved by the
//! analogous recursion (Barraud 1977). Everything is `O(n^3)`.

// Dense numerical kernels index several arrays with the same loop variable.
#![allow(clippy::needless_range_loop)]

use super::schur::{block_size, schur_sq, tiny_solve, Sq};
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};

/// Column-major rectangular buffer.
#[derive(Clone, Debug)]
pub(crate) struct Rect {
    pub r: usize,
    pub c: usize,
    pub d: Vec<f64>,
}

impl Rect {
    pub fn from_mat(a: &Mat) -> Self {
        let (r, c) = (a.nrows(), a.ncols());
        let mut d = vec![0.0; r * c];
        for j in 0..c {
            for i in 0..r {
                d[j * r + i] = a[(i, j)];
            }
        }
        Rect { r, c, d }
    }
    pub fn to_mat(&self) -> Mat {
        Mat::from_fn(self.r, self.c, |i, j| self.d[j * self.r + i])
    }
}

/// Block starts of an upper quasi-triangular matrix.
fn blocks(t: &Sq) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < t.n {
        let s = block_size(t, k);
        out.push((k, s));
        k += s;
    }
    out
}

/// Reverses the index order of `T^T`: `W[i][j] = T[n-1-j][n-1-i]` (upper quasi-triangular again).
fn flip_transpose(t: &Sq) -> Sq {
    let n = t.n;
    let mut w = Sq::zeros(n);
    for j in 0..n {
        for i in 0..n {
            w.s(i, j, t.g(n - 1 - j, n - 1 - i));
        }
    }
    w
}

fn flip_cols(c: &Rect) -> Rect {
    let mut out = c.clone();
    for j in 0..c.c {
        let src = c.c - 1 - j;
        out.d[j * c.r..(j + 1) * c.r].copy_from_slice(&c.d[src * c.r..(src + 1) * c.r]);
    }
    out
}

/// Solves `T Y + Y W = C` in place (`C` becomes `Y`); `T` (`m x m`) and `W` (`k x k`) upper quasi-triangular.
/// Returns whether the operator was singular to working precision.
pub(crate) fn trsyl(t: &Sq, w: &Sq, c: &mut Rect) -> bool {
    let m = t.n;
    let tb = blocks(t);
    let wb = blocks(w);
    let mut singular = false;
    for &(cj, q) in &wb {
        // rhs_j -= Y[:, ..cj] W[..cj, cj..cj+q]
        for jj in cj..cj + q {
            for l in 0..cj {
                let f = w.g(l, jj);
                if f != 0.0 {
                    let (src, dst) = c.d.split_at_mut(jj * m);
                    let ycol = &src[l * m..(l + 1) * m];
                    for (d, y) in dst[..m].iter_mut().zip(ycol) {
                        *d -= f * y;
                    }
                }
            }
        }
        for &(ri, p) in tb.iter().rev() {
            let nn = p * q;
            let mut mm = [[0.0f64; 4]; 4];
            let mut b = [0.0f64; 4];
            for j in 0..q {
                for i in 0..p {
                    let r = i + p * j;
                    b[r] = c.d[(cj + j) * m + ri + i];
                    for k in 0..p {
                        mm[r][k + p * j] += t.g(ri + i, ri + k);
                    }
                    for l in 0..q {
                        mm[r][i + p * l] += w.g(cj + l, cj + j);
                    }
                }
            }
            let (y, sing) = tiny_solve(mm, b, nn);
            singular |= sing;
            for j in 0..q {
                let col = (cj + j) * m;
                for i in 0..p {
                    c.d[col + ri + i] = y[i + p * j];
                }
                // rhs[0..ri, j] -= T[0..ri, ri..ri+p] Y_ij[:, j]
                for i in 0..p {
                    let f = y[i + p * j];
                    if f != 0.0 {
                        let tcol = &t.d[(ri + i) * m..(ri + i) * m + ri];
                        for (d, tv) in c.d[col..col + ri].iter_mut().zip(tcol) {
                            *d -= f * tv;
                        }
                    }
                }
            }
        }
    }
    singular
}

/// Solves `T Y W - Y = C` in place; `T` (`m x m`) and `W` (`k x k`) upper quasi-triangular.
pub(crate) fn trstein(t: &Sq, w: &Sq, c: &mut Rect) -> bool {
    let m = t.n;
    let tb = blocks(t);
    let wb = blocks(w);
    let mut singular = false;
    let mut pj = vec![0.0; m * 2];
    let mut tp = vec![0.0; m * 2];
    let mut acc = vec![0.0; m * 2];
    for &(cj, q) in &wb {
        // P_j = Y[:, ..cj] W[..cj, cj..cj+q]
        pj[..m * q].iter_mut().for_each(|v| *v = 0.0);
        for j in 0..q {
            for l in 0..cj {
                let f = w.g(l, cj + j);
                if f != 0.0 {
                    let ycol = &c.d[l * m..(l + 1) * m];
                    for (d, y) in pj[j * m..(j + 1) * m].iter_mut().zip(ycol) {
                        *d += f * y;
                    }
                }
            }
        }
        // TP = T P_j (T upper quasi-triangular)
        tp[..m * q].iter_mut().for_each(|v| *v = 0.0);
        for j in 0..q {
            for k in 0..m {
                let f = pj[j * m + k];
                if f != 0.0 {
                    let hi = (k + 2).min(m);
                    let tcol = &t.d[k * m..k * m + hi];
                    for (d, tv) in tp[j * m..j * m + hi].iter_mut().zip(tcol) {
                        *d += f * tv;
                    }
                }
            }
        }
        acc[..m * q].iter_mut().for_each(|v| *v = 0.0);
        for &(ri, p) in tb.iter().rev() {
            let nn = p * q;
            let mut mm = [[0.0f64; 4]; 4];
            let mut b = [0.0f64; 4];
            // (W_jj^T kron T_ii - I) vec Z = vec r ; unknown z(i, j) -> i + p j
            for j in 0..q {
                for i in 0..p {
                    let r = i + p * j;
                    b[r] = c.d[(cj + j) * m + ri + i] - tp[j * m + ri + i] - acc[j * m + ri + i];
                    for l in 0..q {
                        for k in 0..p {
                            mm[r][k + p * l] += t.g(ri + i, ri + k) * w.g(cj + l, cj + j);
                        }
                    }
                    mm[r][r] -= 1.0;
                }
            }
            let (y, sing) = tiny_solve(mm, b, nn);
            singular |= sing;
            for j in 0..q {
                for i in 0..p {
                    c.d[(cj + j) * m + ri + i] = y[i + p * j];
                }
            }
            // acc[0..ri, j] += T[0..ri, ri..ri+p] (Z W_jj)[:, j]
            for j in 0..q {
                for i in 0..p {
                    let zw: f64 = (0..q).map(|l| y[i + p * l] * w.g(cj + l, cj + j)).sum();
                    if zw != 0.0 {
                        let tcol = &t.d[(ri + i) * m..(ri + i) * m + ri];
                        for (d, tv) in acc[j * m..j * m + ri].iter_mut().zip(tcol) {
                            *d += zw * tv;
                        }
                    }
                }
            }
        }
    }
    singular
}

/// A square matrix with its real Schur form, for repeated Lyapunov/Stein solves.
pub(crate) struct SchurFactor {
    pub t: Sq,
    pub u: Mat,
    pub w: Sq,
}

impl SchurFactor {
    pub fn new(a: &Mat) -> Result<Self> {
        let (t, u) = schur_sq(a)?;
        let w = flip_transpose(&t);
        Ok(SchurFactor { t, u: u.to_mat(), w })
    }

    /// Solves `A X + X A^T = C`.
    pub fn lyap(&self, c: &Mat) -> (Mat, bool) {
        let cc = linalg::transpose(&self.u) * c * &self.u;
        let mut r = flip_cols(&Rect::from_mat(&cc));
        let sing = trsyl(&self.t, &self.w, &mut r);
        let y = flip_cols(&r).to_mat();
        (&self.u * &y * linalg::transpose(&self.u), sing)
    }

    /// Solves `A X A^T - X = C`.
    pub fn stein(&self, c: &Mat) -> (Mat, bool) {
        let cc = linalg::transpose(&self.u) * c * &self.u;
        let mut r = flip_cols(&Rect::from_mat(&cc));
        let sing = trstein(&self.t, &self.w, &mut r);
        let y = flip_cols(&r).to_mat();
        (&self.u * &y * linalg::transpose(&self.u), sing)
    }
}

/// Solves the Sylvester equation `A X + X B = C` (`A` is `m x m`, `B` is `n x n`, `C` is `m x n`) by the
/// Bartels-Stewart method. Errors when `A` and `-B` share an eigenvalue (to working precision).
pub fn sylvester(a: &Mat, b: &Mat, c: &Mat) -> Result<Mat> {
    let m = a.nrows();
    let n = b.nrows();
    if a.ncols() != m {
        return Err(LtiError::dim("A", "a square matrix", format!("{}x{}", m, a.ncols())));
    }
    if b.ncols() != n {
        return Err(LtiError::dim("B", "a square matrix", format!("{}x{}", n, b.ncols())));
    }
    if c.nrows() != m || c.ncols() != n {
        return Err(LtiError::dim(
            "C",
            format!("{m}x{n}"),
            format!("{}x{}", c.nrows(), c.ncols()),
        ));
    }
    if !linalg::all_finite(c) {
        return Err(LtiError::NonFinite {
            what: "C".into(),
            value: f64::NAN,
        });
    }
    if m == 0 || n == 0 {
        return Ok(Mat::zeros(m, n));
    }
    let (ta, ua) = schur_sq(a)?;
    let (tb, ub) = schur_sq(b)?;
    let (ua, ub) = (ua.to_mat(), ub.to_mat());
    let cc = linalg::transpose(&ua) * c * &ub;
    let mut r = Rect::from_mat(&cc);
    if trsyl(&ta, &tb, &mut r) {
        return Err(LtiError::NoSolution {
            reason: "Sylvester operator is singular: A and -B share an eigenvalue".into(),
        });
    }
    Ok(&ua * r.to_mat() * linalg::transpose(&ub))
}
