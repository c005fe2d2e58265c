"""Identification over many data sets: 12 simulated experiments on tf21_sys (different PRBS-like inputs and
noise seeds), each identified by tfest with 1..3 poles; the order with the best validation fit per data set,
gathered into one table.

    python examples/python/identify_datasets.py --ray
"""

import argparse

import numpy as np

import cefas

TS = 0.5
N = 800


def dataset(seed):
    """Input and noisy output of the identified tf21_sys (its registry plant, simulated open loop)."""
    rng = np.random.default_rng(seed)
    u = np.repeat(np.sign(rng.standard_normal(N // 8)), 8)
    sim = cefas.plants.simulate("tf21_sys", u, TS)
    y = sim.y[0, 1:]
    y = y + 0.01 * np.std(y) * rng.standard_normal(N)
    return u, y


def identify(p):
    u, y = dataset(p["seed"])
    est = cefas.iddata(y[: N // 2], u[: N // 2], TS)
    val = cefas.iddata(y[N // 2:], u[N // 2:], TS)
    out = {}
    for n in (1, 2, 3):
        m = cefas.tfest(est, n, max(n - 1, 0))
        out[f"fit_{n}"] = cefas.compare(val, m).fit
    out["best_order"] = max((1, 2, 3), key=lambda n: out[f"fit_{n}"])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ray", action="store_true")
    ap.add_argument("--address", default=None)
    a = ap.parse_args()
    res = cefas.sweep(identify, [{"seed": s} for s in range(12)], backend="ray" if a.ray else "local",
                      address=a.address)
    for row in res.table():
        print({k: (round(v, 2) if isinstance(v, float) else v) for k, v in row.items()})


if __name__ == "__main__":
    main()
