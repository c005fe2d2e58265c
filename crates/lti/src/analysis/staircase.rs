//! Controllability and observability by orthogonal staircase forms, and the orthogonal Hessenberg form used
//! for fast frequency responses of large models.
//!
//! # Staircase
//! For `(A, B)` an orthogonal `Q` (a product of Householder reflections) brings the pair to the
//! controllability staircase form (Rosenbrock 1970; P. Van Dooren, "The generalized eigenstructure problem in
//! linear system theory", IEEE TAC 26, 1981; A. Varga, "Numerically stable algorithm for standard
//! controllability form determination", Electron. Lett. 17, 1981; SLICOT `AB01OD`, MATLAB `ctrbf`):
//!
//! ```text
//!     Q^T B = [B_1; 0],      Q^T A Q = [ A_11  A_12  ..  A_1k   *  ]
//!                                      [ A_21  A_22  ..  A_2k   *  ]
//!                                      [  0    A_32  ..  A_3k   *  ]
//!                                      [  ..                       ]
//!                                      [  0     0    ..   0    A_u ]
//! ```
//!
//! where `B_1` (`r_1 x m`) and every sub-diagonal block `A_{i+1,i}` (`r_{i+1} x r_i`) have full row rank. Step
//! `i` compresses the rows of the current block (`B`, then `A_{i+1,i}`) by a Householder QR with column pivoting
//! (Businger and Golub 1965): a pivot column whose remaining norm is at most `tol` ends the block. The
//! controllable subspace has dimension `r_1 + .. + r_k`; the eigenvalues of `A_u` are the uncontrollable
//! modes. Observability is the dual test on `(A^T, C^T)`.
//!
//! No power of `A` is formed, so unlike the rank of the Kalman matrix `[B, AB, .., A^{n-1} B]` (whose singular
//! values decay geometrically and whose SVD may not even converge for a few hundred states) the decision is
//! backward stable: the computed form is exact for a pair within `O(eps ||[A B]||)`. Cost `O(n^3)` (about
//! `4 n^3` flops), versus `O(n^4)` for an SVD per step or a PBH test per eigenvalue.
//!
//! The pair is first state-scaled by [`crate::balance::balance_abc`] (powers of two, exact), so that a badly
//! scaled model is not judged by rounding errors of its largest entries. The default tolerance is
//! `tol = max(n, 10) 100 eps ||[A B]||_F` of the scaled pair ([`DEFAULT_STAIRCASE_RTOL_FACTOR`]).
//!
//! # Hessenberg form
//! [`HessenbergSs`] keeps `(H, Q^T B, C Q, D)` with `H = Q^T A Q` upper Hessenberg (Householder reduction,
//! Golub and Van Loan, *Matrix Computations*, 4th ed., alg. 7.4.2). Then `G(s) = C Q (sI - H)^{-1} Q^T B + D`
//! costs `O(n^2)` per frequency (Gaussian elimination with partial pivoting between neighbouring rows) instead
//! of the `O(n^3)` of a dense LU: Laub's method ("Efficient multivariable frequency response computations",
//! IEEE TAC 26, 1981).

use crate::balance;
use crate::error::{LtiError, Result};
use crate::linalg::{self, Mat};
use crate::{Ss, C64};

/// The factor `f` of the default staircase tolerance `max(n, 10) f eps ||[A B]||_F`: `100`.
pub const DEFAULT_STAIRCASE_RTOL_FACTOR: f64 = 100.0;

/// A controllability (or observability) staircase decision.
#[derive(Debug, Clone, PartialEq)]
pub struct StaircaseForm {
    /// Number of states.
    pub n: usize,
    /// Dimension of the controllable (observable) subspace, the sum of [`StaircaseForm::blocks`].
    pub rank: usize,
    /// Row ranks `r_1, r_2, ..` of the staircase blocks.
    pub blocks: Vec<usize>,
    /// Absolute tolerance the pivots were compared with (on the scaled pair).
    pub tol: f64,
    /// `||[A B]||_F` (or `||[A; C]||_F`) of the scaled pair.
    pub norm: f64,
    /// Smallest accepted pivot relative to `norm` (`inf` when none was accepted): the distance, in this
    /// relative measure, of the decision from a rank drop.
    pub smallest_pivot: f64,
    /// Largest rejected pivot relative to `norm` (0 when the rank is full).
    pub largest_rejected: f64,
    /// Eigenvalues of the remaining block `A_u`: the uncontrollable (unobservable) modes.
    pub residual_modes: Vec<C64>,
}

