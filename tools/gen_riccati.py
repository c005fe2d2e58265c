"""Exports the Riccati benchmark problems for the cefas-lti tests (crates/lti/tests/data/).

Writes
  riccati_scipy_care.json  scipy's own CARE test cases (scipy/linalg/tests/test_solvers.py, class
                           TestSolveContinuousAre: CAREX #1-#20 as scipy builds them) with scipy's per-case
                           decimal demand, known failures, scipy's X and the largest absolute residual entry.
  riccati_scipy_dare.json  scipy's real DARE test cases (TestSolveDiscreteAre cases 3-18; 0-2 are complex) with
                           scipy's absolute tolerances.
  carex.json               the SLICOT CAREX collection (../shared/reference/carex_slicot.json, BB01AD, BSD-3) minus
                           4.4 (n = 421, see riccati_large test), with exact X where known and scipy's X.
  darex.json               the SLICOT DAREX v2 collection (../shared/reference/darex_slicot.json, BB02AD, BSD-3).

Residual figures are recomputed here with scipy/numpy (scipy.linalg.solve_continuous_are / solve_discrete_are of
the installed scipy), absolute: max |Res_ij|, and relative as the reference README: ||Res||_1 / max(1, ||X||_1).
Run: tools/.venv/bin/python tools/gen_riccati.py
"""
import json
import os
import sys

import numpy as np
import scipy
import scipy.linalg as sla
from scipy.linalg.tests.test_solvers import TestSolveContinuousAre, TestSolveDiscreteAre

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "lti", "tests", "data")
REF = os.path.join(os.path.dirname(ROOT), "shared", "reference")


def m2(x):
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return [[float(v) for v in row] for row in x]


def care_res(a, b, q, r, x, s=None):
    a, b, q, r = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (a, b, q, r))
    s = np.zeros_like(b) if s is None else np.asarray(s, float)
    xb = x @ b + s
    res = x @ a + a.T @ x + q - xb @ np.linalg.solve(r, xb.T)
    return res


def dare_res(a, b, q, r, x, s=None):
    a, b, q, r = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (a, b, q, r))
    s = np.zeros_like(b) if s is None else np.asarray(s, float)
    xa, xb = x @ a, x @ b
    res = a.T @ xa - x + q - (a.T @ xb + s) @ np.linalg.solve(r + b.T @ xb, b.T @ xa + s.T)
    return res


def rel1(res, x):
    return float(np.linalg.norm(res, 1) / max(1.0, np.linalg.norm(x, 1)))


def scipy_cases_care():
    out = []
    for j, (a, b, q, r, fail) in enumerate(TestSolveContinuousAre.cases):
        a, b, q, r = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (a, b, q, r))
        if a.shape[0] > 200:
            continue  # carex #20 (n = 421): ignored test `carex_4_4_large` reads the shared reference file
        dec = TestSolveContinuousAre.min_decimal[j]
        entry = {"case": j, "carex": j + 1, "n": a.shape[0], "m": b.shape[1], "a": m2(a), "b": m2(b), "q": m2(q),
                 "r": m2(r), "scipy_known_failure": fail, "min_decimal": dec}
        try:
            x = sla.solve_continuous_are(a, b, q, r)
            res = care_res(a, b, q, r, x)
            entry["scipy_max_abs_residual"] = float(np.max(np.abs(res)))
            entry["scipy_rel_residual"] = rel1(res, x)
            entry["x_scipy"] = m2(x) if a.shape[0] <= 30 else None
            entry["x_scipy_norm_fro"] = float(np.linalg.norm(x))
        except Exception as e:  # noqa: BLE001 - record scipy's failure as data
            entry["scipy_error"] = str(e)
        out.append(entry)
    return out


def scipy_cases_dare():
    out = []
    for j, (a, b, q, r, fail) in enumerate(TestSolveDiscreteAre.cases):
        if any(np.iscomplexobj(np.asarray(v)) for v in (a, b, q, r)):
            continue
        a, b, q, r = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (a, b, q, r))
        tol = TestSolveDiscreteAre.max_tol[j]
        entry = {"case": j, "n": a.shape[0], "m": b.shape[1], "a": m2(a), "b": m2(b), "q": m2(q), "r": m2(r),
                 "scipy_known_failure": fail, "max_tol": tol}
        try:
            x = sla.solve_discrete_are(a, b, q, r)
            res = dare_res(a, b, q, r, x)
            entry["scipy_max_abs_residual"] = float(np.max(np.abs(res)))
            entry["scipy_rel_residual"] = rel1(res, x)
            entry["x_scipy"] = m2(x) if a.shape[0] <= 30 else None
            entry["x_scipy_norm_fro"] = float(np.linalg.norm(x))
        except Exception as e:  # noqa: BLE001
            entry["scipy_error"] = str(e)
        out.append(entry)
    return out


CAREX_TO_SCIPY = {}
for k, sid in enumerate(["1.1", "1.2", "1.3", "1.4", "1.5", "1.6", "2.1", "2.2", "2.3", "2.4", "2.5", "2.6", "2.7",
                         "2.8", "3.1", "3.2", "4.1", "4.2", "4.3", "4.4"]):
    CAREX_TO_SCIPY[sid] = k


