//! Real polynomials in descending powers (MATLAB's convention: `[1, 2, 3]` is `s^2 + 2 s + 3`).
//!
//! Roots are the eigenvalues of the balanced companion matrix (Edelman and Murakami, 1995: the companion
//! eigenvalues are backward stable once balanced), found by the Francis double-shift QR iteration on that
//! Hessenberg matrix, each polished by Newton's method on the original
//! coefficients, accepting a step only if it lowers `|p(r)|`. Conjugate pairs are made exactly conjugate.

use crate::error::{check_finite, LtiError, Result};
use crate::linalg::{self, Mat};
use crate::C64;

/// Removes leading (highest-power) zeros; the zero polynomial becomes `[0.0]`.
pub fn trim(p: &[f64]) -> Vec<f64> {
    match p.iter().position(|&c| c != 0.0) {
        Some(i) => p[i..].to_vec(),
        None => vec![0.0],
    }
}

/// Degree after trimming (the zero polynomial has degree 0).
pub fn degree(p: &[f64]) -> usize {
    trim(p).len() - 1
}

/// Whether every coefficient is zero.
pub fn is_zero(p: &[f64]) -> bool {
    p.iter().all(|&c| c == 0.0)
}

/// Evaluates at a real point (Horner).
pub fn eval(p: &[f64], x: f64) -> f64 {
    p.iter().fold(0.0, |acc, &c| acc * x + c)
}

/// Evaluates at a complex point (Horner).
pub fn eval_c(p: &[f64], x: C64) -> C64 {
    p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * x + c)
}

/// Product of two polynomials.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return vec![0.0];
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Sum of two polynomials (aligned at the constant term).
pub fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (i, &x) in a.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    for (i, &x) in b.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    out
}

/// `a - b`.
pub fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    add(a, &scale(b, -1.0))
}

/// Scales every coefficient.
pub fn scale(a: &[f64], s: f64) -> Vec<f64> {
    a.iter().map(|&c| c * s).collect()
}

/// Derivative.
pub fn deriv(p: &[f64]) -> Vec<f64> {
    let n = p.len();
    if n <= 1 {
        return vec![0.0];
    }
    p[..n - 1]
        .iter()
        .enumerate()
        .map(|(i, &c)| c * (n - 1 - i) as f64)
        .collect()
}

/// Monic polynomial with the given roots; complex roots must come in conjugate pairs for a real result
/// (the imaginary parts of the product are dropped).
pub fn from_roots(roots: &[C64]) -> Vec<f64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (i, &x) in c.iter().enumerate() {
            next[i] += x;
            next[i + 1] -= x * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// Parlett-Reinsch balancing of a square matrix in place by powers of two (LAPACK `gebal`, scaling only).
/// Returns the diagonal scaling `d` such that the balanced matrix is `D^-1 A D`.
pub fn balance_in_place(a: &mut Mat) -> Vec<f64> {
    let n = a.nrows();
    let mut flat: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
    let d = balance_flat(&mut flat, n);
    for k in 0..n * n {
        a[(k / n, k % n)] = flat[k];
    }
    d
}

/// A dense row-major `n x n` matrix as a [`crate::balance::DiagonalScaling`].
struct DenseSquare<'a> {
    a: &'a mut [f64],
    n: usize,
    d: Vec<f64>,
}

impl crate::balance::DiagonalScaling for DenseSquare<'_> {
    fn coordinates(&self) -> usize {
        self.n
    }
    fn norms(&self, i: usize) -> (f64, f64) {
        let n = self.n;
        (0..n).filter(|&j| j != i).fold((0.0, 0.0), |(c, r), j| {
            (c + self.a[j * n + i].abs(), r + self.a[i * n + j].abs())
        })
    }
    fn scale(&mut self, i: usize, f: f64) {
        let n = self.n;
        self.d[i] *= f;
        for j in 0..n {
            self.a[i * n + j] /= f;
        }
        for j in 0..n {
            self.a[j * n + i] *= f;
        }
    }
}

/// [`balance_in_place`] on a row-major `n x n` slice.
pub(crate) fn balance_flat(a: &mut [f64], n: usize) -> Vec<f64> {
    let mut m = DenseSquare { a, n, d: vec![1.0; n] };
    crate::balance::diagonal_balance(&mut m, 100);
    m.d
}

/// A companion matrix (first row and unit subdiagonal, row-major): a diagonal similarity keeps that sparsity,
/// so each row and column sum has at most two terms (the first row's `n - 1`), and a sweep costs `O(n)`
/// instead of `O(n^2)`. Same sums in the same order, so the same scaling as [`balance_flat`].
struct Companion<'a> {
    a: &'a mut [f64],
    n: usize,
}

