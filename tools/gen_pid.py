#!/usr/bin/env python3
"""Golden values for cefas-control's PID, tuning and simulator tests (python-control 0.10.1, scipy).

Writes crates/control/tests/data/pid.json. Run: tools/.venv/bin/python tools/gen_pid.py
Nothing here uses cefas: closed loops, step characteristics, margins and the MIGO optimum come from
python-control / scipy alone.
"""
import json
import os

import control as ct
import numpy as np
from scipy import optimize

s = ct.tf("s")
OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "control", "tests", "data", "pid.json")


def pid(kp, ki, kd, tf):
    c = ct.tf([kp], [1])
    if ki != 0:
        c = c + ct.tf([ki], [1, 0])
    if kd != 0:
        c = c + ct.tf([kd, 0], [tf, 1])
    return c


def tfj(g):
    n, d = ct.tfdata(g)
    return {"num": [float(x) for x in np.atleast_1d(np.squeeze(n[0][0]))],
            "den": [float(x) for x in np.atleast_1d(np.squeeze(d[0][0]))]}


def ms_of(L):
    w = np.logspace(-5, 4, 200000)
    Lw = L(1j * w)
    return float(np.max(1 / np.abs(1 + Lw)))


PLANTS = {
    "tf21_sys": ct.tf([7.5e6, 4.6e6], [1, 0.75, 7.4e-8]),
    "tf71": ct.tf([1625, -1295], [1, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]),
    "tf051": ct.tf([7670, -1187], [1, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6]),
    "matlab_example": ct.tf([1], [1, 3, 3, 1]),
    "second_order": ct.tf([2], [1, 3, 2]),
    "integrating": ct.tf([1], [1, 1, 0]),
    "nmp": ct.tf([-1, 1], [1, 3, 3, 1]),
    "negative": ct.tf([-3], [2, 3, 1]),
}
# thesis table 5.2 gains, parallel form, Tf = 1/N (N = 0: no derivative)
THESIS = {
    "tf71": (-2.3e-7, -2.2e-9, -1.3e-6, 1.0),
    "tf051": (-8.8e-9, -1.9e-10, 0.0, 0.0),
    "tf21_sys": (1.6e-7, 3.2e-8, -6.1e-8, 1.0),
}

out = {"plants": {k: tfj(v) for k, v in PLANTS.items()}, "table52": {}, "loops": [], "forms": [],
       "convergence": {}, "migo": {}}

for name, (kp, ki, kd, n) in THESIS.items():
    tf_ = 1.0 / n if n > 0 else 0.0
    C = pid(kp, ki, kd, tf_)
    T = ct.feedback(C * PLANTS[name], 1)
    p = ct.poles(T)
    ent = {"gains": [kp, ki, kd, tf_], "max_pole_real": float(np.max(p.real)), "stable": bool(np.max(p.real) < 0)}
    if ent["stable"]:
        tfinal = 3000.0 if name == "tf71" else 60.0
        t = np.linspace(0, tfinal, 300001)
        info = ct.step_info(T, T=t)
        ent["step_info"] = {k: float(v) for k, v in info.items()}
    out["table52"][name] = ent

# loop margins for several (plant, controller) pairs
LOOPS = [
    ("matlab_example", (1.14, 0.454, 0.0, 0.0)),
    ("second_order", (2.0, 1.5, 0.3, 0.05)),
    ("integrating", (0.5, 0.05, 0.0, 0.0)),
    ("nmp", (0.3, 0.2, 0.0, 0.0)),
    ("negative", (-0.4, -0.3, -0.05, 0.02)),
    ("tf21_sys", THESIS["tf21_sys"][:3] + (1.0,)),
    ("tf71", THESIS["tf71"][:3] + (1.0,)),
]
for name, (kp, ki, kd, tf_) in LOOPS:
    C = pid(kp, ki, kd, tf_)
    L = C * PLANTS[name]
    gm, pm, wcg, wcp = ct.margin(L)
    T = ct.feedback(L, 1)
    out["loops"].append({
        "plant": name, "gains": [kp, ki, kd, tf_], "gm": float(gm), "pm": float(pm), "wcg": float(wcg),
        "wcp": float(wcp), "ms": ms_of(L), "stable": bool(np.max(ct.poles(T).real) < 0),
        "controller_tf": tfj(C),
    })

