"""How fast can a PIDF settle the linearized line? A global search, independent of cefas' pidtune.

Input: the JSON of `cefas model line --target 50 --json` (its `transfer_function`: voltage deviation -> mean
pressure deviation in MPa). The search (scipy differential evolution, seed 1) minimizes the ITAE of the unit
closed-loop step over 2 s for the parallel PIDF C = Kp + Ki/s + Kd s/(Tf s + 1), subject to Ms <= MS_MAX (a
penalty), over log-scaled gains; it then reports the 2 % settling time, overshoot and margins (python-control).

Run: cargo run --release -p cefas -- model line --target 50 --json > /tmp/line50.json
     tools/.venv/bin/python tools/line_pid_search.py /tmp/line50.json 2 3 6
Measured 2026-12-12 (docs/validation.md, PID section): Ms <= 2: 2.02 s; Ms <= 3: 2.20 s; Ms <= 6: 2.20 s.
"""
import json
import sys

import control as ct
import numpy as np
from scipy.optimize import differential_evolution


def main():
    d = json.load(open(sys.argv[1]))["transfer_function"]
    num, den = np.array(d["num"]), np.array(d["den"])
    w = np.logspace(-2, 4, 3000)
    t = np.linspace(0, 2, 2001)

    def parts(p):
        kp, ki, kd, tf = p
        return np.array([kd + kp * tf, kp + ki * tf, ki]), np.array([tf, 1.0, 0.0])

    def cost(x, ms_max):
        cn, cd = parts(np.exp(x))
        char = np.polyadd(np.polymul(cd, den), np.polymul(cn, num))
        if np.max(np.roots(char).real) >= -1e-6:
            return 1e3
        lw = np.polyval(np.polymul(cn, num), 1j * w) / np.polyval(np.polymul(cd, den), 1j * w)
        ms = np.max(np.abs(1 / (1 + lw)))
        _, y = ct.step_response(ct.tf(np.polymul(cn, num), char), t)
        return np.trapezoid(t * np.abs(y - 1), t) + 10 * max(0.0, ms - ms_max)

    bounds = list(zip(np.log([1e-6, 1e-7, 1e-8, 1e-4]), np.log([1e-1, 1e-1, 1e-2, 1.0])))
    for ms_max in [float(a) for a in sys.argv[2:]] or [2.0]:
        r = differential_evolution(cost, bounds, args=(ms_max,), seed=1, maxiter=60, popsize=20, tol=1e-6, polish=False)
        p = np.exp(r.x)
        cn, cd = parts(p)
        loop = ct.tf(np.polymul(cn, num), np.polymul(cd, den))
        tt = np.linspace(0, 4, 4001)
        _, y = ct.step_response(ct.feedback(loop, 1), tt)
        info = ct.step_info(y, tt)
        gm, pm, _, _, wgc, _ = ct.stability_margins(loop)
        print(json.dumps({"ms_max": ms_max, "kp": p[0], "ki": p[1], "kd": p[2], "tf": p[3],
                          "settling_time": info["SettlingTime"], "overshoot": info["Overshoot"],
                          "phase_margin": pm, "gain_margin": gm, "crossover": wgc}))


if __name__ == "__main__":
    main()
