//! Diagonal state scaling of badly scaled state-space models (MATLAB `ssbal` / `prescale`).
//!
//! For a model `(A, B, C, D)` we look for a diagonal `T = diag(t)` with power-of-two entries such that the
//! scaled model `(T^-1 A T, T^-1 B, C T, D)` has rows and columns of
//!
//! ```text
//!     M = [ T^-1 A T   T^-1 B ]
//!         [   C T        0    ]
//! ```
//!
//! of comparable size. This is the Parlett-Reinsch balancing iteration (Parlett & Reinsch, "Balancing a matrix
//! for calculation of eigenvalues and eigenvectors", Numer. Math. 13, 1969; LAPACK `xGEBAL`) applied to the
//! square matrix `[[A, B], [C, 0]]` (padded to square), where only the first `n` (state) coordinates may be
//! scaled: for each state `i` the off-diagonal 1-norms `c_i = sum_{j != i} |A_ji| + sum_k |C_ki|` (column) and
//! `r_i = sum_{j != i} |A_ij| + sum_k |B_ik|` (row) are equalized by a power of two `f` (so the scaling is exact in
//! floating point), a step being taken only when it lowers `c_i + r_i` by at least 5 %. Each accepted step
//! lowers the 1-norm sum of `M`, so the iteration terminates.
//!
//! Scaling leaves the transfer function, poles and zeros unchanged; it improves the conditioning of the
//! eigenvectors of `A` and thereby every test that depends on them (PBH, staircase forms). Like MATLAB's
//! `ssbal`, the scaling can be limited to a maximum ratio between state scales.

use crate::error::Result;
use crate::linalg::{self, Mat};
use crate::Ss;

/// The result of [`ssbal`]: the scaled model and the scaling used.
#[derive(Debug, Clone)]
pub struct ScaledSs {
    /// The scaled model `(T^-1 A T, T^-1 B, C T, D)`.
    pub sys: Ss,
    /// The diagonal of `T` (powers of two): original state `x = T z`, with `z` the scaled state.
    pub scaling: Vec<f64>,
    /// Frobenius norm of `[A B; C 0]` before scaling.
    pub norm_before: f64,
    /// Frobenius norm of `[T^-1 A T, T^-1 B; C T, 0]` after scaling.
    pub norm_after: f64,
    /// 2-norm condition number of the (unit-column) eigenvector matrix of `A` before scaling
    /// (infinite when `A` is defective to working precision).
    pub cond_before: f64,
    /// The same for the scaled `A`.
    pub cond_after: f64,
}

/// One Parlett-Reinsch step (LAPACK `gebal`): the power of two `f` that brings the off-diagonal column norm
/// `col` (times `f`) and row norm `row` (divided by `f`) within a factor 2 of each other, or `None` when that
/// would not lower `col + row` by at least 5 % (the iteration has converged for this index).
pub(crate) fn power_of_two_factor(col: f64, row: f64) -> Option<f64> {
    // Non-finite norms (an overflowed companion matrix) cannot be balanced; the loops below would not end.
    if !(col.is_finite() && row.is_finite()) {
        return None;
    }
    let radix = 2.0f64;
    let s = col + row;
    let mut f = 1.0;
    let (mut cc, mut rr) = (col, row);
    while cc < rr / radix {
        f *= radix;
        cc *= radix;
        rr /= radix;
    }
    while cc >= rr * radix {
        f /= radix;
        cc /= radix;
        rr *= radix;
    }
    (cc + rr < 0.95 * s).then_some(f)
}

/// A matrix structure that [`diagonal_balance`] can scale one coordinate at a time.
pub(crate) trait DiagonalScaling {
    /// Number of scalable coordinates.
    fn coordinates(&self) -> usize;
    /// Off-diagonal column and row 1-norms `(c_i, r_i)` of coordinate `i` as currently scaled.
    fn norms(&self, i: usize) -> (f64, f64);
    /// Applies the factor `f` to coordinate `i`: its column norm becomes `f c_i`, its row norm `r_i / f`.
    fn scale(&mut self, i: usize, f: f64);
}

/// The one diagonal balancing kernel of the workspace (Parlett-Reinsch / LAPACK `gebal`, scaling step only).
///
/// For each coordinate `i` in turn, when [`power_of_two_factor`] finds a power of two `f` that equalizes the
/// column and row norms, it is applied. Sweeps repeat until one changes nothing or `max_sweeps` is reached;
/// the number of sweeps is returned.
///
/// Every balancer here is this loop over a different structure: the dense matrix
/// ([`crate::poly::balance_in_place`]), a companion matrix (`O(n)` per sweep), the state coordinates of
/// `[[A, B], [C, 0]]` ([`balance_abc`]) and the symplectic scaling `diag(d, 1/d)` of a Hamiltonian (the
/// Riccati solvers).
pub(crate) fn diagonal_balance<S: DiagonalScaling>(m: &mut S, max_sweeps: usize) -> usize {
    let mut sweeps = 0;
    while sweeps < max_sweeps {
        sweeps += 1;
        let mut changed = false;
        for i in 0..m.coordinates() {
            let (col, row) = m.norms(i);
            if col == 0.0 || row == 0.0 {
                continue;
            }
            if let Some(f) = power_of_two_factor(col, row) {
                changed = true;
                m.scale(i, f);
            }
        }
        if !changed {
            break;
        }
    }
    sweeps
}

