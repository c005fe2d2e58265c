//! Eigenvalues of a small real upper Hessenberg matrix by the Francis double-shift QR iteration
//! (EISPACK `hqr`: Martin, Peters and Wilkinson, "The QR algorithm for real Hessenberg matrices",
//! Numer. Math. 14, 1970; Golub and Van Loan, *Matrix Computations*, 4th ed., alg. 7.5.2).
//!
//! Used for the companion matrices of [`crate::poly::roots`], which are Hessenberg already: for them this
//! is several times faster than a general dense eigensolver (no reduction, no allocation beyond the working
//! copy), and as backward stable (the iteration is a sequence of orthogonal similarity transformations).
//! Deflation: a subdiagonal entry is set to zero once `|h_{l,l-1}| + s == s` with
//! `s = |h_{l-1,l-1}| + |h_{l,l}|`; exceptional shifts after 10, 20, ... iterations without deflation.

use crate::C64;

/// Largest order handled here; larger matrices go to the general solver.
const MAX_ORDER: usize = 31;

/// Eigenvalues of the `n x n` upper Hessenberg matrix `h` (row-major, entries below the subdiagonal ignored).
/// `None` when an eigenvalue has not converged after 60 iterations, or `n > 31` (the caller then uses a
/// general solver).
pub(crate) fn hessenberg_eigenvalues(h: &[f64], n: usize) -> Option<Vec<C64>> {
    if n == 0 {
        return Some(vec![]);
    }
    if n > MAX_ORDER {
        return None;
    }
    // Working storage sized for the order (zeroing the larger array costs more than small solves take).
    if n < 16 {
        hqr::<16, 256>(h, n)
    } else {
        hqr::<32, 1024>(h, n)
    }
}