impl StaircaseForm {
    /// Whether the rank is full (`rank == n`).
    pub fn is_full(&self) -> bool {
        self.rank == self.n
    }
}

/// A Householder reflection `H = I - beta v v^T` acting on coordinates `r0..r0 + v.len()`.
struct Reflector {
    r0: usize,
    v: Vec<f64>,
    beta: f64,
}

/// The reflection that maps `x` to `alpha e_1`; `None` when `x` is zero. Returns it and `alpha`.
fn householder(x: &[f64], r0: usize) -> Option<(Reflector, f64)> {
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(scale > 0.0) || !scale.is_finite() {
        return None;
    }
    let norm = scale * x.iter().map(|v| (v / scale) * (v / scale)).sum::<f64>().sqrt();
    let alpha = if x[0] > 0.0 { -norm } else { norm };
    let mut v = x.to_vec();
    v[0] -= alpha;
    let vv: f64 = v.iter().map(|t| t * t).sum();
    if !(vv > 0.0) {
        return None;
    }
    Some((Reflector { r0, v, beta: 2.0 / vv }, alpha))
}

/// A dense row-major matrix for the in-place reductions.
struct StaircaseDense {
    r: usize,
    c: usize,
    a: Vec<f64>,
}

impl StaircaseDense {
    fn from(m: &Mat) -> StaircaseDense {
        let (r, c) = (m.nrows(), m.ncols());
        let mut a = Vec::with_capacity(r * c);
        for i in 0..r {
            for j in 0..c {
                a.push(m[(i, j)]);
            }
        }
        StaircaseDense { r, c, a }
    }
    fn transposed(m: &Mat) -> StaircaseDense {
        StaircaseDense::from(&linalg::transpose(m))
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.c + j]
    }
    fn to_mat(&self) -> Mat {
        Mat::from_fn(self.r, self.c, |i, j| self.a[i * self.c + j])
    }
    /// `M <- H M` (rows `r0..`).
    fn left(&mut self, h: &Reflector) {
        let c = self.c;
        let mut w = vec![0.0; c];
        for (i, vi) in h.v.iter().enumerate() {
            let row = &self.a[(h.r0 + i) * c..(h.r0 + i + 1) * c];
            for j in 0..c {
                w[j] += vi * row[j];
            }
        }
        for (i, vi) in h.v.iter().enumerate() {
            let f = h.beta * vi;
            let row = &mut self.a[(h.r0 + i) * c..(h.r0 + i + 1) * c];
            for j in 0..c {
                row[j] -= f * w[j];
            }
        }
    }
    /// `M <- M H` (columns `r0..`).
    fn right(&mut self, h: &Reflector) {
        let c = self.c;
        let len = h.v.len();
        for i in 0..self.r {
            let row = &mut self.a[i * c + h.r0..i * c + h.r0 + len];
            let s: f64 = row.iter().zip(&h.v).map(|(a, b)| a * b).sum();
            let f = h.beta * s;
            for (x, vj) in row.iter_mut().zip(&h.v) {
                *x -= f * vj;
            }
        }
    }
}

