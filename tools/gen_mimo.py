"""Golden values for the MIMO pieces of issue 15 (identification, LQI, RGA/decoupling).

Writes
  crates/control/tests/data/mimo_fixtures.json
    rga:      numpy RGA  Lambda = G * (G^-1)^T  of the Wood-Berry column's G(0) (Wood & Berry 1973; Skogestad &
              Postlethwaite, Multivariable Feedback Control, 2nd ed., example 3.11: lambda_11 = 2.01), of a 3x3
              matrix, and the complex RGA of Wood-Berry (with its exact delays) at w = 0.1 rad/s; the pairing that
              minimises sum |lambda_ij - 1| over the permutations with positive steady-state RGA elements (brute
              force over all permutations); static decouplers G(0)^-1 and G(0)^-1 diag(G(0)).
    lqi:      a continuous 4-state 2x2 plant sampled with a zero-order hold (scipy.signal.cont2discrete),
              augmented with forward-Euler integrators xi[k+1] = xi[k] + Ts (r - y) (MATLAB lqi's discrete
              convention), python-control dlqr on the augmented pair and dlqe (predictor gain) on the plant.
  crates/sysid/tests/data/mimo_sysid.json
    n4sid:    a discrete 3-state 2-input 2-output system (poles 0.9, 0.7 +- 0.2j) driven by seeded white noise,
              outputs by scipy.signal.dlsim (noise free).
    tfest:    continuous transfer functions simulated exactly for piecewise-constant inputs (zero-order-hold
              discretization + dlsim): a 2x2 system with separate denominators and a 3-sample delay on G21,
              and a 2-input 1-output system with a common denominator.
Run: /tmp/mimo_venv/bin/python tools/gen_mimo.py  (numpy, scipy, control)
"""
import itertools
import json
import os

import control
import numpy as np
import scipy.signal as sig

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def m2(x):
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return [[float(v) for v in row] for row in x]


def v1(x):
    return [float(v) for v in np.asarray(x, dtype=float).ravel()]


def rga(g):
    return g * np.linalg.inv(g).T


def pairing(g0):
    lam = np.real(rga(g0))
    n = lam.shape[0]
    best = None
    for perm in itertools.permutations(range(n)):
        # perm[i] = input paired with output i
        vals = [lam[i, perm[i]] for i in range(n)]
        if any(v <= 0 for v in vals):
            continue
        score = sum(abs(v - 1.0) for v in vals)
        if best is None or score < best[0]:
            best = (score, list(perm))
    return best[1]


def wood_berry(s):
    return np.array(
        [
            [12.8 * np.exp(-s) / (16.7 * s + 1), -18.9 * np.exp(-3 * s) / (21 * s + 1)],
            [6.6 * np.exp(-7 * s) / (10.9 * s + 1), -19.4 * np.exp(-3 * s) / (14.4 * s + 1)],
        ],
        dtype=complex,
    )


