"""Golden values for cefas-control's LQR / Kalman designs (crates/control/tests/data/lq_fixtures.json).

For every fixture system of tools/lti_systems.py, realized by python-control (`control.ss`; the matrices are
exported so the Rust tests use the same realization):
  continuous: lqr(A, B, Q=I, R=I), lqe(A, G=I, C, QN=I, RN=I), care(A, B, Q, R) and, sampled with a zero-order
              hold at Ts = 0.1 s (control.sample_system), dlqr / dlqe / dare of the sampled model;
  discrete:   dlqr, dlqe, dare.
lqrd: MATLAB's lqrd is not in python-control; its value here is computed independently with scipy (adaptive
quadrature of the discretized cost, scipy.linalg.solve_discrete_are with the cross term).
lqi: python-control's lqr(..., integral_action=C) (integrator xi' = +C x; cefas uses MATLAB's xi' = r - y, so the
tests flip the sign of the integrator states).
Run: tools/.venv/bin/python tools/gen_lq.py
"""
import json
import os
import sys

import control
import numpy as np
import scipy
import scipy.linalg as sla

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lti_systems import systems  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "control", "tests", "data")


def m2(x):
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return [[float(v) for v in row] for row in x]


def cplx(v):
    return [[float(np.real(z)), float(np.imag(z))] for z in np.atleast_1d(v)]


def realize(entry):
    dt = entry.get("ts")
    if "tf" in entry:
        sys_ = control.ss(control.tf(entry["tf"]["num"], entry["tf"]["den"], dt if dt is not None else 0))
    else:
        s = entry["ss"]
        sys_ = control.ss(s["a"], s["b"], s["c"], s["d"], dt if dt is not None else 0)
    return sys_


def lqrd_scipy(a, b, q, r, ts):
    """Discretized cost by adaptive quadrature of Phi(t)^T W Phi(t) (scipy.integrate.quad_vec, scipy expm); the
    direct Van Loan block exponential loses ~10 % on the stiff actuator models, so it is not used as reference."""
    from scipy.integrate import quad_vec
    n, m = b.shape
    k = n + m
    f = np.zeros((k, k))
    f[:n, :n] = a
    f[:n, n:] = b
    w = sla.block_diag(q, r)
    wd, _ = quad_vec(lambda t: sla.expm(f.T * t) @ w @ sla.expm(f * t), 0.0, ts, epsabs=0.0, epsrel=1e-13)
    wd = (wd + wd.T) / 2
    e = sla.expm(f * ts)
    ad, bd = e[:n, :n], e[:n, n:]
    qd, rd, nd = wd[:n, :n], wd[n:, n:], wd[:n, n:]
    x = sla.solve_discrete_are(ad, bd, qd, rd, s=nd)
    kk = np.linalg.solve(rd + bd.T @ x @ bd, bd.T @ x @ ad + nd.T)
    return kk, x


def care_rel(a, b, q, r, x):
    xb = x @ b
    atx = a.T @ x
    quad = xb @ np.linalg.solve(r, xb.T)
    res = atx + atx.T - quad + q
    return float(np.linalg.norm(res) / (np.linalg.norm(q) + 2 * np.linalg.norm(atx) + np.linalg.norm(quad)))


def dare_rel(a, b, q, r, x):
    xb = x @ b
    atxa = a.T @ x @ a
    quad = (a.T @ xb) @ np.linalg.solve(r + b.T @ xb, xb.T @ a)
    res = atxa - x - quad + q
    return float(np.linalg.norm(res) / (np.linalg.norm(q) + np.linalg.norm(atxa) + np.linalg.norm(x) + np.linalg.norm(quad)))


def design(sys_, discrete):
    a, b, c = (np.asarray(v, float) for v in (sys_.A, sys_.B, sys_.C))
    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    q, r = np.eye(n), np.eye(m)
    g, qn, rn = np.eye(n), np.eye(n), np.eye(p)
    out = {}
    try:
        if discrete:
            k, s, e = control.dlqr(a, b, q, r)
            x, _, gx = control.dare(a, b, q, r)
        else:
            k, s, e = control.lqr(a, b, q, r)
            x, _, gx = control.care(a, b, q, r)
        rel = (dare_rel if discrete else care_rel)(a, b, q, r, np.asarray(s))
        out["lqr"] = {"k": m2(k), "s": m2(s), "poles": cplx(e), "riccati_x": m2(x), "riccati_gain": m2(gx),
                      "rel_residual": rel}
    except Exception as ex:  # noqa: BLE001 - record python-control's failure as data
        out["lqr_error"] = str(ex)
    try:
        if discrete:
            l, pp, e = control.dlqe(a, g, c, qn, rn)
        else:
            l, pp, e = control.lqe(a, g, c, qn, rn)
        rel = (dare_rel if discrete else care_rel)(a.T, c.T, g @ qn @ g.T, rn, np.asarray(pp))
        out["lqe"] = {"l": m2(l), "p": m2(pp), "poles": cplx(e), "rel_residual": rel}
    except Exception as ex:  # noqa: BLE001
        out["lqe_error"] = str(ex)
    return out


