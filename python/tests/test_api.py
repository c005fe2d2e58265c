"""The rest of the surface, each against a closed form or an identity computed here (not by the code under
test), and the python-control conventions (unpacking, names, argument orders)."""

import pickle

import numpy as np
import pytest

import cefas

G1 = cefas.tf([1.0], [1.0, 1.0])  # 1/(s+1)


def test_step_of_a_first_order_lag_is_one_minus_exp():
    t = np.linspace(0.0, 5.0, 51)
    tt, y = cefas.step(G1, t)
    np.testing.assert_allclose(y, 1.0 - np.exp(-t), atol=1e-12)
    tt, y = cefas.impulse(G1, t)
    np.testing.assert_allclose(y, np.exp(-t), atol=1e-12)
    r = cefas.step_response(G1, t)
    t2, y2 = r
    assert t2 is r.t and y2.shape == (51,)


def test_models_and_connections():
    g = cefas.tf([2.0], [1.0, 3.0])
    assert g.kind == "tf" and g.dt is None and g.nstates == 1
    np.testing.assert_allclose(cefas.poles(cefas.feedback(g, 1)), [-5.0])
    assert sorted(np.real(cefas.poles(cefas.series(g, G1)))) == pytest.approx([-3.0, -1.0])
    assert cefas.dcgain(cefas.parallel(g, G1)) == pytest.approx(2.0 / 3.0 + 1.0)
    assert cefas.dcgain(g * G1) == pytest.approx(2.0 / 3.0)
    assert cefas.dcgain(g + 1) == pytest.approx(2.0 / 3.0 + 1.0)
    assert cefas.dcgain(-g) == pytest.approx(-2.0 / 3.0)
    assert cefas.dcgain(g.feedback()) == pytest.approx(2.0 / 5.0)
    s = cefas.ss(g)
    assert s.kind == "ss" and s.A.shape == (1, 1)
    z = cefas.zpk([], [-3.0], 2.0)
    assert cefas.dcgain(z) == pytest.approx(2.0 / 3.0)
    assert cefas.tf("s").num.tolist() == [1.0, 0.0]
    # python-control-like duck typing: anything with num/den or A/B/C/D
    class Fake:
        num = [[[1.0]]]
        den = [[[1.0, 1.0]]]
        dt = 0
    assert cefas.poles(Fake())[0] == pytest.approx(-1.0)


def test_pickle_round_trip():
    for m in (G1, cefas.ss([[-1.0, 0.0], [1.0, -2.0]], [[1.0], [0.0]], [[0.0, 1.0]], 0), cefas.c2d(G1, 0.1)):
        back = pickle.loads(pickle.dumps(m))
        assert back == m and back.dt == m.dt


def test_discretization_round_trip():
    d = cefas.c2d(G1, 0.1)
    assert d.dt == 0.1
    np.testing.assert_allclose(cefas.poles(d), [np.exp(-0.1)], rtol=1e-12)
    c = cefas.d2c(cefas.ss(d))
    np.testing.assert_allclose(cefas.poles(c), [-1.0], rtol=1e-10)
    dt = cefas.c2d(G1, 0.1, "tustin")
    np.testing.assert_allclose(cefas.poles(dt), [(1 - 0.05) / (1 + 0.05)], rtol=1e-12)


def test_minreal_balred_gram_hsvd_norm():
    g = cefas.tf([1.0, 2.0], [1.0, 3.0, 2.0])  # (s+2)/((s+1)(s+2)) = 1/(s+1)
    m = cefas.minreal(g)
    np.testing.assert_allclose(cefas.poles(m), [-1.0], atol=1e-9)
    sys = cefas.ss([[-1.0, 0.0], [0.0, -10.0]], [[1.0], [1.0]], [[1.0, 1.0]], 0)
    wc = cefas.gram(sys, "c")
    a, b = sys.A, sys.B
    np.testing.assert_allclose(a @ wc + wc @ a.T + b @ b.T, 0.0, atol=1e-12)
    hsv = cefas.hsvd(sys)
    wo = cefas.gram(sys, "o")
    np.testing.assert_allclose(np.sort(hsv), np.sort(np.sqrt(np.linalg.eigvals(wc @ wo).real)), rtol=1e-9)
    r, hsv2, bound = cefas.balred(sys, 1, return_info=True)
    assert r.nstates == 1 and bound == pytest.approx(2 * hsv2[1])
    assert cefas.norm(G1, 2) == pytest.approx(np.sqrt(0.5))
    assert cefas.norm(G1, "inf") == pytest.approx(1.0)
    assert np.linalg.matrix_rank(cefas.ctrb(sys)) == 2
    assert cefas.obsv(a, sys.C).shape == (2, 2)


