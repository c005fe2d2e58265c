"""Golden values for crates/lti/tests/scale.rs: analysis of random stable models of 10 to 500 states.

Independent references: python-control 0.10.1 (no slycot), scipy 1.15.3, numpy 2.2.6.

Models: control.rss(n, 1, 1) with numpy.random.seed(1000 + n), n in 10, 50, 100, 300, 500 (SISO). The models
with n <= 100 are stored at full precision (repr of the doubles). To keep the committed JSON small the 300- and
500-state matrices are rounded to 5 significant digits *before* any reference is computed, so the stored
model is exactly the one the references belong to (the rounding only defines a different, equally random
model). If a rounded model is not stable the seed is advanced.

Per model:
  poles       numpy.linalg.eigvals(A) (control.poles)
  zeros       control.zeros (generalized eigenvalues of the Rosenbrock pencil, scipy)
  dcgain      control.dcgain
  margins     gain/phase/stability margins by an independent numpy/scipy frequency-grid method: G(jw) from
              the eigendecomposition of A (modal sum, checked against numpy.linalg.solve on (jw I - A) at 40
              frequencies: "modal_deviation") at 4000 log-spaced points over the decades of the poles and zeros
              (+-2 decades) plus 2000 points clustered around every lightly damped pole, sign changes refined by
              scipy.optimize.brentq, the minimum margins chosen as control.stability_margins does
              (smallest |log GM|, smallest |PM|, smallest |1 + L| minimum)
  margins_ct  control.stability_margins(sys) for n <= 50 (it converts to a transfer function, whose
              coefficients are meaningless for more states), for comparison only
  step_info   control.step_info(sys, T) on 20 001 points over python-control's default horizon (step_info
              takes its values off the samples, so the default, coarser grid would decide the rise time only to
              a few per cent)
  pbh         (n <= 100, "svd") per eigenvalue the PBH margins sigma_min([A - lambda I, B]) / ||[A, B]||_2 and
              sigma_min([A - lambda I; C]) / ||[A; C]||_2 (numpy SVD): their minima, the number of modes below
              1e-10 (uncontrollable / unobservable: control.rss zeroes each modal entry of B and C with
              probability 0.2, so its models are often not minimal) and the smallest margin above 1e-10;
              (n > 100, "modal") the modal test |w_i^H b| / (||w_i|| ||b||), |c v_i| / (||c|| ||v_i||) with the
              eigenvectors of numpy.linalg.eig, modes below 1e-10 counted

Also one transfer function with a degree-500 denominator ("tf500"): num = [1], den = numpy.poly of the poles
of the 500-state model (a stable polynomial of degree 500 with coefficients up to ~1e150); references
numpy.roots(den) and den[-1].

Run: tools/.venv/bin/python tools/gen_lti_scale.py  (writes crates/lti/tests/data/scale_fixtures.json)
"""
import json
import os
import time
import warnings

import numpy as np
import scipy.optimize as sopt
import control as ct

warnings.simplefilter("ignore")

SIZES = [10, 50, 100, 300, 500]
OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "lti", "tests", "data", "scale_fixtures.json")


def cplx(v):
    return [[float(np.real(x)), float(np.imag(x))] for x in v]


def fnum(x):
    x = float(x)
    if np.isnan(x):
        return "nan"
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def round_sig(a, sig):
    a = np.asarray(a, dtype=float)
    out = np.array([float(f"{v:.{sig - 1}e}") for v in a.ravel()]).reshape(a.shape)
    return out


def make(n):
    seed = 1000 + n
    while True:
        np.random.seed(seed)
        sys = ct.rss(n, 1, 1)
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        if n > 100:
            A, B, C, D = (round_sig(m, 5) for m in (A, B, C, D))
        if np.max(np.real(np.linalg.eigvals(A))) < -1e-6:
            return seed, A, B, C, D
        seed += 10000


def geval(A, B, C, D, w):
    n = A.shape[0]
    return (C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D)[0, 0]


