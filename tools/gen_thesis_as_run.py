"""Golden values for the preset "thesis as run" (crates/plant/tests/data/thesis_as_run.json).

Independent of cefas: the exit-branch pressure of thesis eq. 3.5 at the bite, p_f = Y' (h_0/h_f) e^{mu H_0},
with eq. 3.4 as the thesis writes it (Y_f = k eps/(n+1), Y' = 2/sqrt(3) Y_f), eqs. 3.1-3.3, table 3.1's R, mu,
k, n and script B.1's h_e = 0.5 m, evaluated in closed form at the trim pressure 19.3 MPa (the position found by
bisection) with its slope dp/dx_L by central differences; and the closed loop of table 5.2 row 1 as MATLAB's PID
Tuner saw it: thesis eq. 5.1 as printed (voltage -> load position) times dp/dx_L, under the thesis' parallel PIDF
(Kp 6.6e-6, Ki 3e-5, Kd 1e-8, N 2896, in Pa), its step information and margins by python-control.
Run: tools/.venv/bin/python tools/gen_thesis_as_run.py
"""
import json
import os

import control
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "plant", "tests", "data", "thesis_as_run.json")

R, MU, K, N_HARD, HE = 0.1778, 0.3, 500e6, 0.25, 0.5
TRIM_PA = 19.3e6


def p_exit_bite(x_l):
    hf = HE - x_l
    eps = np.log(HE / hf)
    yp = 2.0 / np.sqrt(3.0) * K * eps / (N_HARD + 1.0)
    alpha = 2.0 * np.arcsin(np.sqrt(x_l / (4.0 * R)))
    s = np.sqrt(R / hf)
    h0_big = 2.0 * s * np.arctan(s * alpha)
    return yp * HE / hf * np.exp(MU * h0_big)


lo, hi = 1e-6, 0.1
for _ in range(200):
    mid = 0.5 * (lo + hi)
    if p_exit_bite(mid) > TRIM_PA:
        hi = mid
    else:
        lo = mid
x_trim = 0.5 * (lo + hi)
d = 1e-6 * x_trim
slope = (p_exit_bite(x_trim + d) - p_exit_bite(x_trim - d)) / (2 * d)

# Thesis eq. 5.1 as printed (the constant term "~0" of the denominator is zero).
eq51_num = [4.0877e10, 6.1316e12]
eq51_den = [1.0, 1005.3, 5.398e6, 2.117e9, 3.803e11, 2.958e13, 1.966e15, 0.0]
g = control.tf(eq51_num, eq51_den)
kp, ki, kd, n = 6.6e-6, 3e-5, 1e-8, 2896.0
c = control.tf([kp], [1]) + control.tf([ki], [1, 0]) + control.tf([kd * n, 0], [1, n])
loop = c * slope * g
t = control.feedback(loop, 1)
si = control.step_info(t)
gm, pm, wg, wp = control.margin(loop)

out = {
    "source": "tools/gen_thesis_as_run.py (numpy closed form, python-control %s)" % control.__version__,
    "trim_pressure_pa": TRIM_PA,
    "trim_position_m": x_trim,
    "trim_slope_pa_per_m": slope,
    "eq51_num": eq51_num,
    "eq51_den": eq51_den,
    "rise_time_s": si["RiseTime"],
    "settling_time_s": si["SettlingTime"],
    "overshoot_pct": si["Overshoot"],
    "phase_margin_deg": pm,
    "crossover_rad_s": wp,
}
with open(OUT, "w") as f:
    json.dump(out, f, indent=1)
print(json.dumps(out, indent=1))
