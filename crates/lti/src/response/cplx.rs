//! Small dense complex linear algebra used by the responses: LU with partial pivoting on caller-owned buffers
//! (so that frequency sweeps allocate nothing per frequency).

use crate::C64;

/// Solves `M X = R` in place for a row-major `n x n` complex `m` and row-major `n x k` right-hand sides `r`
/// (overwritten with `X`). Returns `false` if a pivot is exactly zero (singular `M`). `m` is destroyed.
pub(crate) fn solve_in_place(n: usize, m: &mut [C64], k: usize, r: &mut [C64]) -> bool {
    for col in 0..n {
        // Pivot.
        let mut p = col;
        let mut best = m[col * n + col].norm();
        for row in col + 1..n {
            let v = m[row * n + col].norm();
            if v > best {
                best = v;
                p = row;
            }
        }
        if best == 0.0 {
            return false;
        }
        if p != col {
            for j in 0..n {
                m.swap(col * n + j, p * n + j);
            }
            for j in 0..k {
                r.swap(col * k + j, p * k + j);
            }
        }
        let piv = m[col * n + col];
        let inv = C64::new(1.0, 0.0) / piv;
        for row in col + 1..n {
            let f = m[row * n + col] * inv;
            if f == C64::new(0.0, 0.0) {
                continue;
            }
            for j in col + 1..n {
                let v = m[col * n + j];
                m[row * n + j] -= f * v;
            }
            for j in 0..k {
                let v = r[col * k + j];
                r[row * k + j] -= f * v;
            }
        }
    }
    for col in (0..n).rev() {
        let inv = C64::new(1.0, 0.0) / m[col * n + col];
        for j in 0..k {
            let mut s = r[col * k + j];
            for i in col + 1..n {
                s -= m[col * n + i] * r[i * k + j];
            }
            r[col * k + j] = s * inv;
        }
    }
    true
}

/// Inverse of a row-major complex `n x n` matrix, or `None` if singular.
pub(crate) fn inverse(n: usize, m: &[C64]) -> Option<Vec<C64>> {
    let mut a = m.to_vec();
    let mut r = vec![C64::new(0.0, 0.0); n * n];
    for i in 0..n {
        r[i * n + i] = C64::new(1.0, 0.0);
    }
    if solve_in_place(n, &mut a, n, &mut r) && r.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(r)
    } else {
        None
    }
}
