"""Golden first moves for cefas-control's MPC (crates/control/tests/data/mpc_fixtures.json).

Each case is an LTI model, the MPC settings (in cefas' MpcParams field names), and one sample's data: the plant
state estimate x, the disturbance estimate d, the input applied last u_prev and the reference r. This script
writes the MPC problem itself from the model matrices, independently of cefas (it does not read cefas' QP):

  - a continuous model is discretized with a zero-order hold by scipy.linalg.expm of [[A, B], [0, 0]] Ts;
  - the disturbance model (output: Bd = 0, Cd = I; input: Bd = B, Cd = 0) is built here;
  - the steady-state target (x_s, u_s) is the minimum-norm solution of
        [[I - A, -B], [C, 0]] [x_s; u_s] = [Bd d; r - Cd d]        (numpy.linalg.lstsq)
  - the QP is stated in cvxpy in its natural (state, input and slack variables) form
        min  sum_{i=1..Np} |C x_i + Cd d - r|^2_Qy + sum_{i=0..Np-1} |u_{s(i)} - u_s|^2_Ru
             + sum_{j=0..Nc-1} |u_j - u_{j-1}|^2_S + rho1 sum(eps) + rho2 |eps|^2,   s(i) = min(i, Nc - 1)
        s.t. x_0 = x, x_{i+1} = A x_i + B u_{s(i)} + Bd d, u_{-1} = u_prev,
             u_min <= u_j <= u_max, du_min <= u_j - u_{j-1} <= du_max      (j < Nc),
             y_min - eps <= C x_i + Cd d <= y_max + eps (i = 1..Np), eps >= 0 (one slack per limited output)
    and solved twice, by Clarabel and by OSQP (polished), Clarabel at 1e-12 (gap and feasibility), OSQP at
    1e-10 with polishing; the two first moves must agree to 1e-6 (the difference is stored) and Clarabel's is
    stored.

Run: tools/.venv/bin/python tools/gen_mpc.py   (tools/setup-venv.sh mpc installs cvxpy, clarabel and osqp)
"""
import json
import os

import cvxpy as cp
import numpy as np
import scipy.linalg as sla

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "control", "tests", "data", "mpc_fixtures.json")


def m2(x):
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return [[float(v) for v in row] for row in x]


def zoh(a, b, ts):
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = a
    big[:n, n:] = b
    e = sla.expm(big * ts)
    return e[:n, :n], e[:n, n:]


def full(v, n, default):
    return np.array(v if v else [default] * n, dtype=float)


