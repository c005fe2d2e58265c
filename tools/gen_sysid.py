"""Reference fixtures for cefas-sysid tests (crates/sysid/tests/data/*.json).

Independent tools only: scipy.signal (zoh discretization, lfilter, butter), scipy.optimize.least_squares, numpy,
openpyxl (tools/requirements-sysid.txt).
Run:  tools/.venv/bin/python tools/gen_sysid.py [roundtrip hairdryer actuator7 moesp butter xlsx]
Writes:
  roundtrip.json      inputs and noise-free outputs of known continuous models sampled with zoh
  hairdryer_oe.json   careful least-squares output-error fit of G(s) = (b0 s + b1)/(s^2 + a1 s + a2) e^{-d Ts s}
                      on the DaISy hair dryer (means removed, estimate 0..500, validate 500..1000)
  actuator7.json      the thesis' 7-state actuator (tools/lti_systems.py "actuator7") for the pipeline test
  moesp_sv.json       PO-MOESP singular values of the raw hair-dryer data, s = 15 (numpy QR), cross-check of SLICOT
"""
import json
import os
import sys

import numpy as np
from scipy import signal
from scipy.optimize import least_squares

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from lti_systems import systems  # noqa: E402

OUT = os.path.join(HERE, "..", "crates", "sysid", "tests", "data")
DATA = os.path.join(HERE, "..", "..", "shared", "data", "daisy_hairdryer.csv")


def zoh_sim(num, den, ts, u, x0=None):
    d = signal.cont2discrete((num, den), ts, method="zoh")
    sysd = signal.dlti(d[0].ravel() if np.ndim(d[0]) > 1 else d[0], d[1], dt=ts)
    ss = sysd._as_ss()
    A, B, C, D = ss.A, ss.B, ss.C, ss.D
    n = A.shape[0]
    x = np.zeros(n) if x0 is None else x0
    y = np.zeros(len(u))
    for k, uk in enumerate(u):
        y[k] = (C @ x)[0] + D[0, 0] * uk
        x = A @ x + B[:, 0] * uk
    return y, (A, B, C, D)


