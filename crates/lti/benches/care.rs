//! CARE benchmark: `cefas_lti::matrix_eq::care` on the problems of `tools/peers/care_bench.py` (the same
//! deterministic matrices, n = 10, 50, 100, 200, m = max(1, n / 5), Q = I, R = I).
//!
//! Run: `cargo bench -p cefas-lti --bench care`; the residual of each solve is printed before timing
//! (`||Res||_1 / max(1, ||X||_1)`, as the peer script prints for scipy). `schur_hamiltonian_n10` times the real
//! Schur form of the n = 10 problem's Hamiltonian, which the peer script times in LAPACK's `dgees`.

use cefas_lti::linalg::{self, Mat};
use cefas_lti::matrix_eq::{care, real_schur};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// The problem generator shared with the peer script: a 64-bit LCG (Knuth's MMIX constants); entry `k` of the
/// stream is `((state >> 11) / 2^53) * 2 - 1`. A is filled row by row, then B; A is shifted by `-0.5 n^0.5 I`
/// so that it is not far from stable but keeps unstable modes.
pub fn problem(n: usize) -> (Mat, Mat, Mat, Mat) {
    let m = (n / 5).max(1);
    let mut state: u64 = 0x2545_F491_4F6C_DD1D ^ n as u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut a = Mat::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = next();
        }
    }
    let shift = 0.5 * (n as f64).sqrt();
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    let mut b = Mat::zeros(n, m);
    for i in 0..n {
        for j in 0..m {
            b[(i, j)] = next();
        }
    }
    (a, b, linalg::eye(n), linalg::eye(m))
}

fn residual(a: &Mat, b: &Mat, q: &Mat, r: &Mat, x: &Mat) -> f64 {
    let xb = x * b;
    let t = linalg::solve(r, &linalg::transpose(&xb)).unwrap();
    let res = &(&(x * a) + &(linalg::transpose(a) * x)) + &(q - &xb * &t);
    linalg::norm1(&res) / linalg::norm1(x).max(1.0)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("care");
    for n in [10usize, 50, 100, 200] {
        let (a, b, q, r) = problem(n);
        let sol = care(&a, &b, &q, &r, None).expect("care");
        eprintln!(
            "care n={n}: residual {:.3e} (relative {:.3e}), newton steps {}",
            residual(&a, &b, &q, &r, &sol.x),
            sol.residual,
            sol.refinement_steps
        );
        if n >= 100 {
            g.sample_size(10);
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| care(&a, &b, &q, &r, None).unwrap())
        });
    }
    g.finish();
    // The floor under the n = 10 solve: the real Schur form of its 20 x 20 Hamiltonian `[[A, -B B^T], [-I, -A^T]]`
    // (no ordering), the same matrix `tools/peers/care_bench.py` hands to LAPACK's dgees.
    let (a, b, _, _) = problem(10);
    let g = &b * linalg::transpose(&b);
    let h = Mat::from_fn(20, 20, |i, j| match (i < 10, j < 10) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - 10)],
        (false, true) => -f64::from(i - 10 == j),
        (false, false) => -a[(j - 10, i - 10)],
    });
    c.bench_function("schur_hamiltonian_n10", |bch| bch.iter(|| real_schur(&h).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
