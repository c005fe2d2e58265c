//! Invariant zeros of a state-space model.
//!
//! The invariant zeros of `(A, B, C, D)` are the finite values `s` where the Rosenbrock system pencil
//!
//! ```text
//!     P(s) = [ A - s I   B ]
//!            [   C       D ]        ((n + p) x (n + m))
//! ```
//!
//! loses rank below its normal rank. For a square, regular pencil they are its finite generalized eigenvalues;
//! for `m != p` (or a singular square pencil) the pencil is first reduced, by orthogonal transformations that
//! preserve the zeros, to a square regular pencil `s B_f - A_f`: the algorithm of A. Emami-Naeini and
//! P. Van Dooren, "Computation of zeros of linear multivariable systems", Automatica 18(4), 1982, 415-430:
//!
//! 1. `REDUCE(A, B, C, D)`: compress the rows of `D` (SVD `D = U S V^T`, apply `U^T` to `[C D]`) into a full
//!    row rank part `D_1` (rank `sigma`) and zero rows with `C_2`; compress the columns of `C_2` (SVD, rank
//!    `rho`) to `[0, C_22]`. Since `C_22` has full column rank, the columns of the last `rho` states can be
//!    removed together with `rho` rows (unimodular row operations), and the state equations of those states
//!    become outputs: the new system is `(A_11, B_1, [A_21; C_1], [B_2; D_1])` of order `nu = n - rho`.
//!    Repeat until `D` has full row rank. The zeros are unchanged at each step.
//! 2. Apply `REDUCE` to the dual system `(A^T, C^T, B^T, D^T)` so that `D` is also of full column rank.
//! 3. Compress the columns of `[C, D]` to `[0, D_f]` by an orthogonal `W`; then
//!    `A_f = ([A B] W)_{1:nf, 1:nf}`, `B_f = ([I 0] W)_{1:nf, 1:nf}` and the zeros are the generalized
//!    eigenvalues of `(A_f, B_f)` (QZ), all finite up to rounding.
//!
//! Rank decisions use singular values against `10 eps ||[A B; C D]||_F` (after a diagonal state scaling,
//! [`crate::balance::balance_abc`], which leaves the zeros unchanged). Compared with SLICOT `AB08ND` (which uses
//! rank-revealing QR) the reduction is the same; only the rank-revealing factorization differs.

use crate::balance;
use crate::error::Result;
use crate::linalg::{self, Mat};
use crate::{Ss, C64};

struct Sys {
    a: Mat,
    b: Mat,
    c: Mat,
    d: Mat,
}

fn count_above(s: &[f64], tol: f64) -> usize {
    s.iter().filter(|&&x| x > tol).count()
}

/// Reverses the column order of a matrix.
fn reverse_cols(v: &Mat) -> Mat {
    let c = v.ncols();
    Mat::from_fn(v.nrows(), c, |i, j| v[(i, c - 1 - j)])
}

/// `REDUCE` of Emami-Naeini and Van Dooren: returns a system with the same zeros whose `D` has full row rank,
/// or `None` when the system has no zeros at all.
fn reduce(mut s: Sys, tol: f64) -> Result<Option<Sys>> {
    loop {
        let n = s.a.nrows();
        if n == 0 {
            return Ok(Some(s));
        }
        let p = s.d.nrows();
        // Row compression of D.
        let (u, sv, _) = linalg::svd_full(&s.d)?;
        let ut = linalg::transpose(&u);
        let d = &ut * &s.d;
        let c = &ut * &s.c;
        let sigma = count_above(&sv, tol);
        let cbar = linalg::sub(&c, 0, sigma, 0, n);
        let dbar = linalg::sub(&d, 0, sigma, 0, d.ncols());
        if sigma == p {
            return Ok(Some(Sys {
                a: s.a,
                b: s.b,
                c: cbar,
                d: dbar,
            }));
        }
        let ctilde = linalg::sub(&c, sigma, p, 0, n);
        if ctilde.nrows() == 1 {
            // One row (every SISO step): a Householder reflection H with C~ H = [0, .., 0, alpha] compresses it
            // in O(n^2), where the full SVD and the products V^T A V would cost O(n^3) per removed state (O(n^4)
            // for a high relative degree such as 1/den(s) of degree 500).
            let cnorm = linalg::norm_fro(&ctilde);
            if !(cnorm > tol) {
                return Ok(Some(Sys {
                    a: s.a,
                    b: s.b,
                    c: cbar,
                    d: dbar,
                }));
            }
            let nu = n - 1;
            if nu == 0 {
                return Ok(None);
            }
            let alpha = if ctilde[(0, n - 1)] > 0.0 { -cnorm } else { cnorm };
            let mut v: Vec<f64> = (0..n).map(|j| ctilde[(0, j)]).collect();
            v[n - 1] -= alpha;
            let vv: f64 = v.iter().map(|x| x * x).sum();
            let beta = if vv > 0.0 { 2.0 / vv } else { 0.0 };
            let m = s.b.ncols();
            // H A H, H B, Cbar H with H = I - beta v v^T, by rank-one updates.
            let reflect_rows = |x: &Mat| -> Mat {
                let cols = x.ncols();
                let w: Vec<f64> = (0..cols).map(|j| (0..n).map(|i| v[i] * x[(i, j)]).sum()).collect();
                Mat::from_fn(n, cols, |i, j| x[(i, j)] - beta * v[i] * w[j])
            };
            let reflect_cols = |x: &Mat| -> Mat {
                let rows = x.nrows();
                let w: Vec<f64> = (0..rows).map(|i| (0..n).map(|j| x[(i, j)] * v[j]).sum()).collect();
                Mat::from_fn(rows, n, |i, j| x[(i, j)] - beta * w[i] * v[j])
            };
            let ha = reflect_cols(&reflect_rows(&s.a));
            let hb = reflect_rows(&s.b);
            let ch = reflect_cols(&cbar);
            let cols = n + m;
            let sigma_rows = cbar.nrows();
            let rows = n + sigma_rows;
            // [H A H, H B; Cbar H, Dbar]: keep the first nu states; the last state's equation becomes an output.
            let mm = Mat::from_fn(rows, cols, |i, j| match (i < n, j < n) {
                (true, true) => ha[(i, j)],
                (true, false) => hb[(i, j - n)],
                (false, true) => ch[(i - n, j)],
                (false, false) => dbar[(i - n, j - n)],
            });
            s = Sys {
                a: linalg::sub(&mm, 0, nu, 0, nu),
                b: linalg::sub(&mm, 0, nu, n, cols),
                c: linalg::sub(&mm, nu, rows, 0, nu),
                d: linalg::sub(&mm, nu, rows, n, cols),
            };
            continue;
        }
        // Column compression of C~: C~ V = [0, C22] with C22 of full column rank rho.
        let (_, sv2, v2) = linalg::svd_full(&ctilde)?;
        let rho = count_above(&sv2, tol);
        if rho == 0 {
            return Ok(Some(Sys {
                a: s.a,
                b: s.b,
                c: cbar,
                d: dbar,
            }));
        }
        let nu = n - rho;
        if nu == 0 {
            return Ok(None);
        }
        let v = reverse_cols(&v2);
        let vt = linalg::transpose(&v);
        let m = s.b.ncols();
        let top = linalg::hcat(&(&(&vt * &s.a) * &v), &(&vt * &s.b));
        let bottom = linalg::hcat(&(&cbar * &v), &dbar);
        let mm = linalg::vcat(&top, &bottom);
        let rows = mm.nrows();
        let cols = n + m;
        s = Sys {
            a: linalg::sub(&mm, 0, nu, 0, nu),
            b: linalg::sub(&mm, 0, nu, n, cols),
            c: linalg::sub(&mm, nu, rows, 0, nu),
            d: linalg::sub(&mm, nu, rows, n, cols),
        };
    }
}