# PID forms: standard and series parameters from textbook formulas, with the python-control transfer function
for kp, ki, kd, tf_ in [(2.0, 0.5, 1.0, 0.1), (1.0, 0.1, 0.0, 0.0), (-3.0, -0.6, -1.2, 0.05)]:
    ti = kp / ki
    td = kd / kp
    disc = 1 - 4 * ki * kd / kp ** 2
    K = kp / 2 * (1 + np.sqrt(disc))
    out["forms"].append({"gains": [kp, ki, kd, tf_], "standard": [kp, ti, td, (td / tf_) if tf_ > 0 else None],
                         "series": [K, K / ki, kd / K], "tf": tfj(pid(kp, ki, kd, tf_))})

# continuous closed-loop step of a PIDF on a second-order plant, for the discrete-runtime convergence test
P = PLANTS["second_order"]
g = (2.0, 1.5, 0.3, 0.05)
T = ct.feedback(pid(*g) * P, 1)
t = np.linspace(0, 10, 1001)
_, y = ct.step_response(T, T=t)
U = ct.feedback(pid(*g), P)
_, u = ct.step_response(U, T=t)
out["convergence"] = {"plant": "second_order", "gains": list(g), "t": t.tolist(), "y": y.tolist(),
                      "u": u.tolist()}

# MIGO optimum for PI on the MATLAB example plant: maximize ki s.t. Ms <= 1.4 (scipy SLSQP on a dense grid)
G = PLANTS["matlab_example"]
w = np.logspace(-3, 2, 20000)
Gw = G(1j * w)


def ms_pi(x):
    kp, ki = x
    L = (kp + ki / (1j * w)) * Gw
    return np.max(1 / np.abs(1 + L))


best = None
for kp0 in np.linspace(0.05, 1.0, 20):
    r = optimize.minimize(lambda x: -x[1], [kp0, 0.05], method="SLSQP",
                          constraints=[{"type": "ineq", "fun": lambda x: 1.4 - ms_pi(x)}],
                          bounds=[(0, 5), (1e-4, 5)])
    if r.success and ms_pi(r.x) <= 1.4001 and (best is None or r.x[1] > best[1]):
        best = r.x
out["migo"] = {"plant": "matlab_example", "ms_max": 1.4, "kp": float(best[0]), "ki": float(best[1])}

# SIMC on an FOPTD-like plant with real poles: half rule + Skogestad's PI (computed here by hand from the poles)
simc_plant = ct.tf([1], np.polymul(np.polymul([10, 1], [2, 1]), [0.5, 1]))
taus = [10.0, 2.0, 0.5]
tau1 = taus[0] + taus[1] / 2
theta = taus[1] / 2 + taus[2]
tc = theta
kc = tau1 / (1.0 * (tc + theta))
ti = min(tau1, 4 * (tc + theta))
out["simc"] = {"plant": tfj(simc_plant), "tau1": tau1, "theta": theta, "kc": kc, "ti": ti,
               "kp": kc, "ki": kc / ti}

def finite(v):
    if isinstance(v, float) and not np.isfinite(v):
        return None  # infinite gain margin etc.: null
    if isinstance(v, dict):
        return {k: finite(x) for k, x in v.items()}
    if isinstance(v, list):
        return [finite(x) for x in v]
    return v


os.makedirs(os.path.dirname(OUT), exist_ok=True)
with open(OUT, "w") as f:
    json.dump(finite(out), f, indent=1, allow_nan=False)
print("wrote", OUT)
