//! Bartels-Stewart solvers for Sylvester, Lyapunov and Stein equations on real Schur forms.
//!
//! With `A = U T U^T` and `B = V W V^T` (real Schur forms), `A X + X B = C` becomes `T Y + Y W = U^T C V` with
//! `X = U Y V^T`; the quasi-triangular equation is solved block by block (1x1 and 2x2 diagonal blocks), as
//! LAPACK `dtrsyl`. A Lyapunov equation `A X + X A^T = C` uses `W = T^T`, which is brought to upper
//! quasi-triangular form by reversing the index order. The Stein equation `A X A^T - X = C` is solved by the
//! analogous recursion (Barraud 1977). Everything is `O(n^3)`.

// Dense numerical kernels index several arrays with the same loop variable.
#![allow(clippy::needless_range_loop)]

use super::schur::{block_size, larfg, left_reflect, right_reflect, schur_sq, tiny_solve, Sq};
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

/// The 1x1 case of [`tiny_solve`]: `y = b / a`, with `a` perturbed to `max(eps |a|, 1e3 MIN_POSITIVE)` (flagged)
/// when it is below that.
#[inline(always)]
fn scalar_solve(a: f64, b: f64) -> ([f64; 4], bool) {
    let smin = (f64::EPSILON * a.abs()).max(f64::MIN_POSITIVE * 1e3);
    let (a, perturbed) = if a.abs() < smin { (smin, true) } else { (a, false) };
    ([b / a, 0.0, 0.0, 0.0], perturbed)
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
            let (y, sing) = if p == 1 && q == 1 {
                scalar_solve(t.g(ri, ri) + w.g(cj, cj), c.d[cj * m + ri])
            } else {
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
                tiny_solve(mm, b, nn)
            };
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
            let (y, sing) = if p == 1 && q == 1 {
                scalar_solve(t.g(ri, ri) * w.g(cj, cj) - 1.0, c.d[cj * m + ri] - tp[ri] - acc[ri])
            } else {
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
                tiny_solve(mm, b, nn)
            };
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

/// Householder QR factorization `A = Q R` of a square matrix, with `R^-1` and the reciprocal 1-norm condition
/// `1 / (||R||_1 ||R^-1||_1)` (`0` when `R` has a zero pivot).
pub(crate) struct SquareQr {
    pub q: Sq,
    pub r: Sq,
    pub r_inv: Sq,
    pub rcond: f64,
}

impl SquareQr {
    pub fn new(a: &Mat) -> Self {
        let n = a.nrows();
        let mut r = Sq::from_mat(a);
        let mut q = Sq::eye(n);
        let mut v = vec![0.0; n];
        let mut w = vec![0.0; n];
        for k in 0..n.saturating_sub(1) {
            let m = n - k;
            let alpha = r.g(k, k);
            v[1..m].copy_from_slice(&r.d[k * n + k + 1..k * n + n]);
            let (beta, tau) = larfg(alpha, &mut v[1..m]);
            v[0] = 1.0;
            if tau == 0.0 {
                continue;
            }
            r.s(k, k, beta);
            r.d[k * n + k + 1..k * n + n].iter_mut().for_each(|x| *x = 0.0);
            left_reflect(&mut r.d, n, k, k + 1, &v[..m], tau);
            right_reflect(&mut q.d, n, n, k, &v[..m], tau, &mut w);
        }
        // R^-1 column by column (back substitution)
        let mut r_inv = Sq::zeros(n);
        let mut singular = false;
        for j in 0..n {
            for i in (0..=j).rev() {
                let mut s = if i == j { 1.0 } else { 0.0 };
                for k in i + 1..=j {
                    s -= r.g(i, k) * r_inv.g(k, j);
                }
                let d = r.g(i, i);
                if d == 0.0 {
                    singular = true;
                }
                r_inv.s(i, j, s / d);
            }
        }
        let norm1 = |m: &Sq| {
            (0..n)
                .map(|j| m.d[j * n..(j + 1) * n].iter().map(|v| v.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let rc = 1.0 / (norm1(&r) * norm1(&r_inv));
        let rcond = if singular || !rc.is_finite() { 0.0 } else { rc };
        SquareQr { q, r, r_inv, rcond }
    }

    /// `B A^-1 = B R^-1 Q^T`.
    pub fn solve_right(&self, b: &Mat) -> Mat {
        let n = self.q.n;
        let rinv = self.r_inv.to_mat();
        let qt = Mat::from_fn(n, n, |i, j| self.q.g(j, i));
        b * rinv * qt
    }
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

    /// The factor of `M^T` for `M = U11 T11 U11^-1`, where `[U11; U21]` spans an invariant subspace
    /// `H [U11; U21] = [U11; U21] T11` with `T11` upper quasi-triangular, as the ordered Schur form of a Hamiltonian
    /// gives them for the closed loop `M = F - G X`; `qr` is the QR factorization of `U11`. Then `M = Q S Q^T` with
    /// `S = R T11 R^-1` upper quasi-triangular with the blocks of `T11`, so `M^T = (Q P) (P S^T P) (Q P)^T` (`P`
    /// the order reversal) is a real Schur factorization obtained with `O(n^3)` triangular work instead of a
    /// second QR iteration. `S` carries rounding of order `eps cond(U11) ||T11||`, so callers use it only when
    /// `U11` is well conditioned.
    pub fn from_invariant_subspace(qr: &SquareQr, t11: &Sq) -> Self {
        let n = t11.n;
        let (r, rinv) = (&qr.r, &qr.r_inv);
        // P = R T11 (upper triangular times upper quasi-triangular)
        let mut p = Sq::zeros(n);
        for j in 0..n {
            let hi = (j + 2).min(n);
            for k in 0..hi {
                let tk = t11.g(k, j);
                if tk != 0.0 {
                    for i in 0..=k {
                        p.d[j * n + i] += r.g(i, k) * tk;
                    }
                }
            }
        }
        // S = P R^-1; column j of S has rows 0..=j+1
        let mut sm = Sq::zeros(n);
        for j in 0..n {
            for k in 0..=j {
                let f = rinv.g(k, j);
                if f != 0.0 {
                    let hk = (k + 2).min(n);
                    for i in 0..hk {
                        sm.d[j * n + i] += p.d[k * n + i] * f;
                    }
                }
            }
        }
        // exact zeros where T11 has 1x1 blocks
        for j in 0..n.saturating_sub(1) {
            if t11.g(j + 1, j) == 0.0 {
                sm.s(j + 1, j, 0.0);
            }
        }
        let t = flip_transpose(&sm);
        let u = Mat::from_fn(n, n, |i, j| qr.q.g(i, n - 1 - j));
        SchurFactor { t, u, w: sm }
    }

    /// `U T U^T`, the matrix factored.
    pub fn reconstruct(&self) -> Mat {
        &self.u * self.t.to_mat() * linalg::transpose(&self.u)
    }

    /// Solves `A X + X A^T = C`.
    pub fn lyap(&self, c: &Mat) -> (Mat, bool) {
        self.solve(c, false)
    }

    /// Solves `A X A^T - X = C`.
    pub fn stein(&self, c: &Mat) -> (Mat, bool) {
        self.solve(c, true)
    }

    /// [`Self::solve_schur_basis`] in the original basis: `X = U Y U^T` for `C_schur = U^T C U`.
    fn solve(&self, c: &Mat, discrete: bool) -> (Mat, bool) {
        let mut y = Rect::from_mat(&(linalg::transpose(&self.u) * c * &self.u));
        let sing = self.solve_schur_basis(&mut y.d, discrete);
        (&self.u * y.to_mat() * linalg::transpose(&self.u), sing)
    }

    /// Solves the Lyapunov (`discrete = false`: `T Y + Y T^T = C`) or Stein (`T Y T^T - Y = C`) equation of the
    /// Schur factor in the Schur basis (`Y = U^T X U`, `C = U^T C_orig U`), in place on a column-major `n x n`
    /// buffer. Orthogonal similarity keeps Frobenius norms and symmetry, so iterations that only need the
    /// operator's norm (the condition estimates) run here without the four products of [`Self::lyap`].
    /// Returns whether the operator was singular to working precision.
    pub fn solve_schur_basis(&self, y: &mut [f64], discrete: bool) -> bool {
        let n = self.t.n;
        // the equation with W = flip(T^T) acts on the column-reversed unknown
        let mut r = flip_cols(&Rect {
            r: n,
            c: n,
            d: y.to_vec(),
        });
        let sing = if discrete {
            trstein(&self.t, &self.w, &mut r)
        } else {
            trsyl(&self.t, &self.w, &mut r)
        };
        y.copy_from_slice(&flip_cols(&r).d);
        sing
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix_eq::schur::ordered_schur;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(n: usize, rng: &mut ChaCha8Rng) -> Mat {
        Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0))
    }

    #[test]
    fn square_qr_factors_and_inverts() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for n in [1usize, 2, 5, 12] {
            let a = random(n, &mut rng);
            let qr = SquareQr::new(&a);
            let (q, r, ri) = (qr.q.to_mat(), qr.r.to_mat(), qr.r_inv.to_mat());
            let scale = linalg::norm_fro(&a);
            assert!(
                linalg::norm_fro(&(&q * &r - &a)) < 1e-14 * scale * n as f64,
                "n={n}: QR != A"
            );
            assert!(linalg::norm_fro(&(linalg::transpose(&q) * &q - linalg::eye(n))) < 1e-14 * n as f64);
            assert!(linalg::norm_fro(&(&r * &ri - linalg::eye(n))) < 1e-12 * n as f64);
            for j in 0..n {
                for i in j + 1..n {
                    assert_eq!(r[(i, j)], 0.0);
                }
            }
            let x = random(n, &mut rng);
            let sol = qr.solve_right(&x);
            assert!(linalg::norm_fro(&(&sol * &a - &x)) < 1e-11 * linalg::norm_fro(&x));
            assert!(qr.rcond > 0.0 && qr.rcond <= 1.0);
        }
        let singular = Mat::from_fn(3, 3, |i, _| i as f64);
        assert!(SquareQr::new(&singular).rcond < 1e-15);
    }

    #[test]
    fn schur_factor_from_an_invariant_subspace_reconstructs_the_restriction() {
        // H [U11; U21] = [U11; U21] T11 for the leading block of an ordered Schur form of a random 2n x 2n
        // matrix; the factor must reproduce M = U11 T11 U11^-1 (as its transpose) and be quasi-triangular
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n in [1usize, 3, 6] {
            let h = random(2 * n, &mut rng);
            let (sch, k) = ordered_schur(&h, |l| l.re < 0.0).unwrap();
            if k == 0 {
                continue;
            }
            let u11 = linalg::sub(&sch.z, 0, k, 0, k);
            let t11 = Sq::from_mat(&linalg::sub(&sch.t, 0, k, 0, k));
            let m = &u11 * t11.to_mat() * linalg::inverse(&u11).unwrap();
            let fac = SchurFactor::from_invariant_subspace(&SquareQr::new(&u11), &t11);
            let err = linalg::norm_fro(&(linalg::transpose(&m) - fac.reconstruct()));
            assert!(err < 1e-10 * linalg::norm_fro(&m).max(1.0), "n={n} k={k}: {err:.3e}");
            for j in 0..k {
                for i in j + 2..k {
                    assert_eq!(fac.t.g(i, j), 0.0);
                }
            }
        }
    }
}
