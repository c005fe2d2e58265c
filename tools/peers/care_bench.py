"""Peer benchmark for crates/lti/benches/care.rs: scipy.linalg.solve_continuous_are on the same problems.

The problem generator replicates the Rust bench (64-bit LCG, A row by row then B, A shifted by -0.5 sqrt(n) I,
m = max(1, n // 5), Q = I, R = I). Prints, per n, the median time of repeated solves and the residual
||Res||_1 / max(1, ||X||_1).
Run: tools/.venv/bin/python tools/peers/care_bench.py
(On machines where OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are set, unset both for this command only; the script
prints the BLAS kernel threadpoolctl reports.)
"""
import os
import statistics
import time
import timeit

import numpy as np
import scipy
import scipy.linalg as sla

MASK = (1 << 64) - 1


def problem(n):
    m = max(1, n // 5)
    state = 0x2545F4914F6CDD1D ^ n

    def nxt():
        nonlocal state
        state = (state * 6364136223846793005 + 1442695040888963407) & MASK
        return ((state >> 11) / float(1 << 53)) * 2.0 - 1.0

    a = np.array([[nxt() for _ in range(n)] for _ in range(n)])
    a -= 0.5 * np.sqrt(n) * np.eye(n)
    b = np.array([[nxt() for _ in range(m)] for _ in range(n)])
    return a, b, np.eye(n), np.eye(m)


def residual(a, b, q, r, x):
    xb = x @ b
    res = x @ a + a.T @ x + q - xb @ np.linalg.solve(r, xb.T)
    return np.linalg.norm(res, 1) / max(1.0, np.linalg.norm(x, 1))


def main():
    try:
        from threadpoolctl import threadpool_info
        info = [(i.get("internal_api"), i.get("architecture"), i.get("num_threads")) for i in threadpool_info()]
    except Exception:  # noqa: BLE001
        info = "threadpoolctl not installed"
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, BLAS {info}, "
          f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE')}")
    for n in (10, 50, 100, 200):
        a, b, q, r = problem(n)
        x = sla.solve_continuous_are(a, b, q, r)
        reps = 200 if n <= 10 else (20 if n <= 50 else 5)
        ts = []
        for _ in range(reps):
            t0 = time.perf_counter()
            sla.solve_continuous_are(a, b, q, r)
            ts.append(time.perf_counter() - t0)
        print(f"n={n:4d}: median {statistics.median(ts) * 1e3:10.3f} ms over {reps}, residual {residual(a, b, q, r, x):.3e}")
    # The floor under the n = 10 solve: LAPACK's real Schur form (dgees, no ordering) of the 20 x 20 Hamiltonian
    # [[A, -B B^T], [-Q, -A^T]] that crates/lti/benches/care.rs times as schur_hamiltonian_n10.
    from scipy.linalg import lapack
    a, b, q, r = problem(10)
    h = np.asfortranarray(np.block([[a, -b @ b.T], [-q, -a.T]]))
    ts = timeit.repeat(lambda: lapack.dgees(lambda wr, wi: None, h, compute_v=1, sort_t=0, overwrite_a=0),
                       number=2000, repeat=7)
    per = sorted(t / 2000 for t in ts)
    print(f"LAPACK dgees on the n=10 Hamiltonian (20 x 20): median {per[3] * 1e6:.1f} us, min {per[0] * 1e6:.1f} us")


if __name__ == "__main__":
    main()