def prbs_like(rng, n, hold):
    bits = rng.integers(0, 2, size=n // hold + 1) * 2.0 - 1.0
    return np.repeat(bits, hold)[:n]


def roundtrip():
    rng = np.random.default_rng(7)
    cases = {}
    models = {
        "tf21_sys": ([7.5e6, 4.6e6], [1, 0.75, 7.4e-8], 0.1, 1000, 3),
        # 5 poles, one right-half-plane zero at s = 2: 2(-0.5 s + 1)/((s+0.4)(s+1)(s+2)(s^2+0.5 s+1))
        "nmp5": (list(np.polymul([-1.0], [1, -2.0])),
                 list(np.polymul(np.polymul(np.polymul([1, 0.4], [1, 1.0]), [1, 2.0]), [1, 0.5, 1.0])),
                 0.1, 1000, 4),
        "so2": ([2.0, 3.0], [1, 1.2, 2.0], 0.05, 600, 3),
    }
    for name, (num, den, ts, n, hold) in models.items():
        u = prbs_like(rng, n, hold)
        y, _ = zoh_sim(num, den, ts, u)
        dn, dd, _ = signal.cont2discrete((num, den), ts, method="zoh")
        cases[name] = {"num": list(map(float, num)), "den": list(map(float, den)), "ts": ts,
                       "u": u.tolist(), "y": y.tolist(),
                       "dnum": np.atleast_2d(dn)[0].tolist(), "dden": list(map(float, dd))}
    return cases


def hairdryer():
    d = np.loadtxt(DATA, delimiter=",", skiprows=1)
    u = d[:, 0] - d[:, 0].mean()
    y = d[:, 1] - d[:, 1].mean()
    ts = 0.08
    ue, ye, uv, yv = u[:500], y[:500], u[500:], y[500:]

    def sim(theta, uu, yy, delay):
        a1, a2, b0, b1 = theta
        ud = np.concatenate([np.zeros(delay), uu[: len(uu) - delay]])
        A, B, C, D, _ = signal.cont2discrete(signal.tf2ss([b0, b1], [1, a1, a2]), ts, method="zoh")
        # zero-state response x(k+1) = A x + B u, y = C x, via the discrete transfer function
        bd, ad = signal.ss2tf(A, B, C, D)
        yz = signal.lfilter(bd[0], ad, ud)
        # least-squares initial state: O[k, i] = C A^k e_i, the impulse response of (A, e_i, C) one step ahead
        delta = np.zeros(len(uu) + 1)
        delta[0] = 1.0
        O = np.zeros((len(uu), 2))
        for i in range(2):
            ni, di = signal.ss2tf(A, np.eye(2)[:, [i]], C, np.zeros((1, 1)))
            O[:, i] = signal.lfilter(ni[0], di, delta)[1:]
        x0, *_ = np.linalg.lstsq(O, yy - yz, rcond=None)
        return yz + O @ x0

    def fit(yy, yh):
        return 100 * (1 - np.linalg.norm(yy - yh) / np.linalg.norm(yy - yy.mean()))

    results = []
    for delay in range(0, 7):
        best = None
        for wn in [0.5, 2.0, 8.0]:
            for zeta in [0.6, 1.5]:
                th0 = [2 * zeta * wn, wn**2, 0.0, wn**2 * 0.5]
                try:
                    # stable second-order denominators: a1 > 0, a2 > 0 (bounded trust-region search)
                    r = least_squares(lambda th: sim(th, ue, ye, delay) - ye, th0, method="trf",
                                      bounds=([1e-6, 1e-6, -np.inf, -np.inf], np.inf),
                                      xtol=1e-13, ftol=1e-13, gtol=1e-13, max_nfev=3000)
                except Exception:
                    continue
                if best is None or r.cost < best.cost:
                    best = r
        th = best.x
        results.append({"delay": delay, "theta": th.tolist(), "sse_est": float(2 * best.cost),
                        "fit_est": float(fit(ye, sim(th, ue, ye, delay))),
                        "fit_val": float(fit(yv, sim(th, uv, yv, delay)))})
    bestd = min(results, key=lambda r: r["sse_est"])
    return {"protocol": "means removed over all 1000 samples; estimate samples 0..500, validate 500..1000; "
                        "initial state estimated by least squares on each segment; zoh; Ts = 0.08",
            "structure": "(b0 s + b1)/(s^2 + a1 s + a2), input delay d samples; theta = [a1, a2, b0, b1]",
            "by_delay": results, "best": bestd}


def moesp_sv():
    d = np.loadtxt(DATA, delimiter=",", skiprows=1)
    u, y = d[:, 0], d[:, 1]
    s = 15
    j = len(u) - 2 * s + 1
    hank = lambda x: np.array([x[i:i + j] for i in range(2 * s)])
    U, Y = hank(u), hank(y)
    H = np.vstack([U[s:], U[:s], Y[:s], Y[s:]])
    L = np.linalg.qr(H.T, mode="r").T
    L32 = L[3 * s:, s:3 * s]
    return {"block_rows": s, "singular_values": np.linalg.svd(L32, compute_uv=False).tolist()}


def butter_cases():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(400)
    cases = []
    for order, btype, wn in [(4, "low", [0.2]), (5, "low", [0.37]), (3, "high", [0.1]), (4, "high", [0.6]),
                             (2, "band", [0.1, 0.4])]:
        if btype == "band":
            # cefas' band-pass is a high-pass and a low-pass in cascade (not scipy's band-pass transform)
            sos = np.vstack([signal.butter(order, wn[0], "high", output="sos"),
                             signal.butter(order, wn[1], "low", output="sos")])
        else:
            sos = signal.butter(order, wn[0], btype, output="sos")
        cases.append({"order": order, "btype": btype, "wn": wn, "sos": sos.tolist(),
                      "sosfilt": signal.sosfilt(sos, x).tolist(),
                      "filtfilt": signal.sosfiltfilt(sos, x).tolist()})
    return {"x": x.tolist(), "cases": cases}


def b4_xlsx(path):
    import openpyxl
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(["Time (s)", "Pressure (-1.25,0) (Pa)", "Pressure (0,0) (Pa)", "LA movement (m)"])
    for k in range(101):
        p1 = -5.0 if k == 3 else 1e5 * (1 + np.sin(0.1 * k))
        ws.append([round(0.1 * k, 10), float(p1), float(2e5 * (1 + np.cos(0.1 * k))), float(0.001 * np.sin(k))])
    wb.save(path)


def main():
    os.makedirs(OUT, exist_ok=True)
    parts = sys.argv[1:] or ["roundtrip", "hairdryer", "actuator7", "moesp", "butter", "xlsx"]
    makers = {"roundtrip": ("roundtrip.json", roundtrip), "hairdryer": ("hairdryer_oe.json", hairdryer),
              "actuator7": ("actuator7.json", lambda: systems()["actuator7"]["ss"]),
              "moesp": ("moesp_sv.json", moesp_sv), "butter": ("butter.json", butter_cases)}
    for part in parts:
        if part == "xlsx":
            b4_xlsx(os.path.join(OUT, "b4_layout.xlsx"))
            print("wrote b4_layout.xlsx")
            continue
        name, make = makers[part]
        with open(os.path.join(OUT, name), "w") as f:
            json.dump(make(), f)
        print("wrote", name)


if __name__ == "__main__":
    main()
