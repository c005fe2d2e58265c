"""Peer benchmark for crates/lti/benches/lti.rs: the same work in python-control 0.10.1.

- step response of the 7-state actuator (tools/lti_systems.py "actuator7") on 10 000 samples over 1 s;
- all stability margins of tf71 (stability_margins(returnall=True)).

Prints the median time per call (timeit, best of repeats) as JSON.
Run: tools/.venv/bin/python tools/peers/lti_bench.py
"""
import json
import os
import sys
import timeit

import numpy as np
import control as ct

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from lti_systems import systems  # noqa: E402


def main():
    s = systems()
    a = s["actuator7"]["ss"]
    act = ct.ss(np.array(a["a"]), np.array(a["b"]), np.array(a["c"]), np.array(a["d"]))
    t = np.linspace(0.0, 1.0, 10000)
    tf71 = ct.tf(s["tf71"]["tf"]["num"], s["tf71"]["tf"]["den"])
    out = {"python_control": ct.__version__, "numpy": np.__version__}
    for name, fn, number in [
        ("step_actuator7_10k", lambda: ct.step_response(act, T=t), 20),
        ("all_margins_tf71", lambda: ct.stability_margins(tf71, returnall=True), 200),
    ]:
        times = timeit.repeat(fn, number=number, repeat=7)
        per = sorted(x / number for x in times)
        out[name] = {"median_s": per[len(per) // 2], "min_s": per[0], "calls_per_repeat": number}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
