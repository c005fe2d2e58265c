"""Golden values for the gaps of issue 18 found against published references (crates/lti/tests/scale.rs,
crates/control/tests/pidtune.rs): margins at w = 0 and at the Nyquist frequency, the margin of a PID loop,
improper transfer functions, and non-finite points.

Independent references: python-control 0.10.1, scipy 1.15.3 (scipy.special for the Erlang step response),
numpy 2.2.6, and closed-form values where python-control has none (each marked "analytic" with its formula).

Writes crates/lti/tests/data/gaps_fixtures.json and crates/control/tests/data/pid_eval_margins.json.
Run: tools/.venv/bin/python tools/gen_lti_gaps.py
"""
import json
import os
import warnings

import numpy as np
import scipy.special as ssp
import control as ct

warnings.simplefilter("ignore")
HERE = os.path.dirname(__file__)


def fnum(x):
    x = float(x)
    if np.isnan(x):
        return "nan"
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def lst(v):
    return [fnum(x) for x in np.atleast_1d(v)]


def cplx(v):
    return [[float(np.real(x)), float(np.imag(x))] for x in v]


def margins_entry(name, L, note=""):
    gm, pm, sm, wg, wp, ws = ct.stability_margins(L, returnall=True)
    m = ct.stability_margins(L)
    num, den = L.num[0][0], L.den[0][0]
    return {
        "name": name, "num": [float(c) for c in num], "den": [float(c) for c in den],
        "ts": None if L.isctime() else float(L.dt),
        "all": {"gm": lst(gm), "wgm": lst(wg), "pm": lst(pm), "wpm": lst(wp), "sm": lst(sm), "wsm": lst(ws)},
        "min": {"gm": fnum(m[0]), "pm": fnum(m[1]), "sm": fnum(m[2]), "wgm": fnum(m[3]), "wpm": fnum(m[4]),
                "wsm": fnum(m[5])},
        "note": note,
    }


def main():
    margins = []
    # 1/(z - 1), Ts = 0.01: L(e^{j pi}) = -1/2, so the Nyquist curve crosses the negative real axis at the
    # Nyquist frequency pi/Ts with gain margin 2 (MATLAB margin: Gm = 2 at 314.16 rad/s). python-control 0.10.1
    # reports no phase crossover there (its z-domain polynomial method drops the point z = -1).
    e = margins_entry("disc_integrator", ct.tf([1], [1, -1], 0.01),
                      "python-control misses the phase crossover at pi/Ts")
    e["analytic"] = {"gm": 2.0, "wgm": np.pi / 0.01, "formula": "1/|L(-1)| = 2 at w = pi/Ts"}
    margins.append(e)
    # -(s + 2)/(2 s + 2): L(0) = -1, a phase crossover (python-control: GM 1 at w = 0) and a gain crossover at
    # w = 0 (|L(0)| = 1, |L| < 1 above): PM = arg L(0) mod 360 - 180 = 0.
    e = margins_entry("dc_crossover", ct.tf([-1, -2], [2, 2]), "python-control has no PM entry at w = 0")
    e["analytic"] = {"pm": 0.0, "wpm": 0.0, "formula": "|L(0)| = 1, arg L(0) = 180 deg"}
    margins.append(e)
    # Improper loop (a PID with an ideal derivative on a first-order plant): python-control's polynomial method.
    margins.append(margins_entry("improper_loop", ct.tf([2, 3, 1], [1, 1, 0])))

    # Improper transfer functions: poles, zeros, frequency response, DC gain (python-control).
    improper = []
    for name, num, den in [("quadratic_over_first", [1, 2, 3], [1, 1]), ("pure_pd", [0.5, 2], [1]),
                           ("cubic_over_quadratic", [1, 0, 0, -8], [1, 3, 2])]:
        G = ct.tf(num, den)
        w = np.array([0.0, 0.1, 1.0, 10.0, 100.0])
        resp = G(1j * w)
        improper.append({"name": name, "num": num, "den": den, "poles": cplx(G.poles()), "zeros": cplx(G.zeros()),
                         "dcgain": fnum(ct.dcgain(G)), "w": list(w), "re": list(np.real(resp)),
                         "im": list(np.imag(resp))})

    # 1/(s + 1)^60: the step response is the Erlang(60, 1) distribution function y(t) = P(60, t) (regularized
    # lower incomplete gamma); python-control's step_info fails on this model (IndexError), so the references
    # are closed form: rise time P^-1(0.9) - P^-1(0.1), settling time P^-1(0.98) (last exit from the 2 % band;
    # the response is monotonic), no overshoot, peak 1 approached as t -> inf.
    q = lambda p: float(ssp.gammaincinv(60, p))
    erlang = {"den": [float(c) for c in np.poly([-1.0] * 60)], "rise_time": q(0.9) - q(0.1),
              "settling_time": q(0.98), "overshoot": 0.0, "peak": 1.0}

    # Divergence: the step response of 1/(s - 1) is e^t - 1, which overflows a double (1.797e308) at
    # t = ln(1.797e308) = 709.78.
    diverge = {"num": [1.0], "den": [1.0, -1.0], "t_overflow": float(np.log(np.finfo(float).max))}

    # PID evaluation: a filtered PD, C = Kp + Kd s/(Tf s + 1), on G = 200 s/((s + 1)(s + 10)(s + 20)): |L| rises
    # through 1 with a positive phase (wrapped phase margin -124.9 deg) and falls through 1 again with a
    # negative phase (101.4 deg). The closed loop is stable; python-control's margin is the smallest |PM|
    # (101.4 deg), not the signed minimum of the wrapped margins.
    pden = [float(c) for c in np.polymul(np.polymul([1, 1], [1, 10]), [1, 20])]
    G = ct.tf([200.0, 0.0], pden)
    kp, ki, kd = 2.0, 0.0, 0.01
    tf_ = kd / (kp * 10.0)
    L = G * ct.tf([kd + kp * tf_, kp], [tf_, 1])
    gm, pm, sm, wg, wp, ws = ct.stability_margins(L, returnall=True)
    assert np.all(np.real(ct.poles(ct.feedback(L))) < 0) and len(pm) == 2
    pid = {"plant_num": [200.0, 0.0], "plant_den": pden, "kp": kp, "ki": ki, "kd": kd, "tf": tf_,
           "entry": margins_entry("pid_loop", L), "signed_min_pm": float(np.min(pm))}
    assert pid is not None

    doc = {"generator": "tools/gen_lti_gaps.py", "versions": {"control": ct.__version__},
           "margins": margins, "improper": improper, "erlang60": erlang, "diverge": diverge}
    out = os.path.join(HERE, "..", "crates", "lti", "tests", "data", "gaps_fixtures.json")
    with open(out, "w") as f:
        json.dump(doc, f, indent=1)
    out2 = os.path.join(HERE, "..", "crates", "control", "tests", "data", "pid_eval_margins.json")
    with open(out2, "w") as f:
        json.dump({"generator": "tools/gen_lti_gaps.py", "pid": pid}, f, indent=1)
    print("wrote", out, out2)
    print(json.dumps(pid["entry"]["all"]), pid["signed_min_pm"], pid["kp"])


if __name__ == "__main__":
    main()
