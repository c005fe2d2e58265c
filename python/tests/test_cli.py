"""The package against the command line on the same inputs: the same library functions, so the same numbers
to the last bit (JSON floats are printed shortest-round-trip, so they parse back exactly)."""

import json
import subprocess

import numpy as np
import pytest

import cefas
from cefas import _cefas

MODELS = {
    "tf71": {"tf": {"num": [1625.0, -1295.0], "den": [1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 0.000202]}, "ts": None},
    "second_order": {"tf": {"num": [1.0], "den": [1.0, 0.6, 1.0]}, "ts": None},
    "disc": {"tf": {"num": [0.1, 0.05], "den": [1.0, -1.2, 0.5]}, "ts": 0.1},
    "ss2x1": {"ss": {"a": [[-1.0, 2.0], [-3.0, -4.0]], "b": [[1.0], [0.5]], "c": [[1.0, 0.0], [0.0, 1.0]],
                     "d": [[0.0], [0.0]]}, "ts": None},
}


def run(bin_, *args):
    p = subprocess.run([bin_, *map(str, args)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def floats(v):
    """The CLI's JSON numbers, with its names for non-finite values."""
    if isinstance(v, list):
        return [floats(x) for x in v]
    if isinstance(v, str):
        return {"inf": np.inf, "-inf": -np.inf, "nan": np.nan}[v]
    return v


@pytest.mark.parametrize("name", sorted(MODELS))
def test_step_equals_cli(cefas_bin, tmp_path, name):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(MODELS[name]))
    sys = _cefas.model_from_json(path.read_text())
    # automatic grid
    cli = run(cefas_bin, "lti", "step", path)
    t, y = cefas.step(sys)
    np.testing.assert_array_equal(t, np.array(cli["t"]))
    y = y.reshape(sys.noutputs, sys.ninputs, -1)
    np.testing.assert_array_equal(y, np.array(floats(cli["y"])))
    # given final time and step
    cli = run(cefas_bin, "lti", "step", path, "--t-final", 7.5, "--dt", 0.05 if sys.dt is None else sys.dt)
    tg = _cefas.time_grid(sys, 7.5, 0.05 if sys.dt is None else sys.dt, "step")
    t, y = cefas.step(sys, tg)
    np.testing.assert_array_equal(t, np.array(cli["t"]))
    np.testing.assert_array_equal(y.reshape(sys.noutputs, sys.ninputs, -1), np.array(floats(cli["y"])))


@pytest.mark.parametrize("name", ["tf71", "second_order", "disc"])
def test_analysis_equals_cli(cefas_bin, tmp_path, name):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(MODELS[name]))
    sys = _cefas.model_from_json(path.read_text())
    cli = run(cefas_bin, "lti", "analyze", path)
    poles = np.array([complex(re, im) for re, im in floats(cli["poles"])])
    np.testing.assert_array_equal(np.sort_complex(cefas.poles(sys)), np.sort_complex(poles))
    zeros = np.array([complex(re, im) for re, im in floats(cli["zeros"])])
    np.testing.assert_array_equal(np.sort_complex(cefas.zeros(sys)), np.sort_complex(zeros))
    m = cefas.margin(sys)
    cm = {k: floats(v) for k, v in cli["margins"].items()}
    np.testing.assert_array_equal([m.gm, m.pm], [cm["gain_margin"], cm["phase_margin"]])
    si = cefas.stepinfo(sys)
    if "error" not in cli["step_info"]:
        np.testing.assert_array_equal([si.rise_time, si.overshoot], [floats(cli["step_info"]["rise_time"]),
                                                                     floats(cli["step_info"]["overshoot"])])


def test_care_and_dare_equal_cli(cefas_bin, tmp_path):
    a = [[0.0, 1.0], [-2.0, -0.3]]
    b = [[0.0], [1.0]]
    q = [[1.0, 0.0], [0.0, 2.0]]
    r = [[0.5]]
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"a": a, "b": b, "q": q, "r": r}))
    for kind, fn in (("care", cefas.care), ("dare", cefas.dare)):
        if kind == "dare":
            path.write_text(json.dumps({"a": [[0.9, 0.1], [0.0, 0.8]], "b": b, "q": q, "r": r}))
            sol = fn([[0.9, 0.1], [0.0, 0.8]], b, q, r)
        else:
            sol = fn(a, b, q, r)
        cli = run(cefas_bin, "riccati", kind, path, "--json")
        np.testing.assert_array_equal(sol.X, np.array(cli["x"]))
        assert sol.residual == floats(cli["residual"])
        assert sol.condition == floats(cli["condition"])


TINY = {
    "agent": {"actor_hidden": [8], "critic_state_hidden": [8], "critic_common": 8, "minibatch": 16,
              "buffer_length": 1000, "learning_starts": 16},
    "env": {"final_time": 20.0},
    "train": {"max_episodes": 2, "eval_every": 0, "eval_references": 2},
}


def toml_of(d):
    lines = []
    for table, kv in d.items():
        lines.append(f"[{table}]")
        for k, v in kv.items():
            lines.append(f"{k} = {json.dumps(v)}")
    return "\n".join(lines) + "\n"


def test_train_equals_cli(cefas_bin, tmp_path):
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(toml_of(TINY))
    cli = run(cefas_bin, "train", "--plant", "tf21_sys", "--seed", 3, "--out", tmp_path / "run", "--config", cfg,
              "--json")
    r = cefas.train("tf21_sys", seed=3, config=TINY)
    assert r.weights_checksum == cli["weights_checksum"]
    assert r.policy_checksum == cli["policy_checksum"]
    assert len(r.log) == cli["episodes"]
    assert r.final_average_reward == floats(cli["final_average_reward"])
    ev = cefas.evaluate(r, "tf21_sys")  # the CLI's 20 references, seed 2024
    assert ev.summary["mean_iae"] == floats(cli["evaluation"]["mean_iae"])


def test_control_line_equals_cli(cefas_bin, tmp_path):
    """`cefas.control_line` and `cefas control line --json` on the same settings and line parameters: the
    same figures (the LQG has no solver timings, so every number is deterministic)."""
    cfg = tmp_path / "short.toml"
    cfg.write_text("[scenario]\npressure_step_duration_s = 2.0\n")
    params = tmp_path / "line.toml"
    params.write_text("[actuator]\nvoltage_limit_v = 12.0\n")
    cli = run(cefas_bin, "control", "line", "--controller", "lqg", "--scenario", "pressure-step",
              "--config", cfg, "--params", params, "--json")
    r = cefas.control_line("lqg", "pressure-step", config={"scenario": {"pressure_step_duration_s": 2.0}},
                           params={"actuator": {"voltage_limit_v": 12.0}})
    assert r["outputs"] == cli["outputs"]
    assert r["limits"] == cli["limits"] and r["limits"]["voltage"] == [-12.0, 12.0]
    assert r["constraint_violations"] == cli["constraint_violations"]
    tr = r["trajectory"]
    assert tr["t"].shape == (101,) and len(tr["inputs"]) == 3 and len(tr["outputs"]) == 2
    assert np.all(np.abs(tr["inputs"][0]["values"]) <= 12.0)
    assert isinstance(tr["outputs"][0]["reference"], np.ndarray)
