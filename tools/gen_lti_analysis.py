"""Golden values for the analysis tests of cefas-lti (crates/lti/tests/{analysis,convert,connect,...}.rs).

Independent references: python-control 0.10.1 (no slycot), scipy 1.15.3, numpy. For every system of
tools/lti_systems.py this writes crates/lti/tests/data/analysis_fixtures.json with:
  ss          the state-space realization used (tf systems: scipy.signal.tf2ss = MATLAB's controllable form)
  tf          per channel numerator/denominator (scipy.signal.ss2tf for ss systems, the given tf otherwise)
  poles       eigenvalues (numpy)
  zeros       invariant zeros: tf -> np.roots(num); square ss -> finite eigenvalues of the pencil
              ([[A, B], [C, D]], [[I, 0], [0, 0]]) (scipy.linalg.eigvals, python-control's method);
              non-square ss -> values common to two random square projections of that pencil
  freq        G(jw) (or G(e^{jw ts})) at a few frequencies (numpy solve)
  dc_gain     control.dcgain (inf/nan -> null + a flag)
  ctrb_rank / obsv_rank   numpy.linalg.matrix_rank(control.ctrb/obsv) (MATLAB's tolerance)
  gram_c / gram_o / hsv   scipy.linalg.solve_(continuous|discrete)_lyapunov, sqrt(eig(Wc Wo)) (stable only)
  h2          control.norm(sys, 2) (scipy method)
  hinf        sup of sigma_max over a dense log grid refined by scipy.optimize.minimize_scalar; hinf_w its frequency
  minimal_order  order after control.minreal on the transfer function (SISO) / n (MIMO, generic random)
  balred      reduced model of order r by a numpy square-root balanced truncation + the bound 2 sum hsv[r:]
Extra hand-made systems (non-minimal on purpose) are appended under "extra".
"""
import json
import os
import sys
import warnings

import numpy as np
import scipy.linalg as sla
import scipy.optimize as sopt
import scipy.signal as ssig
import control as ct

sys.path.insert(0, os.path.dirname(__file__))
from lti_systems import systems  # noqa: E402

warnings.simplefilter("ignore")


def cplx(v):
    return [[float(np.real(x)), float(np.imag(x))] for x in v]


def fnum(x):
    x = float(x)
    return x if np.isfinite(x) else None


def realize(entry):
    if "tf" in entry:
        num, den = entry["tf"]["num"], entry["tf"]["den"]
        A, B, C, D = ssig.tf2ss(num, den)
        return np.atleast_2d(A), np.atleast_2d(B), np.atleast_2d(C), np.atleast_2d(D)
    s = entry["ss"]
    return tuple(np.array(s[k], dtype=float) for k in ("a", "b", "c", "d"))


def evalg(A, B, C, D, x):
    n = A.shape[0]
    return C @ np.linalg.solve(x * np.eye(n) - A, B) + D


def pencil_zeros(A, B, C, D, rng):
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    L = np.block([[A, B], [C, D]])
    M = np.zeros_like(L)
    M[:n, :n] = np.eye(n)
    if m == p:
        z = sla.eigvals(L, M)
        return [x for x in z if np.isfinite(x) and abs(x) < 1e10]
    # Non-square: z is a zero iff rank P(z) < normal rank; intersect two random square projections.
    sets = []
    for _ in range(2):
        if p > m:
            W = rng.standard_normal((n + m, n + p))
            Lp, Mp = W @ L, W @ M
        else:
            W = rng.standard_normal((n + m, n + p))
            Lp, Mp = L @ W, M @ W
        z = sla.eigvals(Lp, Mp)
        sets.append([x for x in z if np.isfinite(x) and abs(x) < 1e10])
    common = [x for x in sets[0] if any(abs(x - y) < 1e-6 * max(1, abs(x)) for y in sets[1])]
    return common


def hinf(A, B, C, D, ts):
    n = A.shape[0]
    if n == 0:
        return float(np.linalg.norm(D, 2)), 0.0
    if ts is None:
        ev = np.linalg.eigvals(A)
        lo = max(1e-8, 1e-3 * min(abs(ev[abs(ev) > 0]).min(), 1.0)) if np.any(abs(ev) > 0) else 1e-6
        hi = 1e3 * max(abs(ev).max(), 1.0)
        grid = np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), 20000), np.abs(ev.imag), abs(ev)])
        x_of = lambda w: 1j * w
    else:
        grid = np.concatenate([np.linspace(0, np.pi / ts, 20001)])
        x_of = lambda w: np.exp(1j * w * ts)
    grid = np.unique(grid)
    f = lambda w: np.linalg.svd(evalg(A, B, C, D, x_of(w)), compute_uv=False)[0]
    vals = np.array([f(w) for w in grid])
    best, bw = vals.max(), grid[vals.argmax()]
    # Refine around the 5 largest local maxima.
    idx = [i for i in range(len(grid)) if (i == 0 or vals[i] >= vals[i - 1]) and (i == len(grid) - 1 or vals[i] >= vals[i + 1])]
    idx = sorted(idx, key=lambda i: -vals[i])[:5]
    for i in idx:
        a = grid[max(i - 1, 0)]
        b = grid[min(i + 1, len(grid) - 1)]
        if b <= a:
            continue
        r = sopt.minimize_scalar(lambda w: -f(w), bounds=(a, b), method="bounded", options={"xatol": 1e-14 * max(1, b)})
        if -r.fun > best:
            best, bw = -r.fun, r.x
    # Value at infinity (continuous).
    if ts is None:
        dn = np.linalg.norm(D, 2)
        if dn > best:
            best, bw = dn, float("inf")
    return float(best), float(bw)


