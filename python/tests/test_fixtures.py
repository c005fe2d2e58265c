"""The package against python-control 0.10.1 / scipy 1.15.3 on the committed LTI fixtures (the values the Rust
tests use: tools/gen_lti_analysis.py, gen_lti_response.py, gen_lq.py, gen_riccati.py). Tolerances are the Rust
suites' (crates/lti/tests/suite/*.rs, crates/control/tests/suite/lqr.rs)."""

import json

import numpy as np
import pytest

import cefas
from cefas import _cefas


def model_of(entry):
    if "model" in entry:
        return _cefas.model_from_json(json.dumps(entry["model"]))
    s = entry["ss"]
    return cefas.ss(s["a"], s["b"], s["c"], s["d"], entry.get("ts"))


def cplx(pairs):
    return np.array([complex(re, im) for re, im in pairs])


def match_roots(got, ref, tol):
    """Every reference root has a distinct computed root within tol (relative to max(1, |root|))."""
    got = list(got)
    assert len(got) == len(ref), (got, ref)
    for r in ref:
        d = [abs(g - r) for g in got]
        k = int(np.argmin(d))
        assert d[k] <= tol * max(1.0, abs(r)), f"root {r}: nearest {got[k]} ({d[k]:.2e})"
        got.pop(k)


def num(v, inf=True):
    """JSON null: infinite (margins) or NaN (frequencies), as crates/lti/tests/suite/margins.rs reads it."""
    if v is None:
        return float("inf") if inf else float("nan")
    if isinstance(v, str):
        return float(v)
    return float(v)


def test_poles_and_zeros_match_python_control(lti_fixture):
    fx = lti_fixture("analysis_fixtures")
    n = 0
    for s in fx["systems"]:
        sys = model_of(s)
        # multiple poles are determined to eps^(1/k) only (crates/lti/tests/suite/analysis.rs)
        tol = 1e-2 if s["name"] in ("high_order6", "third_order_lag") else 1e-7
        match_roots(cefas.poles(sys), cplx(s["poles"]), tol)
        match_roots(cefas.zeros(sys), cplx(s["zeros"]), 1e-6)
        n += 1
    assert n >= 25


def test_step_matches_python_control(lti_fixture):
    fx = lti_fixture("response_time")
    n = 0
    for case in fx["cases"]:
        sys = model_of(case)
        t_ref = np.array(case["t"])
        r = cefas.step_response(sys, t_ref, squeeze=False)
        ref = np.array(case["step"])
        assert r.y.shape == ref.shape, case["name"]
        for o in range(ref.shape[0]):
            for j in range(ref.shape[1]):
                scale = max(np.max(np.abs(ref[o, j])), 1e-300)
                e = np.max(np.abs(r.y[o, j] - ref[o, j])) / scale
                assert e < 1e-8, f"{case['name']} y{o}u{j}: {e:.2e}"
        # the (t, y) form
        t, y = cefas.step(sys, t_ref)
        np.testing.assert_array_equal(t, t_ref)
        n += 1
    assert n >= 25


def test_margins_match_python_control(lti_fixture):
    fx = lti_fixture("response_margins")
    n = 0
    for case in fx["cases"]:
        sys = model_of(case)
        m = cefas.stability_margins(sys)
        for key in ("gm", "pm", "sm", "wpc", "wgc", "wms"):
            ref = num(case[key], not key.startswith("w"))
            ours = getattr(m, key)
            tol = 1e-4 if key == "wms" else 1e-6
            same = (np.isnan(ref) and np.isnan(ours)) or ours == ref or abs(ours - ref) <= tol * max(abs(ref), 1e-12)
            same = same or (np.isinf(ours) and np.isinf(ref) and np.sign(ours) == np.sign(ref))
            assert same, f"{case['name']} {key}: {ours} vs python-control {ref}"
        gm, pm, wpc, wgc = cefas.margin(sys)
        assert (gm, pm) == (m.gm, m.pm)
        n += 1
    assert n >= 25


def rel_fro(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300)


def test_lqr_matches_python_control(lq_fixture):
    n = 0
    for s in lq_fixture["systems"]:
        cases = [(s["name"], s, s.get("ts"), s.get("lqr"))]
        if isinstance(s.get("sampled"), dict):
            cases.append((s["name"] + " sampled", s["sampled"], s["sampled"].get("ts"), s["sampled"].get("lqr")))
        for label, m, ts, gold in cases:
            if not isinstance(gold, dict):
                continue
            sys = cefas.ss(m["a"], m["b"], m["c"], m["d"], ts)
            q, r = np.eye(sys.nstates), np.eye(sys.ninputs)
            K, S, E = cefas.lqr(sys, q, r)
            assert rel_fro(K, gold["k"]) < 1e-8, label
            assert rel_fro(S, gold["s"]) < 1e-8, label
            match_roots(E, cplx(gold["poles"]), 1e-6)
            n += 1
    assert n >= 20


def test_care_meets_scipys_accuracy_demand(lti_fixture):
    """scipy's CAREX cases (scipy/linalg/tests/test_solvers.py) with scipy's demand on the residual
    ``X A + A^T X + Q - X B R^-1 B^T X`` (computed here with numpy), as crates/lti/tests/suite/care.rs; X against
    scipy's where the equation is well conditioned."""
    fx = lti_fixture("riccati_scipy_care")
    n = 0
    for c in fx["cases"]:
        if c["min_decimal"] is None:
            continue
        a, b, q, r = (np.atleast_2d(np.array(c[k], dtype=float)) for k in ("a", "b", "q", "r"))
        sol = cefas.care(a, b, q, r)
        x = sol.X
        res = x @ a + a.T @ x + q - x @ b @ np.linalg.solve(r, b.T @ x)
        assert np.max(np.abs(res)) < 1.5 * 10.0 ** (-c["min_decimal"]), (c["case"], np.max(np.abs(res)))
        if sol.condition < 1e6 and c["x_scipy"] is not None:
            assert rel_fro(x, c["x_scipy"]) < 1e-8 * max(sol.condition, 1.0), (c["case"], rel_fro(x, c["x_scipy"]))
        X, L, G = sol
        assert X is sol.X and sol.residual >= 0.0
        n += 1
    assert n >= 10


def test_care_on_the_lq_fixtures(lq_fixture):
    n = 0
    for s in lq_fixture["systems"]:
        gold = s.get("lqr")
        if s.get("ts") is not None or not isinstance(gold, dict) or "riccati_x" not in gold:
            continue
        a, b = np.array(s["a"]), np.array(s["b"])
        sol = cefas.care(a, b, np.eye(a.shape[0]), np.eye(b.shape[1]))
        assert rel_fro(sol.X, gold["riccati_x"]) < 1e-8, s["name"]
        assert sol.residual <= max(10 * gold.get("rel_residual", 0.0), 1e-12), (s["name"], sol.residual)
        n += 1
    assert n >= 10