fn fro(d: &StaircaseDense) -> f64 {
    d.a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The staircase of a pair `(A, B)` given row-major; see the module documentation.
fn staircase(mut a: StaircaseDense, mut b: StaircaseDense, rtol: Option<f64>) -> Result<StaircaseForm> {
    let n = a.r;
    let m = b.c;
    let norm = (fro(&a).powi(2) + fro(&b).powi(2)).sqrt();
    let factor = match rtol {
        Some(t) => {
            if !(t.is_finite() && t >= 0.0) {
                return Err(LtiError::invalid(
                    "tol",
                    format!("staircase tolerance must be finite and >= 0, got {t}"),
                ));
            }
            t
        }
        None => (n.max(10) as f64) * DEFAULT_STAIRCASE_RTOL_FACTOR * f64::EPSILON,
    };
    let tol = factor * norm;
    let mut k = 0usize;
    let mut blocks = vec![];
    let mut smallest = f64::INFINITY;
    let mut largest_rejected = 0.0f64;
    // The current block: columns `cols` of B (first step) or of A, rows k..n.
    let mut cols: Vec<usize> = (0..m).collect();
    let mut in_b = true;
    while k < n && !cols.is_empty() {
        let mut r = 0usize;
        let mut remaining = cols.clone();
        while k + r < n && !remaining.is_empty() {
            let mat = if in_b { &b } else { &a };
            // Column of largest remaining norm over rows k + r..n.
            let mut best = (0usize, -1.0f64);
            for (idx, &j) in remaining.iter().enumerate() {
                let s: f64 = (k + r..n).map(|i| mat.at(i, j).powi(2)).sum::<f64>().sqrt();
                if s > best.1 {
                    best = (idx, s);
                }
            }
            if !(best.1 > tol) {
                largest_rejected = largest_rejected.max(best.1 / norm.max(f64::MIN_POSITIVE));
                break;
            }
            let j = remaining.swap_remove(best.0);
            let x: Vec<f64> = (k + r..n).map(|i| mat.at(i, j)).collect();
            if let Some((h, _alpha)) = householder(&x, k + r) {
                a.left(&h);
                a.right(&h);
                b.left(&h);
            }
            smallest = smallest.min(best.1 / norm.max(f64::MIN_POSITIVE));
            r += 1;
        }
        if r == 0 {
            break;
        }
        blocks.push(r);
        cols = (k..k + r).collect();
        in_b = false;
        k += r;
    }
    if !a.a.iter().chain(&b.a).all(|v| v.is_finite()) {
        return Err(LtiError::NonFinite {
            what: "staircase form".into(),
            value: f64::NAN,
        });
    }
    let residual_modes = if k < n {
        let au = Mat::from_fn(n - k, n - k, |i, j| a.at(k + i, k + j));
        let mut e = linalg::eigenvalues(&au)?;
        crate::poly::pair_conjugates(&mut e);
        e
    } else {
        vec![]
    };
    Ok(StaircaseForm {
        n,
        rank: k,
        blocks,
        tol,
        norm,
        smallest_pivot: smallest,
        largest_rejected,
        residual_modes,
    })
}

/// Controllability staircase of a model: the dimension of its controllable subspace with the figures that
/// decided it (see the module documentation). `rtol` is relative to `||[A B]||_F` of the state-scaled pair
/// (default `max(n, 10) 100 eps`).
pub fn ctrb_staircase(sys: &Ss, rtol: Option<f64>) -> Result<StaircaseForm> {
    let t = balance::balance_abc(sys.a(), sys.b(), sys.c());
    let s = balance::apply_scaling(sys, &t)?;
    staircase(StaircaseDense::from(s.a()), StaircaseDense::from(s.b()), rtol)
}

/// Observability staircase of a model: the controllability staircase of the dual pair `(A^T, C^T)`; `rtol`
/// relative to `||[A; C]||_F` of the state-scaled model.
pub fn obsv_staircase(sys: &Ss, rtol: Option<f64>) -> Result<StaircaseForm> {
    let t = balance::balance_abc(sys.a(), sys.b(), sys.c());
    let s = balance::apply_scaling(sys, &t)?;
    staircase(
        StaircaseDense::transposed(s.a()),
        StaircaseDense::transposed(s.c()),
        rtol,
    )
}

/// A state-space model in orthogonal upper Hessenberg coordinates, for `O(n^2)` evaluations of its transfer
/// matrix (Laub 1981; see the module documentation).
#[derive(Debug, Clone)]
pub struct HessenbergSs {
    n: usize,
    m: usize,
    p: usize,
    /// `H = Q^T A Q`, row-major (entries below the first subdiagonal are zero).
    h: Vec<f64>,
    /// `Q^T B`, row-major `n x m`.
    b: Vec<f64>,
    /// `C Q`, row-major `p x n`.
    c: Vec<f64>,
    /// `D`, row-major `p x m`.
    d: Vec<f64>,
}

impl HessenbergSs {
    /// Reduces `A` to upper Hessenberg form by `n - 2` Householder reflections applied to `A`, `B` and `C`.
    pub fn new(sys: &Ss) -> HessenbergSs {
        let n = sys.n_states();
        let mut a = StaircaseDense::from(sys.a());
        let mut b = StaircaseDense::from(sys.b());
        let mut c = StaircaseDense::from(sys.c());
        for k in 0..n.saturating_sub(2) {
            let x: Vec<f64> = (k + 1..n).map(|i| a.at(i, k)).collect();
            if x[1..].iter().all(|v| *v == 0.0) {
                continue;
            }
            if let Some((h, _)) = householder(&x, k + 1) {
                a.left(&h);
                a.right(&h);
                b.left(&h);
                c.right(&h);
                for i in k + 2..n {
                    a.a[i * n + k] = 0.0;
                }
            }
        }
        HessenbergSs {
            n,
            m: sys.n_inputs(),
            p: sys.n_outputs(),
            h: a.a,
            b: b.a,
            c: c.a,
            d: StaircaseDense::from(sys.d()).a,
        }
    }

    /// The Hessenberg matrix `H = Q^T A Q`.
    pub fn h(&self) -> Mat {
        StaircaseDense {
            r: self.n,
            c: self.n,
            a: self.h.clone(),
        }
        .to_mat()
    }

    /// `G(s) = C Q (sI - H)^{-1} Q^T B + D`, row-major `p x m`; `None` where `sI - H` is exactly singular (a
    /// pole at `s`).
    pub fn eval(&self, s: C64) -> Option<Vec<C64>> {
        let (n, m, p) = (self.n, self.m, self.p);
        let zero = C64::new(0.0, 0.0);
        let mut out: Vec<C64> = self.d.iter().map(|v| C64::new(*v, 0.0)).collect();
        if n == 0 {
            return Some(out);
        }
        // M = sI - H (upper Hessenberg: only the entries j >= i - 1 are filled and used), right-hand sides
        // X = Q^T B.
        let mut mm: Vec<C64> = vec![zero; n * n];
        for i in 0..n {
            let j0 = i.saturating_sub(1);
            for j in j0..n {
                mm[i * n + j] = C64::new(-self.h[i * n + j], 0.0);
            }
            mm[i * n + i] += s;
        }
        let mut x: Vec<C64> = self.b.iter().map(|v| C64::new(*v, 0.0)).collect();
        for k in 0..n - 1 {
            let (pk, sk) = (mm[k * n + k], mm[(k + 1) * n + k]);
            if sk.norm_sqr() > pk.norm_sqr() {
                for j in k..n {
                    mm.swap(k * n + j, (k + 1) * n + j);
                }
                for j in 0..m {
                    x.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = mm[k * n + k];
            let low = mm[(k + 1) * n + k];
            if low == zero {
                continue;
            }
            if piv == zero {
                return None;
            }
            let l = low / piv;
            mm[(k + 1) * n + k] = zero;
            for j in k + 1..n {
                let v = mm[k * n + j];
                mm[(k + 1) * n + j] -= l * v;
            }
            for j in 0..m {
                let v = x[k * m + j];
                x[(k + 1) * m + j] -= l * v;
            }
        }
        for k in (0..n).rev() {
            let piv = mm[k * n + k];
            if piv == zero {
                return None;
            }
            for j in 0..m {
                let mut acc = x[k * m + j];
                for l in k + 1..n {
                    acc -= mm[k * n + l] * x[l * m + j];
                }
                x[k * m + j] = acc / piv;
            }
        }
        for i in 0..p {
            for j in 0..m {
                let mut acc = out[i * m + j];
                for l in 0..n {
                    acc += x[l * m + j] * self.c[i * n + l];
                }
                out[i * m + j] = acc;
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staircase_of_an_uncontrollable_pair() {
        // x2 is not reached by the input: A = diag(-1, -2), B = [1; 0].
        let a = Mat::from_fn(2, 2, |i, j| if i == j { -(i as f64) - 1.0 } else { 0.0 });
        let b = Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(1, 2, |_, _| 1.0);
        let d = Mat::zeros(1, 1);
        let s = Ss::new(a, b, c, d).unwrap();
        let st = ctrb_staircase(&s, None).unwrap();
        assert_eq!(st.rank, 1);
        assert_eq!(st.blocks, vec![1]);
        assert!((st.residual_modes[0].re + 2.0).abs() < 1e-14);
        assert!(obsv_staircase(&s, None).unwrap().is_full());
    }

    #[test]
    fn hessenberg_evaluation_matches_the_dense_solve() {
        let n = 7;
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 / 5.0 - 1.0 - if i == j { 3.0 } else { 0.0 }
        });
        let b = Mat::from_fn(n, 2, |i, j| ((i + 2 * j) % 3) as f64 - 1.0);
        let c = Mat::from_fn(2, n, |i, j| ((i * 5 + j) % 4) as f64 - 1.5);
        let d = Mat::from_fn(2, 2, |i, j| (i + j) as f64);
        let s = Ss::new(a, b, c, d).unwrap();
        let h = HessenbergSs::new(&s);
        let hm = h.h();
        for i in 2..n {
            for j in 0..i - 1 {
                assert_eq!(hm[(i, j)], 0.0);
            }
        }
        for w in [0.0, 0.3, 2.0, 50.0] {
            let x = C64::new(0.0, w);
            let g1 = h.eval(x).unwrap();
            let g2 = crate::response::freq::eval_ss(&s, x);
            for (u, v) in g1.iter().zip(&g2) {
                assert!((u - v).norm() < 1e-12 * (1.0 + v.norm()), "{u} vs {v}");
            }
        }
    }
}
