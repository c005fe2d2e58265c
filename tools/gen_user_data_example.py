"""An example of a user's own identification data in script B.4's layout
(crates/thesis/examples/user_data/act_data01.csv; scenario crates/thesis/examples/user_data/scenario.toml).

A line that is not cefas' model: voltage -> pressure at (-1.25,0) is 2.0e6 * 4 / (s + 2)^2 Pa/V and
at (0,0) 3.0e6 * 1.5 / (s + 1.5) Pa/V, both zero-order-hold sampled at Ts = 0.1 s (scipy), driven by a seeded
random binary 0/10 V signal (pressures stay positive, so B.4's clipping of negative
pressures leaves the data linear) of 1001 samples (held 3 samples), with seeded white measurement noise of 1e4 Pa; the
load movement column is the integrated voltage (m). Columns: time (s), pressure at (-1.25,0) (Pa), pressure at
(0,0) (Pa), actuator movement (m) as in B.4's act_data01.xlsx, and the input voltage u (V), which B.4 loads
from u_input.mat.
Run: tools/.venv/bin/python tools/gen_user_data_example.py
"""
import os

import numpy as np
from scipy import signal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "thesis", "examples", "user_data", "act_data01.csv")
TS, N = 0.1, 1001
rng = np.random.default_rng(7)
u = np.repeat(np.where(rng.random(N // 3 + 1) < 0.5, 0.0, 10.0), 3)[:N]


def simulate(num, den):
    d = signal.cont2discrete((num, den), TS, method="zoh")
    return signal.lfilter(np.ravel(d[0]), d[1], u)


p1 = simulate([2.0e6 * 4.0], [1.0, 4.0, 4.0]) + 1e4 * rng.standard_normal(N)
p2 = simulate([3.0e6 * 1.5], [1.0, 1.5]) + 1e4 * rng.standard_normal(N)
x = np.cumsum(u) * 1e-5 * TS
t = np.arange(N) * TS
with open(OUT, "w") as f:
    f.write("time_s,pressure_m125_0_pa,pressure_0_0_pa,la_movement_m,u_v\n")
    for k in range(N):
        f.write(f"{t[k]:.1f},{p1[k]:.6e},{p2[k]:.6e},{x[k]:.6e},{u[k]:.1f}\n")
print(OUT, N)
