"""Monte Carlo over plant parameters: the linear actuator's load mass, screw stiffness and damping and the
armature resistance each within +-20 % of table 3.2, 64 samples; the closed position loop's rise time and
overshoot under a proportional gain, gathered into one table.

    python examples/python/monte_carlo_actuator.py            # local
    python examples/python/monte_carlo_actuator.py --ray      # ray.init() on this machine
    python examples/python/monte_carlo_actuator.py --ray --address auto   # a running cluster
"""

import argparse

import numpy as np

import cefas
from cefas.sweep import seeded_samples

NOMINAL = {
    "load_mass_kg": 2000.0,
    "screw_stiffness_n_per_m": 1.8e5,
    "screw_damping_n_s_per_m": 1.2e3,
    "resistance_ohm": 2.2,
}


def sample(params):
    g = cefas.plants.actuator(params)  # voltage -> load position (m)
    cl = cefas.feedback(g * 20.0, 1)  # proportional position loop, 20 V/m
    info = cefas.stepinfo(cl)
    slowest = float(np.max(np.real(cefas.poles(cl))))
    return {"rise_time_s": info.rise_time, "overshoot_pct": info.overshoot, "slowest_pole": slowest}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ray", action="store_true")
    ap.add_argument("--address", default=None)
    ap.add_argument("-n", type=int, default=64)
    a = ap.parse_args()
    params = seeded_samples(a.n, seed=1, nominal=NOMINAL, spread=0.2)
    res = cefas.sweep(sample, params, backend="ray" if a.ray else "local", address=a.address)
    rows = res.table()
    rt = np.array([r["rise_time_s"] for r in rows])
    os_ = np.array([r["overshoot_pct"] for r in rows])
    print(f"{len(rows)} samples: rise time {rt.min():.3f}..{rt.max():.3f} s (median {np.median(rt):.3f}), "
          f"overshoot {os_.min():.2f}..{os_.max():.2f} %")
    try:
        print(res.to_pandas().describe().T)
    except ImportError:
        pass


if __name__ == "__main__":
    main()