def thesis():
    """Script B.2: LQR Q = I with Q(4,4) = 50, Q(5,5) = 100, R = 50; Kalman G = I, Vd = I, Vn = 0.01, on the
    controllable canonical realizations of -tf051 and tf71."""
    out = {}
    sysd = systems()
    for name, sign in (("tf051", -1.0), ("tf71", 1.0)):
        t = sysd[name]["tf"]
        g = control.tf(sign * np.asarray(t["num"]), t["den"])
        s_ = control.ss(g)
        a, b, c, d = (np.asarray(v, float) for v in (s_.A, s_.B, s_.C, s_.D))
        n = a.shape[0]
        q = np.eye(n)
        q[3, 3] = 50.0
        q[4, 4] = 100.0
        k, s, e = control.lqr(a, b, q, 50.0)
        l, pp, el = control.lqe(a, np.eye(n), c, np.eye(n), 0.01 * np.eye(1))
        # closed loop of the regulator fed with y - r (states [x; xhat]); its DC gain shows the steady-state error
        ak = a - l @ c - b @ k
        acl = np.block([[a, -b @ k], [l @ c, ak]])
        bcl = np.vstack([np.zeros((n, 1)), -l])
        ccl = np.hstack([c, np.zeros((1, n))])
        dc = float((-ccl @ np.linalg.solve(acl, bcl))[0, 0])
        out[name] = {"sign": sign, "a": m2(a), "b": m2(b), "c": m2(c), "d": m2(d), "q": m2(q), "r": 50.0,
                     "k": m2(k), "s": m2(s), "l": m2(l), "p": m2(pp), "closed_loop_dc_gain": dc,
                     "closed_loop_poles": cplx(np.linalg.eigvals(acl))}
    return out


def main():
    os.makedirs(OUT, exist_ok=True)
    res = []
    for name, entry in systems().items():
        sys_ = realize(entry)
        discrete = entry.get("ts") is not None
        rec = {"name": name, "ts": entry.get("ts"), "a": m2(sys_.A), "b": m2(sys_.B), "c": m2(sys_.C),
               "d": m2(sys_.D)}
        rec |= design(sys_, discrete)
        if not discrete:
            ts = 0.1
            sd = control.sample_system(sys_, ts, method="zoh")
            rec["sampled"] = {"ts": ts, "a": m2(sd.A), "b": m2(sd.B), "c": m2(sd.C), "d": m2(sd.D)} | design(sd, True)
            a, b = np.asarray(sys_.A, float), np.asarray(sys_.B, float)
            try:
                k, x = lqrd_scipy(a, b, np.eye(a.shape[0]), np.eye(b.shape[1]), ts)
                rec["lqrd"] = {"ts": ts, "k": m2(k), "s": m2(x)}
            except Exception as ex:  # noqa: BLE001
                rec["lqrd_error"] = str(ex)
            c = np.asarray(sys_.C, float)
            nq = a.shape[0] + c.shape[0]
            try:
                k, s, e = control.lqr(sys_, np.eye(nq), np.eye(b.shape[1]), integral_action=c)
                rec["lqi"] = {"k": m2(k), "s": m2(s), "poles": cplx(e)}
            except Exception as ex:  # noqa: BLE001
                rec["lqi_error"] = str(ex)
        res.append(rec)
    path = os.path.join(OUT, "lq_fixtures.json")
    with open(path, "w") as f:
        json.dump({"generator": "tools/gen_lq.py", "python_control": control.__version__,
                   "scipy": scipy.__version__, "systems": res, "thesis": thesis()}, f, separators=(",", ":"))
    print(f"wrote {path} ({os.path.getsize(path)} bytes)", file=sys.stderr)


if __name__ == "__main__":
    main()
