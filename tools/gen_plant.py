#!/usr/bin/env python3
"""Fixtures for crates/plant tests: the thesis actuator (script B.1 `Ala`, reduced `Anew`) analysed with
python-control 0.10.1 / numpy / scipy, independently of the Rust code.

Writes crates/plant/tests/data/actuator.json:
  for each of actuator7 / actuator5 (matrices from tools/lti_systems.py):
    a, b, c            the script's matrices
    tf_num, tf_den     control.ss2tf (voltage -> x_L)
    poles              eigenvalues of A (numpy), sorted by (re, im)
    zeros              control.zeros of the ss model
    ramp_slope         num(0) / den'(0): the DC slope of x_L per volt (rigid-body pole at 0)
    zoh                an exact zero-order-hold trajectory (mpmath expm of the augmented matrix at 50 digits; the
                       deviation of scipy.linalg.expm's double-precision trajectory is recorded too), from rest
                       at x_L = x0_position, input held per sample of ts seconds; states at every sample
and crates/plant/tests/data/rolling.json: the friction-hill roll force, mean and peak pressure and neutral angle
on table 3.1 values at several drafts, integrated adaptively with scipy.integrate.quad (an implementation of the
slab equations independent of the Rust one).
Run: tools/.venv/bin/python tools/gen_plant.py
"""
import json
import os

import control
import mpmath
import numpy as np
import scipy.linalg

from lti_systems import actuator_5, actuator_7

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "crates", "plant", "tests", "data", "actuator.json")


def rest_state(name, x, h):
    if name == "actuator7":  # [I, omega, theta, v_a, x_a, v_L, x_L]
        return [0, 0, x / h, 0, x, 0, x]
    return [0, x / h, 0, x, 0]  # [I, theta, omega, x_L, v_L]


def zoh_traj(A, B, x0, u, ts):
    """Exact zoh trajectory: mpmath expm of the augmented matrix at 50 digits, iterated at 50 digits.
    Also returns the worst relative deviation of scipy.linalg.expm's trajectory (double precision)."""
    n = A.shape[0]
    mpmath.mp.dps = 50
    M = mpmath.zeros(n + 1, n + 1)
    for i in range(n):
        for j in range(n):
            M[i, j] = mpmath.mpf(A[i, j]) * mpmath.mpf(ts)
        M[i, n] = mpmath.mpf(B[i, 0]) * mpmath.mpf(ts)
    E = mpmath.expm(M)
    x = mpmath.matrix([mpmath.mpf(v) for v in x0])
    xs = [[float(v) for v in x]]
    for uk in u:
        xn = mpmath.matrix(n, 1)
        for i in range(n):
            acc = E[i, n] * mpmath.mpf(uk)
            for j in range(n):
                acc += E[i, j] * x[j]
            xn[i] = acc
        x = xn
        xs.append([float(v) for v in x])
    Md = np.zeros((n + 1, n + 1))
    Md[:n, :n] = A * ts
    Md[:n, n:] = B * ts
    Es = scipy.linalg.expm(Md)
    xd = [np.array(x0, float)]
    for uk in u:
        xd.append(Es[:n, :n] @ xd[-1] + Es[:n, n] * uk)
    ref = np.array(xs)
    scale = np.max(np.abs(ref), axis=0)
    dev = float(np.max(np.abs(np.array(xd) - ref) / scale))
    return xs, dev