def solve_case(case, solver):
    mdl = case["model"]
    p = case["params"]
    a, b, c = (np.array(mdl[k], dtype=float) for k in ("a", "b", "c"))
    if mdl["ts"] is None:
        a, b = zoh(a, b, p["ts"])
    nx, nu = b.shape
    ny = c.shape[0]
    dm = p.get("disturbance_model", "output")
    if dm == "output":
        bd, cd = np.zeros((nx, ny)), np.eye(ny)
    elif dm == "input":
        bd, cd = b.copy(), np.zeros((ny, nu))
    else:
        raise ValueError(dm)
    x0 = np.array(case["x"], dtype=float)
    d = np.array(case["d"], dtype=float)
    u_prev = np.array(case["u_prev"], dtype=float)
    r = np.array(case["r"], dtype=float)
    n_p, n_c = p["prediction_horizon"], p["control_horizon"]
    qy = full(p.get("output_weight"), ny, 1.0)
    ru = full(p.get("input_weight"), nu, 0.0)
    s = full(p.get("input_rate_weight"), nu, 0.1)
    u_min = full(p.get("u_min"), nu, -np.inf)
    u_max = full(p.get("u_max"), nu, np.inf)
    du_min = full(p.get("du_min"), nu, -np.inf)
    du_max = full(p.get("du_max"), nu, np.inf)
    y_min = full(p.get("y_min"), ny, -np.inf)
    y_max = full(p.get("y_max"), ny, np.inf)
    rho1 = p.get("slack_l1_weight", 1e5)
    rho2 = p.get("slack_l2_weight", 0.0)

    # steady-state target (every output has a positive weight in these cases)
    assert np.all(qy > 0)
    mt = np.block([[np.eye(nx) - a, -b], [c, np.zeros((ny, nu))]])
    rhs = np.concatenate([bd @ d, r - cd @ d])
    zt = np.linalg.lstsq(mt, rhs, rcond=None)[0]
    us = zt[nx:]

    limited = [o for o in range(ny) if np.isfinite(y_min[o]) or np.isfinite(y_max[o])]
    u = cp.Variable((n_c, nu))
    x = cp.Variable((n_p + 1, nx))
    cons = [x[0] == x0]
    cost = 0
    eps = cp.Variable(len(limited)) if limited else None
    for i in range(n_p):
        j = min(i, n_c - 1)
        cons.append(x[i + 1] == a @ x[i] + b @ u[j] + bd @ d)
        y = c @ x[i + 1] + cd @ d
        cost += cp.sum(cp.multiply(qy, cp.square(y - r)))
        cost += cp.sum(cp.multiply(ru, cp.square(u[j] - us)))
        for k, o in enumerate(limited):
            if np.isfinite(y_max[o]):
                cons.append(y[o] <= y_max[o] + eps[k])
            if np.isfinite(y_min[o]):
                cons.append(y[o] >= y_min[o] - eps[k])
    for j in range(n_c):
        du = u[j] - (u[j - 1] if j > 0 else u_prev)
        cost += cp.sum(cp.multiply(s, cp.square(du)))
        for k in range(nu):
            if np.isfinite(u_max[k]):
                cons.append(u[j, k] <= u_max[k])
            if np.isfinite(u_min[k]):
                cons.append(u[j, k] >= u_min[k])
            if np.isfinite(du_max[k]):
                cons.append(du[k] <= du_max[k])
            if np.isfinite(du_min[k]):
                cons.append(du[k] >= du_min[k])
    if limited:
        cons.append(eps >= 0)
        cost += rho1 * cp.sum(eps) + rho2 * cp.sum_squares(eps)
    prob = cp.Problem(cp.Minimize(cost), cons)
    if solver == "clarabel":
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, max_iter=500)
    else:
        prob.solve(solver=cp.OSQP, eps_abs=1e-10, eps_rel=1e-10, polishing=True, max_iter=400_000)
    assert prob.status in ("optimal", "optimal_inaccurate"), (case["name"], solver, prob.status)
    # which limits are active at the optimum
    uv = u.value
    act = {
        "u_limit": int(np.sum(np.isclose(uv, u_max, atol=1e-7)) + np.sum(np.isclose(uv, u_min, atol=1e-7))),
        "rate_limit": 0,
        "y_limit": 0,
    }
    dus = np.diff(np.vstack([u_prev, uv]), axis=0)
    act["rate_limit"] = int(np.sum(np.isclose(dus, du_max, atol=1e-7)) + np.sum(np.isclose(dus, du_min, atol=1e-7)))
    ys = (c @ x.value[1:].T).T + cd @ d
    eps_v = np.maximum(eps.value, 0.0) if limited else np.zeros(0)
    for k, o in enumerate(limited):
        act["y_limit"] += int(np.sum(np.isclose(ys[:, o], y_max[o] + eps_v[k], atol=1e-6)))
        act["y_limit"] += int(np.sum(np.isclose(ys[:, o], y_min[o] - eps_v[k], atol=1e-6)))
    return {
        "u0": [float(v) for v in uv[0]],
        "objective": float(prob.value),
        "slack_max": float(eps_v.max()) if limited else 0.0,
        "us": [float(v) for v in us],
        "active": act,
    }