def test_lyapunov_and_riccati_identities():
    a = np.array([[-1.0, 2.0], [0.0, -3.0]])
    q = np.eye(2)
    x = cefas.lyap(a, q)
    np.testing.assert_allclose(a @ x + x @ a.T + q, 0.0, atol=1e-12)
    ad = 0.5 * a
    xd = cefas.dlyap(ad, q)
    np.testing.assert_allclose(ad @ xd @ ad.T - xd + q, 0.0, atol=1e-12)
    b = np.array([[0.0], [1.0]])
    sol = cefas.dare(ad, b, q, [[1.0]])
    X = sol.X
    res = ad.T @ X @ ad - X - ad.T @ X @ b @ np.linalg.solve(1.0 + b.T @ X @ b, b.T @ X @ ad) + q
    np.testing.assert_allclose(res, 0.0, atol=1e-12)
    assert sol.residual < 1e-13 and sol.condition > 0


def test_designs():
    sys = cefas.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0)
    K, S, E = cefas.lqr(sys, np.eye(2), [[1.0]])
    np.testing.assert_allclose(K, [[1.0, np.sqrt(3.0)]], rtol=1e-10)  # double integrator closed form
    L, P, E2 = cefas.lqe(sys.A, sys.B, sys.C, [[1.0]], [[1.0]])
    # the dual of the LQR with Q = G G^T = diag(0, 1): L = [sqrt(2); 1]
    np.testing.assert_allclose(L, [[np.sqrt(2.0)], [1.0]], rtol=1e-10)
    d = cefas.c2d(sys, 0.1)
    Kd, Sd, Ed = cefas.dlqr(d, np.eye(2), [[1.0]])
    assert np.all(np.abs(Ed) < 1)
    assert cefas.lqi(sys, np.eye(3), [[1.0]]).K.shape == (1, 3)
    lqg = cefas.lqg(d, np.eye(2), [[1.0]], np.eye(2), [[1.0]])
    assert lqg.controller.ninputs == 1
    pid = cefas.pidtune(cefas.tf([1.0], [1.0, 3.0, 3.0, 1.0]), "PI")
    assert pid.kp > 0 and pid.ki > 0


def test_responses_and_frequency():
    t = np.linspace(0, 5, 101)
    u = np.sin(t)
    tt, y = cefas.lsim(G1, u, t)
    # linear input between samples, exact: compare with the convolution closed form of sin
    exact = 0.5 * (np.sin(t) - np.cos(t) + np.exp(-t))
    np.testing.assert_allclose(y, exact, atol=2e-4)
    tt, y = cefas.initial(cefas.ss(G1), t, [1.0])
    np.testing.assert_allclose(y, np.exp(-t) * cefas.ss(G1).C[0, 0], atol=1e-12)
    w = np.array([0.1, 1.0, 10.0])
    mag, phase, omega = cefas.bode(G1, w)
    np.testing.assert_allclose(mag, 1 / np.sqrt(1 + w ** 2), rtol=1e-12)
    np.testing.assert_allclose(phase, -np.arctan(w), rtol=1e-12)
    fr = cefas.freqresp(G1, w)
    np.testing.assert_allclose(fr.response[0, 0], 1 / (1j * w + 1), rtol=1e-12)
    re, im, _ = cefas.nyquist(G1, w)
    np.testing.assert_allclose(re + 1j * im, 1 / (1j * w + 1), rtol=1e-12)
    roots, gains = cefas.rlocus(G1, [0.0, 1.0, 4.0])
    np.testing.assert_allclose(roots[:, 0], [-1.0, -2.0, -5.0], atol=1e-12)
    am = cefas.all_margins(cefas.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    assert am.minimum.gm == pytest.approx(2.0)  # 8/4 at w = sqrt(3)
    assert am.minimum.wpc == pytest.approx(np.sqrt(3.0))
    dm = cefas.disk_margin(cefas.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    assert 0 < dm.alpha < 2
    si = cefas.stepinfo(cefas.tf([1.0], [1.0, 0.6, 1.0]))
    zeta = 0.3
    assert si.overshoot == pytest.approx(100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta ** 2)), rel=1e-6)
    assert si["Overshoot"] == si.overshoot