impl crate::balance::DiagonalScaling for Companion<'_> {
    fn coordinates(&self) -> usize {
        self.n
    }
    fn norms(&self, i: usize) -> (f64, f64) {
        let (a, n) = (&*self.a, self.n);
        let below = if i + 1 < n { a[(i + 1) * n + i].abs() } else { 0.0 };
        if i == 0 {
            (below, a[1..n].iter().map(|v| v.abs()).sum::<f64>())
        } else {
            (a[i].abs() + below, a[i * n + i - 1].abs())
        }
    }
    fn scale(&mut self, i: usize, f: f64) {
        let (a, n) = (&mut *self.a, self.n);
        // row i / f, column i * f (the diagonal entry a[0][0] is left as it is)
        if i == 0 {
            a[1..n].iter_mut().for_each(|v| *v /= f);
        } else {
            a[i * n + i - 1] /= f;
            a[i] *= f;
        }
        if i + 1 < n {
            a[(i + 1) * n + i] *= f;
        }
    }
}

/// [`balance_flat`] for a companion matrix, in `O(n)` per sweep.
fn balance_companion(a: &mut [f64], n: usize) {
    crate::balance::diagonal_balance(&mut Companion { a, n }, 100);
}

/// Roots of a polynomial (descending coefficients). Leading zeros are ignored; trailing zeros give exact zero
/// roots. Errors on non-finite coefficients.
pub fn roots(p: &[f64]) -> Result<Vec<C64>> {
    let (core, mut out, mut r) = match companion_roots(p)? {
        Some(x) => x,
        None => return Ok(vec![]),
    };
    let dp = deriv(&core);
    // Newton-polish only isolated roots (no other root within 5 % relative): in a cluster of a multiple root the eigenvalues are spread
    // symmetrically (by ~eps^(1/k)) around the true root, which keeps the elementary symmetric functions (the
    // coefficients) accurate; polishing one member of the cluster would break that symmetry.
    let orig = r.clone();
    for (i, z) in r.iter_mut().enumerate() {
        let clustered = orig
            .iter()
            .enumerate()
            .any(|(j, w)| j != i && (*w - orig[i]).norm_sqr() <= 0.0025 * orig[i].norm_sqr().max(w.norm_sqr()));
        if !clustered {
            *z = polish(&core, &dp, *z);
        }
    }
    pair_conjugates(&mut r);
    r.sort_by(|a, b| {
        b.norm_sqr()
            .partial_cmp(&a.norm_sqr())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.im.partial_cmp(&b.im).unwrap_or(std::cmp::Ordering::Equal))
    });
    out.extend(r);
    Ok(out)
}

/// Roots as the eigenvalues of the balanced companion matrix, unsorted, Newton-polished only where
/// `select(root, largest root modulus)` says so (for callers that need some roots accurately, as the margin
/// routines need the real positive ones).
pub(crate) fn roots_selected(p: &[f64], select: &dyn Fn(C64, f64) -> bool) -> Result<Vec<C64>> {
    Ok(match companion_roots(p)? {
        Some((core, mut out, r)) => {
            let dp = deriv(&core);
            let big = r.iter().fold(0.0f64, |m, z| m.max(z.norm_sqr())).sqrt();
            out.extend(r.into_iter().map(|z| match (select(z, big), z.im == 0.0) {
                (false, _) => z,
                (true, true) => C64::new(polish_real(&core, z.re), 0.0),
                (true, false) => polish(&core, &dp, z),
            }));
            out
        }
        None => vec![],
    })
}

/// The trimmed polynomial without its zero roots, those zero roots, and the eigenvalues of its balanced
/// companion matrix; `None` for a constant.
fn companion_roots(p: &[f64]) -> Result<Option<(Vec<f64>, Vec<C64>, Vec<C64>)>> {
    check_finite("polynomial coefficient", p)?;
    let p = trim(p);
    if p.len() <= 1 {
        return Ok(None);
    }
    // Exact zero roots from trailing zeros.
    let nz = p.iter().rev().take_while(|&&c| c == 0.0).count();
    let core = p[..p.len() - nz].to_vec();
    let out: Vec<C64> = vec![C64::new(0.0, 0.0); nz];
    let n = core.len() - 1;
    if n == 0 {
        return Ok(Some((core, out, vec![])));
    }
    if n == 1 {
        let r = vec![C64::new(-core[1] / core[0], 0.0)];
        return Ok(Some((core, out, r)));
    }
    let lead = core[0];
    let mut comp = vec![0.0; n * n];
    for j in 0..n {
        comp[j] = -core[j + 1] / lead;
    }
    for i in 1..n {
        comp[i * n + i - 1] = 1.0;
    }
    balance_companion(&mut comp, n);
    // The balanced companion matrix is still upper Hessenberg: the Francis QR iteration applies directly;
    // the general solver is the fallback if it does not converge.
    let r = match crate::hqr::hessenberg_eigenvalues(&comp, n) {
        Some(r) => r,
        None => linalg::eigenvalues(&Mat::from_fn(n, n, |i, j| comp[i * n + j]))?,
    };
    Ok(Some((core, out, r)))
}