def rolling():
    from scipy.integrate import quad
    h0, R, mu, w, k, n, rpm = 0.05, 0.1778, 0.3, (0.127 + 0.18) / 2, 500e6, 0.25, 1.0
    cases = []
    for dh in [1e-6, 1e-5, 1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 1.4e-2]:
        hf = h0 - dh
        s = np.sqrt(R / hf)
        H = lambda p: 2 * s * np.arctan(s * p)
        h = lambda p: hf + 2 * R * (1 - np.cos(p))
        a = np.arccos(1 - dh / (2 * R))
        H0 = H(a)
        eps = np.log(h0 / hf)
        Y = k * eps**n / (n + 1)
        Yp = 2 / np.sqrt(3) * Y
        pn = np.tan((H0 / 2 - eps / (2 * mu)) / (2 * s)) / s
        pex = lambda p: Yp * h(p) / hf * np.exp(mu * H(p))
        pen = lambda p: Yp * h(p) / h0 * np.exp(mu * (H0 - H(p)))
        F = w * R * (quad(pex, 0, pn, epsabs=0, epsrel=1e-13)[0] + quad(pen, pn, a, epsabs=0, epsrel=1e-13)[0])
        L = np.sqrt(R * dh)
        Fc = 1.15 * L * w * Y * (1 + mu * L / (h0 + hf))
        cases.append({"reduction": dh, "force_integrated": F, "force_closed_form": Fc, "mean_pressure": F / (w * L),
                      "peak_pressure": pex(pn), "neutral_angle": pn, "bite_angle": a, "flow_stress": Y,
                      "torque": F * L / 2, "power": 2 * F * L / 2 * 2 * np.pi * rpm / 60})
    path = os.path.join(HERE, "..", "crates", "plant", "tests", "data", "rolling.json")
    with open(path, "w") as f:
        json.dump({"generator": "tools/gen_plant.py", "scipy": scipy.__version__, "cases": cases}, f, indent=1)
    print("wrote", path)


def main():
    rolling()
    h = 2.4e-3 / (2 * np.pi)
    out = {"generator": "tools/gen_plant.py", "python_control": control.__version__, "scipy": scipy.__version__}
    # a voltage sequence that keeps the load inside the stroke (slope ~3.1e-3 m/s per V)
    rng = np.random.default_rng(7)
    u = np.round(rng.uniform(-3, 3, 60), 3).tolist()
    ts = 0.1
    for name, fn in [("actuator7", actuator_7), ("actuator5", actuator_5)]:
        s = fn()["ss"]
        A, B, C = np.array(s["a"], float), np.array(s["b"], float), np.array(s["c"], float)
        sys = control.ss(A, B, C, 0)
        g = control.ss2tf(A, B, C, np.zeros((1, 1)))
        num, den = np.array(g.num[0][0], float), np.array(g.den[0][0], float)
        num = np.atleast_1d(np.squeeze(num))
        den = np.atleast_1d(np.squeeze(den))
        nz = np.flatnonzero(np.abs(num) > 1e-12 * np.max(np.abs(num)))
        num = num[nz[0]:]
        poles = sorted(np.linalg.eigvals(A).tolist(), key=lambda z: (z.real, z.imag))
        zeros = sorted(np.atleast_1d(control.zeros(sys)).tolist(), key=lambda z: (z.real, z.imag))
        x0 = rest_state(name, 0.07, h)
        traj, scipy_dev = zoh_traj(A, B, x0, u, ts)
        out[name] = {
            "a": A.tolist(), "b": B.tolist(), "c": C.tolist(),
            "tf_num": num.tolist(), "tf_den": den.tolist(),
            "poles": [[p.real, p.imag] for p in poles],
            "zeros": [[z.real, z.imag] for z in zeros],
            "ramp_slope": float(num[-1] / den[-2]),
            "zoh": {"ts": ts, "x0_position": 0.07, "x0": x0, "u": u, "x": traj, "reference": "mpmath expm, 50 digits",
                    "scipy_expm_relative_deviation": scipy_dev},
        }
    with open(OUT, "w") as f:
        json.dump(out, f, indent=1)
    print("wrote", OUT)
    for k in ("actuator7", "actuator5"):
        print(k, "num", out[k]["tf_num"], "\n den", out[k]["tf_den"], "\n slope", out[k]["ramp_slope"])
        print(" poles", out[k]["poles"], "\n zeros", out[k]["zeros"])
        print(" scipy expm trajectory deviation from mpmath", out[k]["zoh"]["scipy_expm_relative_deviation"])


if __name__ == "__main__":
    main()