class Modal:
    """G(jw) = sum_i r_i / (jw - lambda_i) + d from the eigendecomposition A = V diag(lambda) V^-1
    (r_i = (C v_i)(V^-1 B)_i): O(n) per frequency. Checked against numpy.linalg.solve at 40 frequencies; the
    largest relative deviation is stored with the fixture."""

    def __init__(self, A, B, C, D):
        lam, V = np.linalg.eig(A)
        self.lam = lam
        self.r = (C @ V)[0, :] * np.linalg.solve(V, B)[:, 0]
        self.d = D[0, 0]

    def __call__(self, w):
        return np.sum(self.r / (1j * w - self.lam)) + self.d


def grid_margins(A, B, C, D, poles, zeros):
    feats = [abs(z) for z in list(poles) + list(zeros) if abs(z) > 1e-12 and np.isfinite(z)]
    lo, hi = np.log10(min(feats)) - 2, np.log10(max(feats)) + 2
    w = list(np.logspace(lo, hi, 4000))
    for p in poles:
        wn = abs(p)
        zeta = -np.real(p) / wn
        if zeta < 0.3 and abs(np.imag(p)) > 0:
            w += list(wn * np.exp(0.2 * zeta * np.arange(-40, 41)))
    w = np.unique(np.array([x for x in w if 10**lo <= x <= 10**hi]))
    L = Modal(A, B, C, D)
    check = np.logspace(lo, hi, 40)
    dev = max(abs(L(x) - geval(A, B, C, D, x)) / abs(geval(A, B, C, D, x)) for x in check)
    g = np.array([L(x) for x in w])
    gms, wgs, pms, wps, sms, wss = [], [], [], [], [], []
    mag = np.abs(g) - 1
    for k in np.where(np.sign(mag[:-1]) * np.sign(mag[1:]) < 0)[0]:
        wc = sopt.brentq(lambda x: abs(L(x)) - 1, w[k], w[k + 1], xtol=1e-14 * w[k])
        pms.append(float(np.remainder(np.angle(L(wc), deg=True), 360) - 180))
        wps.append(float(wc))
    im = np.imag(g)
    for k in np.where(np.sign(im[:-1]) * np.sign(im[1:]) < 0)[0]:
        wx = sopt.brentq(lambda x: np.imag(L(x)), w[k], w[k + 1], xtol=1e-14 * w[k])
        v = L(wx)
        if np.real(v) < 0:
            gms.append(float(1 / abs(v)))
            wgs.append(float(wx))
    d = np.abs(g + 1)
    for k in range(1, len(w) - 1):
        if d[k] <= d[k - 1] and d[k] < d[k + 1]:
            r = sopt.minimize_scalar(lambda x: abs(L(x) + 1), bracket=(w[k - 1], w[k], w[k + 1]),
                                     tol=1e-12)
            sms.append(float(r.fun))
            wss.append(float(r.x))
    out = {"gm": "inf", "wgm": "nan", "pm": "inf", "wpm": "nan", "sm": "inf", "wsm": "nan", "modal_deviation": dev,
           "all_gm": gms, "all_wgm": wgs, "all_pm": pms, "all_wpm": wps, "all_sm": sms, "all_wsm": wss}
    if gms:
        i = int(np.argmin(np.abs(np.log(gms))))
        out["gm"], out["wgm"] = gms[i], wgs[i]
    if pms:
        i = int(np.argmin(np.abs(pms)))
        out["pm"], out["wpm"] = pms[i], wps[i]
    if sms:
        i = int(np.argmin(sms))
        out["sm"], out["wsm"] = sms[i], wss[i]
    return out