def test_identification_recovers_a_known_model():
    rng = np.random.default_rng(3)
    ts = 0.1
    u = np.sign(rng.standard_normal(600))
    g = cefas.c2d(cefas.tf([1.0], [1.0, 1.0]), ts)
    t = np.arange(600) * ts
    _, y = cefas.lsim(g, u, t, hold="zoh")
    data = cefas.iddata(y, u, ts)
    est = cefas.tfest(data, 1, 0)
    np.testing.assert_allclose(cefas.poles(est.model), [-1.0], rtol=1e-4)
    assert est.metrics.fit > 99.0
    a = cefas.arx(data, [1, 1, 1])
    np.testing.assert_allclose(a.a, [1.0, -np.exp(-ts)], rtol=1e-6)
    o = cefas.oe(data, [1, 1, 1])
    np.testing.assert_allclose(o.f, [1.0, -np.exp(-ts)], rtol=1e-5)
    n = cefas.n4sid(data, order=1, block_rows=5)
    np.testing.assert_allclose(cefas.poles(n.model), [np.exp(-ts)], rtol=1e-5)
    c = cefas.compare(data, est)
    assert c.fit > 99.0
    back = pickle.loads(pickle.dumps(data))
    np.testing.assert_array_equal(back.y(), data.y())


def test_plants():
    names = cefas.plants.names()
    assert "tf21_sys" in names and "line" in names and "dynamic_line" in names
    lm = cefas.plants.linear_model("tf21_sys")
    assert lm.model.kind == "tf"
    act = cefas.plants.actuator()
    assert act.nstates == 7
    sim = cefas.plants.simulate("tf21_sys", np.ones(20), 0.1)
    t, y = sim
    assert t.shape == (21,) and y.shape[1] == 21
    # the same as the linear model's zoh step (the identified plants are exact zoh realizations)
    _, ys = cefas.step(cefas.c2d(lm.model, 0.1), np.arange(21) * 0.1)
    np.testing.assert_allclose(y[0], ys, rtol=1e-9, atol=1e-9 * np.max(np.abs(ys)))


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    df = cefas.step_response(G1, np.linspace(0, 1, 5)).to_pandas()
    assert list(df.columns) == ["time", "y[0]"]
    assert isinstance(cefas.sweep(lambda p: {"x": p}, [1, 2]).to_pandas(), pd.DataFrame)


def test_lines_and_their_failures():
    s = cefas.plants.simulate("line", np.full(20, 0.5), 0.1, params={"actuator": {"load_mass_kg": 1500.0}})
    assert s.output_names == ["mean_pressure"] and s.y.shape == (1, 21) and np.all(np.isfinite(s.y))
    d = cefas.plants.simulate("dynamic_line", np.tile([[1.0], [10.0], [0.0]], (1, 5)), 0.1)
    assert d.y.shape == (len(d.output_names), 6) and "roll_force" in d.output_names
    # driven too far, the rolls refuse the bite: the plant's typed failure with its figures
    with pytest.raises(cefas.PlantFailure) as e:
        cefas.plants.simulate("line", np.full(50, 2.0), 0.1)
    assert isinstance(e.value, cefas.PlantError) and "bite refused" in str(e.value)


def test_report_into_a_folder(tmp_path):
    r = cefas.reproduce(str(tmp_path / "report"), quick=True, only=["actuator"])
    assert (tmp_path / "report" / "index.html").is_file()
    assert [s["status"] for s in r.sections] == ["computed"] and not r.failed