/// `[[A, B], [C, 0]]` with only the state coordinates scalable.
struct StateBlocks {
    a: Mat,
    b: Mat,
    c: Mat,
    t: Vec<f64>,
}

impl DiagonalScaling for StateBlocks {
    fn coordinates(&self) -> usize {
        self.a.nrows()
    }
    fn norms(&self, i: usize) -> (f64, f64) {
        let n = self.a.nrows();
        let mut col: f64 = (0..self.c.nrows()).map(|k| self.c[(k, i)].abs()).sum();
        let mut row: f64 = (0..self.b.ncols()).map(|k| self.b[(i, k)].abs()).sum();
        for j in (0..n).filter(|&j| j != i) {
            col += self.a[(j, i)].abs();
            row += self.a[(i, j)].abs();
        }
        (col, row)
    }
    fn scale(&mut self, i: usize, f: f64) {
        // z_i = x_i / f: row i of A and B divided by f, column i of A and C multiplied by f.
        self.t[i] *= f;
        for j in 0..self.a.nrows() {
            self.a[(i, j)] /= f;
            self.a[(j, i)] *= f;
        }
        for k in 0..self.b.ncols() {
            self.b[(i, k)] /= f;
        }
        for k in 0..self.c.nrows() {
            self.c[(k, i)] *= f;
        }
    }
}

/// Diagonal power-of-two scaling of a matrix `[[A, B], [C, 0]]` that balances only the state coordinates.
/// Returns `t` with the scaled blocks `T^-1 A T`, `T^-1 B`, `C T`.
pub fn balance_abc(a: &Mat, b: &Mat, c: &Mat) -> Vec<f64> {
    let mut m = StateBlocks {
        a: a.clone(),
        b: b.clone(),
        c: c.clone(),
        t: vec![1.0; a.nrows()],
    };
    diagonal_balance(&mut m, 200);
    m.t
}

/// Applies a diagonal state scaling `x = T z`: returns `(T^-1 A T, T^-1 B, C T, D)`.
pub fn apply_scaling(sys: &Ss, t: &[f64]) -> Result<Ss> {
    let n = sys.n_states();
    if t.len() != n {
        return Err(crate::LtiError::dim("scaling vector", n, t.len()));
    }
    if let Some((i, v)) = t.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v != 0.0)) {
        return Err(crate::LtiError::invalid(
            format!("scaling[{i}]"),
            format!("state scale must be finite and nonzero, got {v}"),
        ));
    }
    let a = Mat::from_fn(n, n, |i, j| sys.a()[(i, j)] * t[j] / t[i]);
    let b = Mat::from_fn(n, sys.n_inputs(), |i, j| sys.b()[(i, j)] / t[i]);
    let c = Mat::from_fn(sys.n_outputs(), n, |i, j| sys.c()[(i, j)] * t[j]);
    Ss::with_domain(a, b, c, sys.d().clone(), sys.domain())
}

/// Frobenius norm of `[A B; C 0]`.
pub fn abc_norm(sys: &Ss) -> f64 {
    let a = linalg::norm_fro(sys.a());
    let b = linalg::norm_fro(sys.b());
    let c = linalg::norm_fro(sys.c());
    (a * a + b * b + c * c).sqrt()
}

/// 2-norm condition number of the eigenvector matrix of `a` with unit-norm columns (`inf` if singular,
/// 1 for an empty matrix).
pub fn eigvec_cond(a: &Mat) -> Result<f64> {
    if a.nrows() == 0 {
        return Ok(1.0);
    }
    let (_, v) = linalg::eigen(a)?;
    let sv = v
        .singular_values()
        .map_err(|e| crate::LtiError::LinAlg(format!("singular values of eigenvectors: {e:?}")))?;
    let max = sv.first().copied().unwrap_or(0.0);
    let min = sv.last().copied().unwrap_or(0.0);
    Ok(if min > 0.0 { max / min } else { f64::INFINITY })
}

/// The scaled model of [`ssbal`] alone, without the eigenvector condition numbers (which cost two
/// eigendecompositions): for callers that only want a well-scaled realization.
pub fn ssbal_model(sys: &Ss) -> Result<Ss> {
    apply_scaling(sys, &balance_abc(sys.a(), sys.b(), sys.c()))
}

/// Balances the state coordinates of a model (MATLAB `ssbal`): see the module documentation.
pub fn ssbal(sys: &Ss) -> Result<ScaledSs> {
    let t = balance_abc(sys.a(), sys.b(), sys.c());
    let scaled = apply_scaling(sys, &t)?;
    Ok(ScaledSs {
        norm_before: abc_norm(sys),
        norm_after: abc_norm(&scaled),
        cond_before: eigvec_cond(sys.a())?,
        cond_after: eigvec_cond(scaled.a())?,
        sys: scaled,
        scaling: t,
    })
}