def balred_np(A, B, C, D, ts, r):
    if ts is None:
        Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
        Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    else:
        Wc = sla.solve_discrete_lyapunov(A, B @ B.T)
        Wo = sla.solve_discrete_lyapunov(A.T, C.T @ C)
    Lc = sla.cholesky((Wc + Wc.T) / 2, lower=True)
    Lo = sla.cholesky((Wo + Wo.T) / 2, lower=True)
    U, s, Vt = np.linalg.svd(Lo.T @ Lc)
    S = np.diag(s[:r] ** -0.5)
    T = Lc @ Vt.T[:, :r] @ S
    Ti = S @ U[:, :r].T @ Lo.T
    return Ti @ A @ T, Ti @ B, C @ T, D, s


def entry_fixture(name, e, rng):
    ts = e["ts"]
    A, B, C, D = realize(e)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    out = {"name": name, "kind": e["kind"], "ts": ts,
           "ss": {"a": A.tolist(), "b": B.tolist(), "c": C.tolist(), "d": D.tolist()}}
    if "tf" in e:
        out["model_tf"] = e["tf"]
    sysc = ct.ss(A, B, C, D, ts if ts is not None else 0)
    # Transfer function per channel, out["tf"][i][j] = {"num", "den"}.
    if "tf" in e:
        out["tf"] = [[{"num": list(map(float, e["tf"]["num"])), "den": list(map(float, e["tf"]["den"]))}]]
    else:
        chans = [[None] * m for _ in range(p)]
        for j in range(m):
            nums, den = ssig.ss2tf(A, B, C, D, input=j)
            for i in range(p):
                chans[i][j] = {"num": nums[i].tolist(), "den": den.tolist()}
        out["tf"] = chans
    poles = np.roots(e["tf"]["den"]) if "tf" in e else np.linalg.eigvals(A)
    out["poles"] = cplx(poles)
    if "tf" in e:
        z = np.roots(np.trim_zeros(np.array(e["tf"]["num"], dtype=float), "f"))
    else:
        z = pencil_zeros(A, B, C, D, rng)
    out["zeros"] = cplx(z)
    ws = [0.01, 0.1, 0.7, 1.0, 3.0, 20.0]
    if ts is not None:
        ws = [w for w in ws if w < np.pi / ts]
    fr = []
    for w in ws:
        x = 1j * w if ts is None else np.exp(1j * w * ts)
        g = evalg(A, B, C, D, x)
        fr.append({"w": w, "re": g.real.tolist(), "im": g.imag.tolist()})
    out["freq"] = fr
    dc = np.atleast_2d(np.asarray(ct.dcgain(sysc), dtype=float))
    if dc.shape != (p, m):
        dc = dc.reshape(p, m)
    out["dc_gain"] = [[fnum(x) for x in row] for row in dc]
    out["dc_gain_inf"] = [[bool(np.isinf(x)) for x in row] for row in dc]
    out["ctrb_rank"] = int(np.linalg.matrix_rank(ct.ctrb(A, B)))
    out["obsv_rank"] = int(np.linalg.matrix_rank(ct.obsv(A, C)))
    ev = np.linalg.eigvals(A)
    stable = bool(np.all(ev.real < 0)) if ts is None else bool(np.all(abs(ev) < 1))
    # A pole at the DC point within rounding (the actuators' rigid-body mode: A is exactly singular in exact
    # arithmetic, numpy returns |lambda| ~ 1e-10 ||A||): the model is not stable and its DC gain is infinite
    # (MATLAB's dcgain convention), although control.dcgain returns a huge finite number from the
    # near-singular solve.
    scale = max(1.0, float(np.abs(ev).max())) if n else 1.0
    dcp = 0.0 if ts is None else 1.0
    if n and np.min(np.abs(ev - dcp)) <= 1e-9 * scale:
        stable = False
        out["dc_gain"] = [[None] * m for _ in range(p)]
        out["dc_gain_inf"] = [[True] * m for _ in range(p)]
        out["dc_pole"] = True
    out["stable"] = stable
    if stable:
        if ts is None:
            Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
            Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
        else:
            Wc = sla.solve_discrete_lyapunov(A, B @ B.T)
            Wo = sla.solve_discrete_lyapunov(A.T, C.T @ C)
        out["gram_c"] = Wc.tolist()
        out["gram_o"] = Wo.tolist()
        hsv = np.sort(np.sqrt(np.abs(np.linalg.eigvals(Wc @ Wo))))[::-1]
        out["hsv"] = hsv.tolist()
        out["h2"] = fnum(ct.norm(sysc, 2, print_warning=False))
        hv, hw = hinf(A, B, C, D, ts)
        out["hinf"] = hv
        out["hinf_w"] = fnum(hw)
        try:
            out["hinf_pyctrl"] = fnum(ct.norm(sysc, "inf", tol=1e-10, print_warning=False))
        except Exception:  # python-control 0.10.1 without slycot fails for non-square D
            out["hinf_pyctrl"] = None
        if n >= 3 and min(hsv) > 1e-8 * max(hsv):
            r = n // 2
            Ar, Br, Cr, Dr, s = balred_np(A, B, C, D, ts, r)
            fr = []
            for w in ws:
                x = 1j * w if ts is None else np.exp(1j * w * ts)
                g = evalg(Ar, Br, Cr, Dr, x)
                fr.append({"w": w, "re": g.real.tolist(), "im": g.imag.tolist()})
            out["balred"] = {"order": r, "bound": float(2 * s[r:].sum()), "freq": fr,
                             "poles": cplx(np.linalg.eigvals(Ar))}
    else:
        out["h2"] = None
        out["hinf"] = None
    if n == 0:
        out["minimal_order"] = 0
    elif m == 1 and p == 1:
        tfm = ct.minreal(ct.ss2tf(sysc), verbose=False) if "tf" not in e else \
            ct.minreal(ct.tf(e["tf"]["num"], e["tf"]["den"]), verbose=False)
        out["minimal_order"] = int(len(np.atleast_1d(tfm.den[0][0])) - 1)
    else:
        out["minimal_order"] = n
    return out


