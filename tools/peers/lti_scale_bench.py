"""Peer benchmark for crates/lti/benches/scale.rs: python-control 0.10.1 on the same rss models
(crates/lti/tests/data/scale_fixtures.json, written by tools/gen_lti_scale.py).

For each model (10, 50, 100, 300, 500 states) the work of cefas' analyze_model, as python-control offers it:
poles (control.poles), zeros (control.zeros), DC gain (control.dcgain), controllability and observability
(numpy.linalg.matrix_rank of control.ctrb / control.obsv: python-control has no staircase without slycot),
stability margins (control.stability_margins, which converts the model to a transfer function) and
control.step_info. Each part is timed on its own (best of 3), and a part that raises is reported as such.

Prints JSON. Run: tools/.venv/bin/python tools/peers/lti_scale_bench.py [--max-n 500]
"""
import argparse
import json
import os
import time
import warnings

import numpy as np
import control as ct

warnings.simplefilter("ignore")
FIX = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "lti", "tests", "data", "scale_fixtures.json")


def best_of(fn, repeat=3):
    times = []
    err = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            fn()
        except Exception as e:  # noqa: BLE001 - a failed part is a result too
            err = f"{type(e).__name__}: {e}"
        times.append(time.perf_counter() - t0)
    return {"best_s": min(times), "error": err}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-n", type=int, default=500)
    args = ap.parse_args()
    with open(FIX) as f:
        fx = json.load(f)
    out = {"python_control": ct.__version__, "numpy": np.__version__, "models": []}
    for m in fx["models"]:
        n = m["n"]
        if n > args.max_n:
            continue
        A, B, C, D = (np.array(m[k], dtype=float) for k in ("a", "b", "c", "d"))
        sys = ct.ss(A, B, C, D)
        parts = {
            "poles": lambda: ct.poles(sys),
            "zeros": lambda: ct.zeros(sys),
            "dcgain": lambda: ct.dcgain(sys),
            "ctrb_obsv_rank": lambda: (np.linalg.matrix_rank(ct.ctrb(A, B)), np.linalg.matrix_rank(ct.obsv(A, C))),
            "stability_margins": lambda: ct.stability_margins(sys),
            "step_info": lambda: ct.step_info(sys),
        }
        res = {k: best_of(fn, repeat=1 if n >= 300 else 3) for k, fn in parts.items()}
        total = sum(r["best_s"] for r in res.values())
        out["models"].append({"n": n, "parts": res, "total_s": total})
        print(f"n={n}: total {total:.3f} s", flush=True)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