def control_fixtures():
    wb0 = np.real(wood_berry(0.0))
    g3 = np.array([[1.0, 2.0, 0.5], [0.8, -1.5, 2.0], [3.0, 0.2, 0.9]])
    wbw = wood_berry(0.1j)
    lam_w = rga(wbw)
    out = {
        "rga": {
            "wood_berry_g0": m2(wb0),
            "wood_berry_rga": m2(rga(wb0)),
            "wood_berry_pairing": pairing(wb0),
            "g3": m2(g3),
            "g3_rga": m2(rga(g3)),
            "g3_pairing": pairing(g3),
            "wood_berry_w": 0.1,
            "wood_berry_gw_re": m2(np.real(wbw)),
            "wood_berry_gw_im": m2(np.imag(wbw)),
            "wood_berry_rga_w_re": m2(np.real(lam_w)),
            "wood_berry_rga_w_im": m2(np.imag(lam_w)),
            "wood_berry_inverse": m2(np.linalg.inv(wb0)),
            "wood_berry_normalized": m2(np.linalg.inv(wb0) @ np.diag(np.diag(wb0))),
        }
    }
    a = np.array([[-1.0, 0.5, 0.0, 0.0], [0.0, -2.0, 0.0, 0.0], [0.0, 0.0, -0.5, 1.0], [0.0, 0.0, 0.0, -3.0]])
    b = np.array([[0.0, 0.0], [1.0, 0.2], [0.0, 0.0], [0.3, 1.0]])
    c = np.array([[1.0, 0.0, 0.2, 0.0], [0.1, 0.0, 1.0, 0.0]])
    d = np.zeros((2, 2))
    ts = 0.1
    ad, bd, cd, dd, _ = sig.cont2discrete((a, b, c, d), ts, method="zoh")
    n, p = 4, 2
    aa = np.block([[ad, np.zeros((n, p))], [-ts * cd, np.eye(p)]])
    ba = np.vstack([bd, -ts * dd])
    q = np.zeros((n + p, n + p))
    q[:n, :n] = c.T @ c + 1e-3 * np.eye(n)
    q[n:, n:] = np.diag([5.0, 5.0])
    r = np.diag([0.1, 0.2])
    k, _, _ = control.dlqr(aa, ba, q, r)
    qn = np.eye(2)
    rn = 0.01 * np.eye(2)
    l, _, _ = control.dlqe(ad, bd, cd, qn, rn)
    out["lqi"] = {
        "a": m2(a),
        "b": m2(b),
        "c": m2(c),
        "d": m2(d),
        "ts": ts,
        "ad": m2(ad),
        "bd": m2(bd),
        "q_aug": m2(q),
        "r": m2(r),
        "k": m2(k),
        "qn": m2(qn),
        "rn": m2(rn),
        "l": m2(l),
        "dc_gain": m2(-c @ np.linalg.solve(a, b)),
        "note": "k: control.dlqr(Aa, Ba, Q, R) on the forward-Euler integral augmentation of the zoh model; "
        "l: control.dlqe(Ad, Bd, C, QN, RN) (G = Bd), predictor gain",
    }
    path = os.path.join(ROOT, "crates", "control", "tests", "data", "mimo_fixtures.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
    print("wrote", path)


def sim_tf(num, den, u, ts, delay=0):
    a, b, c, d = sig.tf2ss(num, den)
    ad, bd, cd, dd, _ = sig.cont2discrete((a, b, c, d), ts, method="zoh")
    ud = np.concatenate([np.zeros(delay), u[: len(u) - delay]])
    _, y, _ = sig.dlsim((ad, bd, cd, dd, ts), ud)
    return np.ravel(y)


def held_levels(rng, n, hold):
    lv = rng.uniform(-1.0, 1.0, size=n // hold + 1)
    return np.repeat(lv, hold)[:n]


def sysid_fixtures():
    rng = np.random.default_rng(20261216)
    a = np.array([[0.9, 0.0, 0.0], [0.0, 0.7, 0.2], [0.0, -0.2, 0.7]])
    b = np.array([[1.0, 0.5], [0.3, 1.0], [-0.4, 0.6]])
    c = np.array([[1.0, 0.5, 0.2], [0.2, 1.0, -0.3]])
    d = np.zeros((2, 2))
    nsamp = 400
    u = rng.standard_normal((nsamp, 2))
    _, y, _ = sig.dlsim((a, b, c, d, 1.0), u)
    out = {
        "n4sid": {
            "a": m2(a),
            "b": m2(b),
            "c": m2(c),
            "poles_re": v1(np.real(np.linalg.eigvals(a))),
            "poles_im": v1(np.imag(np.linalg.eigvals(a))),
            "dc_gain": m2(c @ np.linalg.solve(np.eye(3) - a, b)),
            "u": m2(u.T),
            "y": m2(y.T),
        }
    }
    ts = 0.1
    nsamp = 1200
    u1 = held_levels(rng, nsamp, 8)
    u2 = held_levels(rng, nsamp, 13)
    sep = {
        "11": ([0.5, 2.0], [1.0, 1.2, 1.0], 0),
        "12": ([1.0, -0.8], [1.0, 3.0, 2.5], 0),
        "21": ([0.3, 1.5], [1.0, 0.8, 4.0], 3),
        "22": ([-0.2, 1.0], [1.0, 2.0, 1.5], 0),
    }
    ysep = []
    for i in "12":
        yi = np.zeros(nsamp)
        for j, uj in zip("12", (u1, u2)):
            num, den, dl = sep[i + j]
            yi += sim_tf(num, den, uj, ts, dl)
        ysep.append(v1(yi))
    den_c = [1.0, 1.5, 2.0]
    b1 = [0.4, 1.0]
    b2 = [-0.6, 2.0]
    yc = sim_tf(b1, den_c, u1, ts) + sim_tf(b2, den_c, u2, ts)
    out["tfest"] = {
        "ts": ts,
        "u": [v1(u1), v1(u2)],
        "separate": {
            "y": ysep,
            "num": [[sep["11"][0], sep["12"][0]], [sep["21"][0], sep["22"][0]]],
            "den": [[sep["11"][1], sep["12"][1]], [sep["21"][1], sep["22"][1]]],
            "delay": [[0, 0], [3, 0]],
        },
        "common": {"y": v1(yc), "num": [b1, b2], "den": den_c},
    }
    path = os.path.join(ROOT, "crates", "sysid", "tests", "data", "mimo_sysid.json")
    with open(path, "w") as f:
        json.dump(out, f)
    print("wrote", path)


if __name__ == "__main__":
    control_fixtures()
    sysid_fixtures()