def extra_systems():
    """Non-minimal systems built on purpose (expected minimal orders known by construction)."""
    ex = {}
    # G = 1/(s+1) realized with an extra uncontrollable mode at -3 and an unobservable one at -5.
    A = np.diag([-1.0, -3.0, -5.0])
    B = np.array([[1.0], [0.0], [1.0]])
    C = np.array([[1.0, 1.0, 0.0]])
    ex["nonmin_diag"] = {"ss": {"a": A.tolist(), "b": B.tolist(), "c": C.tolist(), "d": [[0.0]]}, "ts": None,
                         "kind": "1/(s+1) plus uncontrollable -3, unobservable -5", "uncontrollable": [-3.0],
                         "unobservable": [-5.0], "minimal_poles": [-1.0]}
    # A rotated version of the same (dense matrices, orthogonal similarity).
    rng = np.random.default_rng(7)
    Q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    ex["nonmin_rot"] = {"ss": {"a": (Q.T @ A @ Q).tolist(), "b": (Q.T @ B).tolist(), "c": (C @ Q).tolist(),
                               "d": [[0.5]]}, "ts": None, "kind": "nonmin_diag rotated, D = 0.5",
                        "uncontrollable": [-3.0], "unobservable": [-5.0], "minimal_poles": [-1.0]}
    # MIMO: two-input two-output with a shared unobservable mode.
    # Mode -4: left eigenvector (0, 0, 2, 1) is orthogonal to B, right eigenvector e3 is in ker C.
    A = np.array([[-1.0, 1, 0, 0], [0, -2, 0, 0], [0, 0, -4, 1], [0, 0, 0, -6]])
    B = np.array([[0.0, 1], [1, 0], [0.5, 0.5], [-1, -1]])
    C = np.array([[1.0, 0, 0, 0], [0, 1, 0, 1]])
    Q, _ = np.linalg.qr(rng.standard_normal((4, 4)))
    ex["nonmin_mimo"] = {"ss": {"a": (Q.T @ A @ Q).tolist(), "b": (Q.T @ B).tolist(), "c": (C @ Q).tolist(),
                                "d": [[0.0, 0], [0, 0]]}, "ts": None,
                         "kind": "MIMO, mode -4 uncontrollable and unobservable", "uncontrollable": [-4.0],
                         "unobservable": [-4.0], "minimal_poles": [-1.0, -2.0, -6.0]}
    return ex


def main():
    rng = np.random.default_rng(12345)
    fix = {"generator": "tools/gen_lti_analysis.py", "python_control": ct.__version__,
           "scipy": __import__("scipy").__version__, "numpy": np.__version__, "systems": []}
    for name, e in systems().items():
        fix["systems"].append(entry_fixture(name, e, rng))
    extras = []
    for name, e in extra_systems().items():
        f = entry_fixture(name, e, rng)
        for k in ("uncontrollable", "unobservable", "minimal_poles"):
            f[k] = e[k]
        f["minimal_order"] = len(e["minimal_poles"])
        extras.append(f)
    fix["extra"] = extras
    path = os.path.join(os.path.dirname(__file__), "..", "crates", "lti", "tests", "data", "analysis_fixtures.json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as fh:
        json.dump(fix, fh, indent=1)
    print("wrote", len(fix["systems"]), "systems and", len(extras), "extras to", os.path.normpath(path))


if __name__ == "__main__":
    main()