def slicot_care():
    src = json.load(open(os.path.join(REF, "carex_slicot.json")))
    out = []
    for e in src["examples"]:
        a, b, r, q = (np.asarray(e[k], float) for k in ("A", "B", "R", "Q"))
        g = np.asarray(e["G"], float)
        k = CAREX_TO_SCIPY.get(e["id"])
        entry = {"id": e["id"], "description": e["description"], "n": e["n"], "m": e["m"], "a": m2(a), "b": m2(b),
                 "r": m2(r), "q": m2(q), "g_norm_fro": float(np.linalg.norm(g)), "x_exact": e.get("X_exact"),
                 "scipy_case": k, "scipy_min_decimal": None if k is None else TestSolveContinuousAre.min_decimal[k],
                 "scipy_known_failure": None if k is None else TestSolveContinuousAre.cases[k][4],
                 "note": e.get("note")}
        try:
            x = sla.solve_continuous_are(a, b, q, r)
            res = care_res(a, b, q, r, x)
            entry["scipy_max_abs_residual"] = float(np.max(np.abs(res)))
            entry["scipy_rel_residual"] = rel1(res, x)
            entry["x_scipy"] = m2(x) if a.shape[0] <= 30 else None
            entry["x_scipy_norm_fro"] = float(np.linalg.norm(x))
            if e.get("X_exact") is not None:
                xe = np.asarray(e["X_exact"], float)
                entry["scipy_rel_err_vs_exact"] = float(np.linalg.norm(x - xe) / max(np.linalg.norm(xe), 1e-300))
        except Exception as ex:  # noqa: BLE001
            entry["scipy_error"] = str(ex)
        out.append(entry)
    return {"source": f"{src['source_repo']} @ {src['commit']} (BB01AD, DEF='D'), {src['license']}",
            "equation": src["equation"], "scipy_version": scipy.__version__,
            "scipy_test_mapping": src["scipy_test_mapping"], "examples": out}


def slicot_dare():
    src = json.load(open(os.path.join(REF, "darex_slicot.json")))
    out = []
    for e in src["examples"]:
        a, b, q, r, s = (np.asarray(e[k], float) for k in ("A", "B", "Q", "R", "S"))
        entry = {"id": e["id"], "description": e["description"], "n": e["n"], "m": e["m"], "a": m2(a), "b": m2(b),
                 "q": m2(q), "r": m2(r), "s": m2(s), "x_exact": e.get("X_exact")}
        if e["id"] == "1.4":
            entry["note"] = "BB02AD's exact X diag(1e5, 1e3, 0) does not satisfy the DARE (X33 = -9.9); not used"
            entry["x_exact"] = None
        try:
            x = sla.solve_discrete_are(a, b, q, r, s=s)
            res = dare_res(a, b, q, r, x, s)
            entry["scipy_max_abs_residual"] = float(np.max(np.abs(res)))
            entry["scipy_rel_residual"] = rel1(res, x)
            entry["x_scipy"] = m2(x) if a.shape[0] <= 30 else None
            entry["x_scipy_norm_fro"] = float(np.linalg.norm(x))
            if entry["x_exact"] is not None:
                xe = np.asarray(entry["x_exact"], float)
                entry["scipy_rel_err_vs_exact"] = float(np.linalg.norm(x - xe) / max(np.linalg.norm(xe), 1e-300))
        except Exception as ex:  # noqa: BLE001
            entry["scipy_error"] = str(ex)
        out.append(entry)
    return {"source": f"{src['source_repo']} @ {src['commit']} (BB02AD, DEF='D'), {src['license']}",
            "equation": src["equation"], "scipy_version": scipy.__version__, "examples": out}


def lyap_cases():
    """Random Lyapunov, Stein and Sylvester problems solved by scipy (solve_continuous_lyapunov,
    solve_discrete_lyapunov, solve_sylvester)."""
    rng = np.random.default_rng(20261212)
    out = []
    for n in (3, 5, 12, 40):
        a = rng.standard_normal((n, n))
        a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(n)
        q = rng.standard_normal((n, n))
        q = q @ q.T
        ad = a / (1.1 * np.max(np.abs(np.linalg.eigvals(a))))
        m = n // 2 + 1
        bs = rng.standard_normal((m, m)) + 3 * np.eye(m)
        c = rng.standard_normal((n, m))
        out.append({"n": n, "a": m2(a), "q": m2(q), "ad": m2(ad), "b_syl": m2(bs), "c_syl": m2(c),
                    # scipy: A X + X A^H = Q  -> ours A X + X A^T + Q = 0 uses -Q
                    "x_lyap": m2(sla.solve_continuous_lyapunov(a, -q)),
                    # scipy: A X A^H - X + Q = 0
                    "x_dlyap": m2(sla.solve_discrete_lyapunov(ad, q)),
                    "x_syl": m2(sla.solve_sylvester(a, bs, c))})
    return out


def dump(name, obj):
    path = os.path.join(OUT, name)
    with open(path, "w") as f:
        json.dump(obj, f, separators=(",", ":"))
    print(f"wrote {path} ({os.path.getsize(path)} bytes)", file=sys.stderr)


def main():
    os.makedirs(OUT, exist_ok=True)
    meta = {"generator": "tools/gen_riccati.py", "scipy_version": scipy.__version__,
            "source": "scipy/linalg/tests/test_solvers.py (installed scipy)"}
    dump("riccati_scipy_care.json", meta | {"cases": scipy_cases_care()})
    dump("riccati_scipy_dare.json", meta | {"cases": scipy_cases_dare()})
    c = slicot_care()
    c["examples"] = [e for e in c["examples"] if e["id"] != "4.4"]
    dump("carex.json", c)
    dump("darex.json", slicot_dare())
    dump("riccati_lyap.json", meta | {"cases": lyap_cases()})


if __name__ == "__main__":
    main()