CASES = [
    {
        "name": "mimo_2x2_continuous",
        "about": "two coupled second-order channels, continuous model sampled at 0.2 s; input weights on the "
        "target, loose limits, an output-disturbance estimate",
        "model": {
            "a": [[-1.0, 0.5, 0.0, 0.0], [0.0, -2.0, 0.0, 0.3], [0.2, 0.0, -0.5, 1.0], [0.0, 0.0, -1.0, -1.5]],
            "b": [[0.0, 0.2], [1.0, 0.0], [0.0, 0.0], [0.3, 1.0]],
            "c": [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
            "d": [[0.0, 0.0], [0.0, 0.0]],
            "ts": None,
        },
        "params": {
            "ts": 0.2,
            "prediction_horizon": 12,
            "control_horizon": 3,
            "output_weight": [1.0, 2.0],
            "input_weight": [0.1, 0.05],
            "input_rate_weight": [0.5, 0.2],
            "u_min": [-10.0, -10.0],
            "u_max": [10.0, 10.0],
            "du_min": [-5.0, -5.0],
            "du_max": [5.0, 5.0],
            "disturbance_model": "output",
        },
        "x": [0.3, -0.2, 0.1, 0.5],
        "d": [0.05, -0.1],
        "u_prev": [0.2, -0.1],
        "r": [1.0, -0.5],
    },
    {
        "name": "siso_input_limit",
        "about": "discrete double pole at 0.9; a large reference step drives the input to its upper limit in the "
        "horizon (rate limit active at the first move)",
        "model": {
            "a": [[1.8, -0.81], [1.0, 0.0]],
            "b": [[1.0], [0.0]],
            "c": [[0.1, 0.05]],
            "d": [[0.0]],
            "ts": 0.1,
        },
        "params": {
            "prediction_horizon": 15,
            "control_horizon": 5,
            "output_weight": [1.0],
            "input_weight": [0.0],
            "input_rate_weight": [0.05],
            "u_min": [-1.5],
            "u_max": [1.5],
            "du_min": [-0.6],
            "du_max": [0.6],
            "disturbance_model": "output",
        },
        "x": [0.0, 0.0],
        "d": [0.0],
        "u_prev": [0.5],
        "r": [3.0],
    },
    {
        "name": "mimo_input_limit_inside",
        "about": "the 2x2 model sampled at 0.2 s with a tight upper limit on input 1 that is active later in the "
        "horizon while the first move lies strictly inside the limits",
        "model": {
            "a": [[-1.0, 0.5, 0.0, 0.0], [0.0, -2.0, 0.0, 0.3], [0.2, 0.0, -0.5, 1.0], [0.0, 0.0, -1.0, -1.5]],
            "b": [[0.0, 0.2], [1.0, 0.0], [0.0, 0.0], [0.3, 1.0]],
            "c": [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
            "d": [[0.0, 0.0], [0.0, 0.0]],
            "ts": None,
        },
        "params": {
            "ts": 0.2,
            "prediction_horizon": 12,
            "control_horizon": 4,
            "output_weight": [1.0, 1.0],
            "input_weight": [0.0, 0.0],
            "input_rate_weight": [1.0, 1.0],
            "u_min": [-3.0, -3.0],
            "u_max": [1.2, 3.0],
            "disturbance_model": "input",
        },
        "x": [0.0, 0.0, 0.0, 0.0],
        "d": [0.1, 0.0],
        "u_prev": [0.0, 0.0],
        "r": [1.0, 0.5],
    },
    {
        "name": "siso_output_limit",
        "about": "a reference above the soft output limit: the limit is active and holds (zero slack)",
        "model": {
            "a": [[0.9, 0.1], [0.0, 0.8]],
            "b": [[0.0], [0.5]],
            "c": [[1.0, 0.0]],
            "d": [[0.0]],
            "ts": 0.1,
        },
        "params": {
            "prediction_horizon": 10,
            "control_horizon": 3,
            "output_weight": [1.0],
            "input_rate_weight": [0.05],
            "y_max": [0.8],
            "slack_l1_weight": 1000.0,
            "disturbance_model": "output",
        },
        "x": [0.5, 0.2],
        "d": [0.0],
        "u_prev": [0.3],
        "r": [1.0],
    },
    {
        "name": "siso_output_limit_infeasible",
        "about": "the state is already past the soft output limit: the next outputs cannot meet it, the slack "
        "relaxes it by the least amount (exact L1 penalty)",
        "model": {
            "a": [[0.9, 0.1], [0.0, 0.8]],
            "b": [[0.0], [0.5]],
            "c": [[1.0, 0.0]],
            "d": [[0.0]],
            "ts": 0.1,
        },
        "params": {
            "prediction_horizon": 10,
            "control_horizon": 3,
            "output_weight": [1.0],
            "input_rate_weight": [0.05],
            "u_min": [-2.0],
            "u_max": [2.0],
            "y_max": [0.8],
            "slack_l1_weight": 1000.0,
            "slack_l2_weight": 1.0,
            "disturbance_model": "output",
        },
        "x": [1.2, 0.4],
        "d": [0.05],
        "u_prev": [0.0],
        "r": [0.6],
    },
]


def main():
    out = {"generator": "tools/gen_mpc.py", "cvxpy": cp.__version__, "cases": []}
    import clarabel
    import osqp
    out["clarabel"] = clarabel.__version__
    out["osqp"] = osqp.__version__
    for case in CASES:
        ref = solve_case(case, "clarabel")
        chk = solve_case(case, "osqp")
        diff = float(np.max(np.abs(np.array(ref["u0"]) - np.array(chk["u0"]))))
        assert diff < 1e-6, (case["name"], ref["u0"], chk["u0"])
        rec = dict(case)
        rec["expected"] = ref
        rec["expected"]["osqp_u0_diff"] = diff
        out["cases"].append(rec)
        print(f"{case['name']}: u0 = {ref['u0']}, J = {ref['objective']:.9g}, slack = {ref['slack_max']:.3g}, "
              f"active = {ref['active']}, |clarabel - osqp| = {diff:.1e}")
    with open(OUT, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print("wrote", OUT)


if __name__ == "__main__":
    main()