/// Invariant zeros of a state-space model (finite generalized eigenvalues of the reduced Rosenbrock pencil);
/// see the module documentation. Complex zeros come in exact conjugate pairs. A model without states has no
/// zeros.
pub fn zeros(sys: &Ss) -> Result<Vec<C64>> {
    let n = sys.n_states();
    if n == 0 {
        return Ok(vec![]);
    }
    let t = balance::balance_abc(sys.a(), sys.b(), sys.c());
    let scaled = balance::apply_scaling(sys, &t)?;
    let full = linalg::block2(scaled.a(), scaled.b(), scaled.c(), scaled.d());
    let tol = 10.0 * f64::EPSILON * linalg::norm_fro(&full).max(f64::MIN_POSITIVE);
    let s = Sys {
        a: scaled.a().clone(),
        b: scaled.b().clone(),
        c: scaled.c().clone(),
        d: scaled.d().clone(),
    };
    let Some(r) = reduce(s, tol)? else {
        return Ok(vec![]);
    };
    let dual = Sys {
        a: linalg::transpose(&r.a),
        b: linalg::transpose(&r.c),
        c: linalg::transpose(&r.b),
        d: linalg::transpose(&r.d),
    };
    let Some(rc) = reduce(dual, tol)? else {
        return Ok(vec![]);
    };
    let nf = rc.a.nrows();
    if nf == 0 {
        return Ok(vec![]);
    }
    // Compress the columns of [C D] to [0 Df].
    let cd = linalg::hcat(&rc.c, &rc.d);
    let (_, sv, v) = linalg::svd_full(&cd)?;
    if count_above(&sv, tol) == 0 {
        // No output rows remain: the pencil is [A - sI, B] alone and has full row rank everywhere unless
        // B is empty; then the zeros are the eigenvalues of A.
        if rc.b.ncols() == 0 {
            let mut e = linalg::eigenvalues(&rc.a)?;
            crate::poly::pair_conjugates(&mut e);
            return Ok(e);
        }
        return Ok(vec![]);
    }
    let w = reverse_cols(&v);
    let ab = linalg::hcat(&rc.a, &rc.b);
    let i0 = linalg::hcat(&linalg::eye(nf), &Mat::zeros(nf, rc.b.ncols()));
    let af = linalg::sub(&(&ab * &w), 0, nf, 0, nf);
    let bf = linalg::sub(&(&i0 * &w), 0, nf, 0, nf);
    let scale = linalg::norm_fro(&af).max(f64::MIN_POSITIVE);
    // After the reductions B_f is invertible for a regular pencil without infinite zeros left; then the
    // standard eigenproblem of B_f^-1 A_f is as accurate and cheaper. Otherwise QZ.
    if let Ok((bi, rc)) = linalg::inverse_with_rcond(&bf) {
        if rc > 1e-8 {
            let mut e = linalg::eigenvalues(&(&bi * &af))?;
            crate::poly::pair_conjugates(&mut e);
            sort_zeros(&mut e);
            return Ok(e);
        }
    }
    let pairs = linalg::generalized_eigenvalues(&af, &bf)?;
    let mut out: Vec<C64> = pairs
        .into_iter()
        .filter_map(|(al, be)| {
            let (na, nb) = (al.norm(), be.norm());
            if nb == 0.0 || na > 1e13 * scale * nb {
                None
            } else {
                Some(al / be)
            }
        })
        .filter(|z| z.re.is_finite() && z.im.is_finite())
        .collect();
    crate::poly::pair_conjugates(&mut out);
    sort_zeros(&mut out);
    Ok(out)
}

fn sort_zeros(z: &mut [C64]) {
    z.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
}