def pbh_min(A, B, C, poles):
    n = A.shape[0]
    if n > 100:
        # Modal test (cheaper than n SVDs of n x (n+1)): |w_i^H b| / (||w_i|| ||b||) and |c v_i| / ||c|| with unit
        # right eigenvectors v_i and left eigenvectors w_i (rows of V^-1).
        lam, V = np.linalg.eig(A)
        W = np.linalg.inv(V)
        cms = np.abs(W @ B[:, 0]) / (np.linalg.norm(W, axis=1) * np.linalg.norm(B))
        oms = np.abs(C[0, :] @ V) / (np.linalg.norm(V, axis=0) * np.linalg.norm(C))
        return {"method": "modal", "ctrb_min": float(cms.min()), "obsv_min": float(oms.min()),
                "uncontrollable": int(np.sum(cms < 1e-10)), "unobservable": int(np.sum(oms < 1e-10))}
    nb = np.linalg.norm(np.hstack([A, B]), 2)
    nc = np.linalg.norm(np.vstack([A, C]), 2)
    cms, oms = [], []
    for lam in poles:
        M = A - lam * np.eye(n)
        cms.append(np.linalg.svd(np.hstack([M, B]), compute_uv=False)[-1] / nb)
        oms.append(np.linalg.svd(np.vstack([M, C]), compute_uv=False)[-1] / nc)
    cms, oms = np.array(cms), np.array(oms)
    return {"method": "svd", "ctrb_min": float(cms.min()), "obsv_min": float(oms.min()),
            "uncontrollable": int(np.sum(cms < 1e-10)), "unobservable": int(np.sum(oms < 1e-10)),
            "ctrb_next": float(np.sort(cms)[int(np.sum(cms < 1e-10))]) if np.sum(cms >= 1e-10) else None,
            "obsv_next": float(np.sort(oms)[int(np.sum(oms < 1e-10))]) if np.sum(oms >= 1e-10) else None}


def main():
    models = []
    for n in SIZES:
        t0 = time.time()
        seed, A, B, C, D = make(n)
        sys = ct.ss(A, B, C, D)
        poles = np.linalg.eigvals(A)
        zeros = ct.zeros(sys)
        zeros = np.array([z for z in zeros if np.isfinite(z) and abs(z) < 1e10])
        entry = {
            "name": f"rss{n}",
            "n": n,
            "seed": seed,
            "rounded_digits": 5 if n > 100 else None,
            "a": [[float(v) for v in row] for row in A],
            "b": [[float(v) for v in row] for row in B],
            "c": [[float(v) for v in row] for row in C],
            "d": [[float(v) for v in row] for row in D],
            "poles": cplx(poles),
            "zeros": cplx(zeros),
            "dcgain": fnum(ct.dcgain(sys)),
            "margins": grid_margins(A, B, C, D, poles, zeros),
        }
        if n <= 50:
            gm, pm, sm, wg, wp, ws = ct.stability_margins(sys)
            entry["margins_ct"] = {"gm": fnum(gm), "pm": fnum(pm), "sm": fnum(sm),
                                   "wgm": fnum(wg), "wpm": fnum(wp), "wsm": fnum(ws)}
        # step_info reads its characteristics off the samples: on a 20 001-point grid over python-control's
        # default horizon that resolution is 5e-5 of the horizon.
        horizon = ct.step_response(sys).time[-1]
        si = ct.step_info(sys, T=np.linspace(0.0, horizon, 20001))
        entry["step_info"] = {k: fnum(si[k]) for k in ("RiseTime", "SettlingTime", "Overshoot", "Peak",
                                                       "PeakTime", "SettlingMin", "SettlingMax")}
        entry["pbh"] = pbh_min(A, B, C, poles)
        models.append(entry)
        print(f"n={n}: {time.time() - t0:.1f} s, pbh {entry['pbh']}, margins "
              f"{entry['margins']['gm']} {entry['margins']['pm']}")
    big = models[-1]
    p500 = np.array([complex(*p) for p in big["poles"]])
    den = np.real(np.poly(p500))
    tf500 = {"name": "tf500", "num": [1.0], "den": [float(c) for c in den],
             "poles": cplx(np.roots(den)), "dcgain": fnum(1.0 / den[-1])}
    doc = {
        "generator": "tools/gen_lti_scale.py",
        "versions": {"control": ct.__version__, "numpy": np.__version__},
        "models": models,
        "tf500": tf500,
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, separators=(",", ":"))
    print("wrote", OUT, os.path.getsize(OUT), "bytes")


if __name__ == "__main__":
    main()