/// The iteration in a fixed `LD x LD` array (`SZ = LD^2`, a power of two), 1-based as in the published
/// algorithm: the masked index is provably in bounds, so the inner loops carry no bounds checks.
fn hqr<const LD: usize, const SZ: usize>(h: &[f64], n: usize) -> Option<Vec<C64>> {
    let mut a = [0.0f64; SZ];
    let idx = |i: usize, j: usize| (i * LD + j) & (SZ - 1);
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            a[idx(i + 1, j + 1)] = h[i * n + j];
        }
    }
    let mut wr = [0.0f64; LD];
    let mut wi = [0.0f64; LD];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in (i.max(2) - 1)..=n {
            anorm += a[idx(i, j)].abs();
        }
    }
    if !anorm.is_finite() {
        return None;
    }
    let mut nn = n;
    let mut t = 0.0;
    while nn >= 1 {
        let mut its = 0;
        loop {
            // Look for a single small subdiagonal element.
            let mut l = nn;
            while l >= 2 {
                let mut s = a[idx(l - 1, l - 1)].abs() + a[idx(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[idx(l, l - 1)].abs() + s == s {
                    a[idx(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[idx(nn, nn)];
            if l == nn {
                // One root found.
                wr[nn % LD] = x + t;
                wi[nn % LD] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[idx(nn - 1, nn - 1)];
            let mut w = a[idx(nn, nn - 1)] * a[idx(nn - 1, nn)];
            if l == nn - 1 {
                // Two roots found.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + z.copysign(p);
                    wr[(nn - 1) % LD] = x + z;
                    wr[nn % LD] = x + z;
                    if z != 0.0 {
                        wr[nn % LD] = x - w / z;
                    }
                    wi[(nn - 1) % LD] = 0.0;
                    wi[nn % LD] = 0.0;
                } else {
                    wr[(nn - 1) % LD] = x + p;
                    wr[nn % LD] = x + p;
                    wi[(nn - 1) % LD] = -z;
                    wi[nn % LD] = z;
                }
                nn -= 2;
                break;
            }
            if its == 60 {
                return None;
            }
            if its > 0 && its % 10 == 0 {
                // Exceptional shift.
                t += x;
                for i in 1..=nn {
                    a[idx(i, i)] -= x;
                }
                let s = a[idx(nn, nn - 1)].abs() + a[idx(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Look for two consecutive small subdiagonal elements.
            let mut m = nn - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[idx(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
                q = a[idx(m + 1, m + 1)] - z - rr - ss;
                r = a[idx(m + 2, m + 1)];
                let inv_s = 1.0 / (p.abs() + q.abs() + r.abs());
                p *= inv_s;
                q *= inv_s;
                r *= inv_s;
                if m == l {
                    break;
                }
                let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in (m + 2)..=nn {
                a[idx(i, i - 2)] = 0.0;
                if i != m + 2 {
                    a[idx(i, i - 3)] = 0.0;
                }
            }
            // Double QR step on rows l..nn and columns m..nn.
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a[idx(k, k - 1)];
                    q = a[idx(k + 1, k - 1)];
                    r = if k != nn - 1 { a[idx(k + 2, k - 1)] } else { 0.0 };
                    // EISPACK scales (p, q, r) by x = |p| + |q| + |r| against overflow in the norm; that costs
                    // three divisions on the sweep's critical path, so it is done only where the squares could
                    // overflow or underflow
                    let big = p.abs().max(q.abs()).max(r.abs());
                    x = 1.0;
                    if !(1e-140..=1e140).contains(&big) {
                        x = p.abs() + q.abs() + r.abs();
                        if x != 0.0 {
                            p /= x;
                            q /= x;
                            r /= x;
                        }
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                        }
                    } else {
                        a[idx(k, k - 1)] = -s * x;
                    }
                    p += s;
                    let inv_s = 1.0 / s;
                    let inv_p = 1.0 / p;
                    x = p * inv_s;
                    y = q * inv_s;
                    let z = r * inv_s;
                    q *= inv_p;
                    r *= inv_p;
                    for j in k..=nn {
                        let mut pp = a[idx(k, j)] + q * a[idx(k + 1, j)];
                        if k != nn - 1 {
                            pp += r * a[idx(k + 2, j)];
                            a[idx(k + 2, j)] -= pp * z;
                        }
                        a[idx(k + 1, j)] -= pp * y;
                        a[idx(k, j)] -= pp * x;
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    for i in l..=mmin {
                        let mut pp = x * a[idx(i, k)] + y * a[idx(i, k + 1)];
                        if k != nn - 1 {
                            pp += z * a[idx(i, k + 2)];
                            a[idx(i, k + 2)] -= pp * r;
                        }
                        a[idx(i, k + 1)] -= pp * q;
                        a[idx(i, k)] -= pp;
                    }
                }
                k += 1;
            }
        }
    }
    let out: Vec<C64> = (1..=n).map(|i| C64::new(wr[i % LD], wi[i % LD])).collect();
    if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(out)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<C64>) -> Vec<C64> {
        v.sort_by(|a, b| a.re.partial_cmp(&b.re).unwrap().then(a.im.partial_cmp(&b.im).unwrap()));
        v
    }

    #[test]
    fn known_spectra() {
        // Triangular: the diagonal.
        let h = [1.0, 2.0, 3.0, 0.0, -4.0, 5.0, 0.0, 0.0, 0.5];
        let e = sorted(hessenberg_eigenvalues(&h, 3).unwrap());
        for (z, r) in e.iter().zip([-4.0, 0.5, 1.0]) {
            assert!((z.re - r).abs() < 1e-14 && z.im == 0.0, "{e:?}");
        }
        // Rotation generator: +-2j.
        let h = [0.0, -2.0, 2.0, 0.0];
        let e = sorted(hessenberg_eigenvalues(&h, 2).unwrap());
        assert!((e[0].im + 2.0).abs() < 1e-15 && (e[1].im - 2.0).abs() < 1e-15 && e[0].re.abs() < 1e-15);
        // Companion matrix of (s+1)(s+2)(s+3)(s^2+s+1) = s^5 + 7 s^4 + 18 s^3 + 23 s^2 + 17 s + 6.
        let c = [7.0, 18.0, 23.0, 17.0, 6.0];
        let mut h = [0.0; 25];
        for j in 0..5 {
            h[j] = -c[j];
        }
        for i in 1..5 {
            h[i * 5 + i - 1] = 1.0;
        }
        let e = sorted(hessenberg_eigenvalues(&h, 5).unwrap());
        let r3 = 3f64.sqrt() / 2.0;
        let want = [
            C64::new(-3.0, 0.0),
            C64::new(-2.0, 0.0),
            C64::new(-1.0, 0.0),
            C64::new(-0.5, -r3),
            C64::new(-0.5, r3),
        ];
        for (z, w) in e.iter().zip(want) {
            assert!((z - w).norm() < 1e-12, "{e:?}");
        }
        assert_eq!(hessenberg_eigenvalues(&[3.0], 1).unwrap(), vec![C64::new(3.0, 0.0)]);
    }
}