/// [`polish`] for a real root, in real arithmetic (value and derivative in one Horner pass).
fn polish_real(p: &[f64], mut x: f64) -> f64 {
    let eval2 = |x: f64| {
        let (mut v, mut d) = (0.0, 0.0);
        for &c in p {
            d = d * x + v;
            v = v * x + c;
        }
        (v, d)
    };
    let (mut v, mut d) = eval2(x);
    for _ in 0..8 {
        if d == 0.0 || v == 0.0 || !v.is_finite() {
            break;
        }
        let cand = x - v / d;
        let (vc, dc) = eval2(cand);
        if vc.is_finite() && vc.abs() < v.abs() {
            x = cand;
            v = vc;
            d = dc;
        } else {
            break;
        }
    }
    x
}

/// Newton polishing: up to 8 steps, each accepted only when it lowers `|p(z)|`.
fn polish(p: &[f64], dp: &[f64], mut z: C64) -> C64 {
    let mut pz = eval_c(p, z);
    let mut fz = pz.norm_sqr();
    if !fz.is_finite() {
        return z;
    }
    for _ in 0..8 {
        let d = eval_c(dp, z);
        if d.norm_sqr() == 0.0 || fz == 0.0 {
            break;
        }
        let cand = z - pz / d;
        let pc = eval_c(p, cand);
        let fc = pc.norm_sqr();
        if fc.is_finite() && fc < fz {
            z = cand;
            fz = fc;
            pz = pc;
        } else {
            break;
        }
    }
    z
}

/// Makes nearly conjugate pairs exactly conjugate and snaps tiny imaginary parts of isolated roots to zero.
pub fn pair_conjugates(r: &mut [C64]) {
    let n = r.len();
    let mut used = vec![false; n];
    for i in 0..n {
        if used[i] {
            continue;
        }
        let scale = r[i].norm().max(f64::MIN_POSITIVE);
        if r[i].im.abs() <= 1e-12 * scale {
            // A real root unless a partner claims it below.
            let mut partner = None;
            for j in (i + 1)..n {
                if !used[j] && (r[j] - r[i].conj()).norm() <= 1e-12 * scale && r[j].im.abs() > 0.0 {
                    partner = Some(j);
                    break;
                }
            }
            if partner.is_none() {
                r[i].im = 0.0;
                used[i] = true;
                continue;
            }
        }
        let mut best = None;
        let mut best_d = f64::INFINITY;
        for j in (i + 1)..n {
            if used[j] {
                continue;
            }
            let d = (r[j] - r[i].conj()).norm();
            if d < best_d {
                best_d = d;
                best = Some(j);
            }
        }
        used[i] = true;
        if let Some(j) = best {
            if best_d <= 1e-6 * scale && r[i].im.abs() > 1e-12 * scale {
                let re = 0.5 * (r[i].re + r[j].re);
                let im = 0.5 * (r[i].im.abs() + r[j].im.abs());
                r[i] = C64::new(re, im);
                r[j] = C64::new(re, -im);
                used[j] = true;
            }
        }
    }
}

/// Validates a coefficient vector: non-empty, finite.
pub fn validate(what: &str, p: &[f64]) -> Result<()> {
    if p.is_empty() {
        return Err(LtiError::invalid(what, "polynomial has no coefficients"));
    }
    check_finite(what, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn companion_balancing_equals_the_dense_balancing() {
        // coefficients spanning many decades, as the thesis' tf71 (1e-6 .. 1e15)
        let polys: [&[f64]; 4] = [
            &[1.0, 0.6, 0.28, 0.08, 0.02, 0.002, 9e-6, 1.5e-6],
            &[1e-6, 3.0, 1e9, 2.0, 1e15],
            &[2.0, -3.0, 0.5, 7.0, -1e-3, 4e4],
            &[1.0, 0.0, 0.0, 1e-12],
        ];
        for p in polys {
            let n = p.len() - 1;
            let mut comp = vec![0.0; n * n];
            for j in 0..n {
                comp[j] = -p[j + 1] / p[0];
            }
            for i in 1..n {
                comp[i * n + i - 1] = 1.0;
            }
            let mut dense = comp.clone();
            balance_flat(&mut dense, n);
            balance_companion(&mut comp, n);
            assert_eq!(comp, dense, "{p:?}");
        }
    }
}
