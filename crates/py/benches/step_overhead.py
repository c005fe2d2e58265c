"""Overhead of the Python binding (docs/benchmarks.md, "Python"): `cefas.step` on the linear actuator from
Python, the same call from Rust (benches/step_rust.rs, a separate process), and python-control's
`control.step_response` on the same model and grid, in alternating rounds on one machine.

    CARGO_TARGET_DIR=/work/target-py maturin build --release -o /tmp/wheels && pip install /tmp/wheels/cefas-*.whl
    CARGO_TARGET_DIR=/work/target-py cargo bench -p cefas-py --bench step_rust --no-run
    python crates/py/benches/step_overhead.py --rust-bin "$(ls -t /work/target-py/release/deps/step_rust-* | grep -v '\\.d$' | head -1)"

Prints per-call medians of each round and the ratios python/rust and control/python.
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import cefas
from cefas import _cefas


def median_call(fn, calls):
    for _ in range(min(20, calls)):
        fn()
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rust-bin", required=True)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--calls", type=int, default=400)
    ap.add_argument("--control-calls", type=int, default=20)
    ap.add_argument("--plain-malloc", action="store_true",
                    help="run the Rust process with glibc's default malloc thresholds (see below)")
    ap.add_argument("--grid", type=float, nargs=2, metavar=("N", "T"), default=None,
                    help="N samples over T s (numpy linspace) instead of the automatic grid")
    a = ap.parse_args()
    act = cefas.plants.actuator()
    if a.grid:
        n, tf = int(a.grid[0]), a.grid[1]
        t = np.linspace(0.0, tf, n)
        extra = [str(n), repr(tf)]
    else:
        t = _cefas.time_grid(act, None, None, "step")
        extra = []
    try:
        import control
    except ImportError:
        control = None
    pc = control.ss(act.A, act.B, act.C, act.D) if control else None
    rows = []
    for k in range(a.rounds):
        # A fresh Rust process trims and re-maps its freed response buffers on every call (glibc's mmap and trim
        # thresholds); the Python process, its heap top held by Python objects, reuses them. The same thresholds
        # for the Rust process put both in that steady state (--plain-malloc: glibc's defaults).
        env = dict(os.environ)
        if not a.plain_malloc:
            env.update(MALLOC_MMAP_THRESHOLD_="1000000000", MALLOC_TRIM_THRESHOLD_="1000000000")
        out = json.loads(subprocess.run([a.rust_bin, str(a.calls), *extra], capture_output=True, text=True,
                                        check=True, env=env).stdout)
        assert out["samples"] == len(t)
        rust = out["median_s"]
        py = median_call(lambda: cefas.step(act, t), a.calls)
        raw = median_call(lambda: _cefas.step(act, t, False, True), a.calls)
        ctl = median_call(lambda: control.step_response(pc, T=t), a.control_calls) if pc is not None else float("nan")
        rows.append((rust, py, raw, ctl))
        print(f"round {k + 1}: rust {rust * 1e6:9.1f} us  cefas.step {py * 1e6:9.1f} us  _cefas.step "
              f"{raw * 1e6:9.1f} us  control.step_response {ctl * 1e6:11.1f} us")
    ratios = [p / r for r, p, _, _ in rows]
    print("per-round python/rust: " + ", ".join(f"{x:.3f}" for x in ratios)
          + f"; median {statistics.median(ratios):.3f}")
    print("per-round control/python: " + ", ".join(f"{c / p:.0f}" for _, p, _, c in rows))
    rust, py, raw, ctl = (statistics.median(c) for c in zip(*rows))
    print(f"samples {len(t)}; load average {os.getloadavg()[0]:.2f}")
    print(f"median: rust {rust * 1e6:.1f} us, python {py * 1e6:.1f} us ({100 * (py / rust - 1):+.1f} %), raw "
          f"{raw * 1e6:.1f} us ({100 * (raw / rust - 1):+.1f} %), python-control {ctl * 1e6:.1f} us "
          f"({ctl / py:.0f}x cefas.step)")


if __name__ == "__main__":
    main()
