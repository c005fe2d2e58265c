"""Peer timing for the MPC benchmark (docs/benchmarks.md, "MPC"): the QP sequence of one closed-loop run of
crates/control/benches/mpc.rs, solved again by the Python packages of Clarabel (the solver cefas uses, here its
Rust core behind the Python binding) and of OSQP (C, ADMM, warm-started from the previous sample, eps 1e-6 with
polishing: at 1e-9 it needs thousands of iterations on this problem).

The Rust bench writes the sequence (constant P and A, the cones, and each sample's q, b, first move and times):

    CEFAS_MPC_QP_SEQUENCE=/tmp/mpc_qp cargo bench -p cefas-control --bench mpc -- \
        --warm-up-time 1 --measurement-time 3

(writing /tmp/mpc_qp.nc5.json and /tmp/mpc_qp.nc20.json), then:

    tools/.venv/bin/python tools/peers/mpc_bench.py /tmp/mpc_qp.nc5.json [--repeat 3] [--json]

Each solver is set up once (P, A fixed); each sample updates q and b and solves; the time is the wall time of
the update and the solve (time.perf_counter), so the Python side is charged for the solve only, while the Rust
figure it is compared with is the whole Mpc::update (estimator, target, QP vectors, solve). Accuracy: the largest
difference of the first move against the one cefas applied.
"""
import argparse
import json
import time

import clarabel
import numpy as np
import osqp
import scipy.sparse as sp


def csc(d):
    return sp.csc_matrix((np.array(d["nzval"]), np.array(d["rowval"]), np.array(d["colptr"])),
                         shape=(d["nrows"], d["ncols"]))


def clarabel_settings(doc, refine):
    tol = doc["tolerance"]
    st = clarabel.DefaultSettings()
    st.iterative_refinement_enable = refine
    st.verbose = False
    st.presolve_enable = False
    st.input_sparse_dropzeros = False
    st.chordal_decomposition_enable = False
    st.max_iter = doc["max_iter"]
    st.tol_gap_abs = tol
    st.tol_gap_rel = tol
    st.tol_feas = tol
    st.tol_ktratio = min(tol ** 0.5, 1e-6)
    st.max_threads = 1
    return st


def run_clarabel(doc, p, a, samples, nu):
    """As cefas' Mpc does: without iterative refinement unless the sequence says so, and a sample that does not
    end Solved solved again by a second solver set up with refinement."""
    refine = doc.get("iterative_refinement", True)
    cones = []
    if doc["n_equalities"]:
        cones.append(clarabel.ZeroConeT(doc["n_equalities"]))
    if doc["n_inequalities"]:
        cones.append(clarabel.NonnegativeConeT(doc["n_inequalities"]))
    q0 = np.array(samples[0]["q"])
    b0 = np.array(samples[0]["b"])
    solver = clarabel.DefaultSolver(p, q0, a, b0, cones, clarabel_settings(doc, refine))
    refined = None if refine else clarabel.DefaultSolver(p, q0, a, b0, cones, clarabel_settings(doc, True))
    times, errs, iters = [], [], []
    for s in samples:
        q = np.array(s["q"])
        b = np.array(s["b"])
        t0 = time.perf_counter()
        solver.update(q=q, b=b)
        sol = solver.solve()
        n_it = sol.iterations
        if refined is not None and str(sol.status) != "Solved":
            refined.update(q=q, b=b)
            sol = refined.solve()
            n_it += sol.iterations
        times.append(time.perf_counter() - t0)
        x = np.array(sol.x)
        errs.append(float(np.max(np.abs(x[:nu] - np.array(s["u0"])))))
        iters.append(n_it)
    return times, errs, iters


def run_osqp(doc, p, a, samples, nu):
    neq = doc["n_equalities"]
    m = a.shape[0]
    b0 = np.array(samples[0]["b"])
    lo = np.full(m, -np.inf)
    lo[:neq] = b0[:neq]
    solver = osqp.OSQP()
    solver.setup(P=p, q=np.array(samples[0]["q"]), A=a, l=lo, u=b0, verbose=False, eps_abs=1e-6, eps_rel=1e-6,
                 polishing=True, max_iter=20000, warm_starting=True)
    times, errs, iters = [], [], []
    for s in samples:
        q = np.array(s["q"])
        b = np.array(s["b"])
        lo[:neq] = b[:neq]
        t0 = time.perf_counter()
        solver.update(q=q, l=lo, u=b)
        res = solver.solve()
        times.append(time.perf_counter() - t0)
        errs.append(float(np.max(np.abs(res.x[:nu] - np.array(s["u0"])))))
        iters.append(res.info.iter)
    return times, errs, iters


def summary(name, times, errs, iters):
    t = np.array(times)
    return {
        "solver": name,
        "mean_us": 1e6 * float(t.mean()),
        "worst_us": 1e6 * float(t.max()),
        "p99_us": 1e6 * float(np.quantile(t, 0.99)),
        "max_u0_diff": float(max(errs)),
        "mean_iterations": float(np.mean(iters)),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sequence")
    ap.add_argument("--repeat", type=int, default=3, help="passes over the sequence (the best pass is reported)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    with open(args.sequence) as f:
        doc = json.load(f)
    p, a = csc(doc["p"]), csc(doc["a"])
    samples = doc["samples"]
    nu = len(samples[0]["u0"])
    out = {"clarabel_version": clarabel.__version__, "osqp_version": osqp.__version__, "samples": len(samples),
           "rust_update_mean_us": 1e6 * doc["rust_update_mean_s"],
           "rust_update_worst_us": 1e6 * doc["rust_update_worst_s"]}
    for name, fn in (("clarabel", run_clarabel), ("osqp", run_osqp)):
        best = None
        for _ in range(args.repeat):
            s = summary(name, *fn(doc, p, a, samples, nu))
            if best is None or s["mean_us"] < best["mean_us"]:
                best = s
        out[name] = best
    out["ratio_mean_python_clarabel_over_rust"] = out["clarabel"]["mean_us"] / out["rust_update_mean_us"]
    out["ratio_worst_python_clarabel_over_rust"] = out["clarabel"]["worst_us"] / out["rust_update_worst_us"]
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        print(f"rust (cefas Mpc::update, from the sequence file): mean {out['rust_update_mean_us']:.1f} us, "
              f"worst {out['rust_update_worst_us']:.1f} us")
        for name in ("clarabel", "osqp"):
            s = out[name]
            print(f"python {name}: mean {s['mean_us']:.1f} us, p99 {s['p99_us']:.1f} us, worst {s['worst_us']:.1f} us, "
                  f"{s['mean_iterations']:.1f} iterations, max |u0 - u0_cefas| = {s['max_u0_diff']:.2e}")
        print(f"ratio python clarabel / rust: mean {out['ratio_mean_python_clarabel_over_rust']:.2f}, "
              f"worst {out['ratio_worst_python_clarabel_over_rust']:.2f}")


if __name__ == "__main__":
    main()
