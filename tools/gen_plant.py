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
    zoh                an exact zero-order-hold trajectory (scipy.linalg.expm of the augmented matrix), from rest
                       at x_L = x0_position, input held per sample of ts seconds; states at every sample
Run: tools/.venv/bin/python tools/gen_plant.py
"""
import json
import os

import control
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
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A * ts
    M[:n, n:] = B * ts
    E = scipy.linalg.expm(M)
    Ad, Bd = E[:n, :n], E[:n, n:]
    xs = [np.array(x0, dtype=float)]
    for uk in u:
        xs.append(Ad @ xs[-1] + (Bd * uk).ravel())
    return [x.tolist() for x in xs]


def main():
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
        out[name] = {
            "a": A.tolist(), "b": B.tolist(), "c": C.tolist(),
            "tf_num": num.tolist(), "tf_den": den.tolist(),
            "poles": [[p.real, p.imag] for p in poles],
            "zeros": [[z.real, z.imag] for z in zeros],
            "ramp_slope": float(num[-1] / den[-2]),
            "zoh": {"ts": ts, "x0_position": 0.07, "x0": x0, "u": u, "x": zoh_traj(A, B, x0, u, ts)},
        }
    with open(OUT, "w") as f:
        json.dump(out, f, indent=1)
    print("wrote", OUT)
    for k in ("actuator7", "actuator5"):
        print(k, "num", out[k]["tf_num"], "\n den", out[k]["tf_den"], "\n slope", out[k]["ramp_slope"])
        print(" poles", out[k]["poles"], "\n zeros", out[k]["zeros"])


if __name__ == "__main__":
    main()
