"""Golden fixtures for cefas-lti discretization, time responses, stepinfo, frequency responses, margins and
root locus, from python-control 0.10.1 and scipy 1.15.3 (independent of the Rust code under test).

Writes crates/lti/tests/data/response_{discretize,time,stepinfo,freq,margins,rlocus}.json.
Run:  tools/.venv/bin/python tools/gen_lti_response.py
"""
import json
import math
import os
import sys
import warnings

import numpy as np
import scipy.linalg as sla
import scipy.signal as sig
import control as ct

sys.path.insert(0, os.path.dirname(__file__))
from lti_systems import systems  # noqa: E402

OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "lti", "tests", "data")
warnings.filterwarnings("ignore")


def model(entry):
    ts = entry.get("ts")
    if "tf" in entry:
        num, den = entry["tf"]["num"], entry["tf"]["den"]
        return ct.tf(num, den, ts) if ts else ct.tf(num, den)
    s = entry["ss"]
    a, b, c, d = (np.array(s[k], dtype=float) for k in "abcd")
    return ct.ss(a, b, c, d, ts) if ts else ct.ss(a, b, c, d)


def model_json(entry):
    """The entry in the cefas model-file form ({"tf": ...} or {"ss": ...}, plus "ts")."""
    out = {k: entry[k] for k in ("tf", "ss") if k in entry}
    out["ts"] = entry["ts"]
    return out


def ss_mats(entry):
    s = entry["ss"]
    return tuple(np.array(s[k], dtype=float) for k in "abcd")


def cplx(v):
    return [[float(np.real(z)), float(np.imag(z))] for z in np.atleast_1d(v)]


def fl(x):
    x = float(x)
    return x if math.isfinite(x) else None


def is_stable_strict(g):
    """Stable with margin: Re p < -1e-12 ||A||_1 (a rigid-body pole computed as -1e-13 is an integrator)."""
    a = np.asarray(g.A)
    p = np.linalg.eigvals(a)
    return bool(np.all(p.real < -1e-12 * max(np.linalg.norm(a, 1), 1e-300)))


def is_stable(sysm):
    p = sysm.poles()
    if sysm.isdtime(strict=True):
        return bool(np.all(np.abs(p) < 1))
    return bool(np.all(np.real(p) < 0))


# ---------------------------------------------------------------- discretization
def gen_discretize(S):
    cases = []
    for name, e in S.items():
        if e["ts"] is not None:
            continue
        if "ss" in e:
            a, b, c, d = ss_mats(e)
        else:
            continue
        # sample time: a tenth of the fastest time constant, at most 0.1
        ev = np.linalg.eigvals(a)
        wmax = np.max(np.abs(ev)) if ev.size else 1.0
        ts = float(min(0.1, 0.5 / max(wmax, 1e-9)))
        case = {"name": name, "ts": ts, "a": a.tolist(), "b": b.tolist(), "c": c.tolist(), "d": d.tolist(), "methods": {}}
        for meth in ["zoh", "foh", "bilinear", "impulse"]:
            if meth == "impulse" and np.any(d != 0):
                continue
            ad, bd, cd, dd, _ = sig.cont2discrete((a, b, c, d), ts, method=meth)
            case["methods"][meth] = {"a": ad.tolist(), "b": bd.tolist(), "c": cd.tolist(), "d": dd.tolist()}
        # Prewarped Tustin through python-control.
        wp = float(0.5 * math.pi / ts * 0.3)
        dsys = ct.sample_system(ct.ss(a, b, c, d), ts, method="bilinear", prewarp_frequency=wp)
        case["methods"]["tustin_prewarp"] = {"w": wp, "a": dsys.A.tolist(), "b": dsys.B.tolist(),
                                             "c": dsys.C.tolist(), "d": dsys.D.tolist()}
        # d2c reference: scipy logm of the zoh block matrix.
        zoh = case["methods"]["zoh"]
        n, m = a.shape[0], b.shape[1]
        blk = np.eye(n + m)
        blk[:n, :n] = np.array(zoh["a"])
        blk[:n, n:] = np.array(zoh["b"])
        L = np.real(sla.logm(blk)) / ts
        case["d2c"] = {"a": L[:n, :n].tolist(), "b": L[:n, n:].tolist()}
        cases.append(case)
    # Transfer-function discretizations through python-control (realization independent).
    tfc = []
    for name in ["lag1", "second_order_z05", "nmp2", "lead", "biproper", "third_order_lag", "resonant4"]:
        e = S[name]
        g = model(e)
        ts = 0.05
        for meth in ["zoh", "foh", "tustin"]:
            gd = ct.sample_system(g, ts, method=meth)
            num = np.array(gd.num[0][0], dtype=float)
            den = np.array(gd.den[0][0], dtype=float)
            num, den = num / den[0], den / den[0]
            tfc.append({"name": name, "method": meth, "ts": ts, "num_c": e["tf"]["num"], "den_c": e["tf"]["den"],
                        "num": num.tolist(), "den": den.tolist()})
    return {"ss": cases, "tf": tfc}


# ---------------------------------------------------------------- time responses
def default_t(sysm):
    t = ct.timeresp._default_time_vector(sysm)
    return np.asarray(t, dtype=float)


def gen_time(S):
    out = []
    rng = np.random.default_rng(7)
    for name, e in S.items():
        g = model(e)
        tdef = default_t(g)
        tfinal = float(tdef[-1])
        if g.isdtime(strict=True):
            nt = min(200, tdef.size)
            t = np.arange(nt) * g.dt
        else:
            t = np.linspace(0.0, tfinal, 201)
        st = ct.step_response(g, T=t, squeeze=False)
        im = ct.impulse_response(g, T=t, squeeze=False)
        ys = np.asarray(st.outputs)  # (p, m, nt)
        yi = np.asarray(im.outputs)
        rec = {"name": name, "model": model_json(e), "ts": e["ts"], "t": t.tolist(), "default_tfinal": tfinal, "default_n": int(tdef.size),
               "step": ys.tolist(), "impulse": yi.tolist()}
        # Forced response to an arbitrary (random + sine) input; states from a random x0.
        gs = ct.ss(g)
        m = gs.ninputs
        u = rng.standard_normal((m, t.size)) * 0.3 + np.sin(0.7 * t)[None, :]
        x0 = rng.standard_normal(gs.nstates)
        if "ss" in e:
            a, b, c, d = ss_mats(e)
            if g.isdtime(strict=True):
                fr = ct.forced_response(g, T=t, U=u, X0=x0, squeeze=False)
                rec["lsim"] = {"u": u.tolist(), "x0": x0.tolist(), "y_foh": np.asarray(fr.outputs).tolist()}
            else:
                # scipy lsim: interp=True is the first-order hold, interp=False the zero-order hold.
                _, yf, _ = sig.lsim((a, b, c, d), u.T, t, X0=x0, interp=True)
                _, yz, _ = sig.lsim((a, b, c, d), u.T, t, X0=x0, interp=False)
                fr = ct.forced_response(g, T=t, U=u, X0=x0, squeeze=False)
                yf = np.atleast_2d(yf.T) if yf.ndim == 1 else yf.T
                yz = np.atleast_2d(yz.T) if yz.ndim == 1 else yz.T
                rec["lsim"] = {"u": u.tolist(), "x0": x0.tolist(), "y_foh": yf.tolist(), "y_zoh": yz.tolist(),
                               "y_foh_control": np.asarray(fr.outputs).tolist()}
                ini = ct.initial_response(g, T=t, X0=x0, squeeze=False)
                rec["initial"] = {"x0": x0.tolist(), "y": np.asarray(ini.outputs).tolist()}
        else:
            # Transfer function: single input, zero initial state of any realization.
            if not g.isdtime(strict=True):
                u1 = u[0]
                fr = ct.forced_response(g, T=t, U=u1, squeeze=False)
                num, den = e["tf"]["num"], e["tf"]["den"]
                _, yf, _ = sig.lsim((num, den), u1, t, interp=True)
                rec["lsim"] = {"u": [u1.tolist()], "y_foh": [yf.tolist()],
                               "y_foh_control": np.asarray(fr.outputs).tolist()}
        out.append(rec)
    return out


# ---------------------------------------------------------------- stepinfo reference (MATLAB definitions)
def matlab_stepinfo(t, y, yfinal, yinit=0.0, st=0.02, rl=(0.1, 0.9)):
    """MATLAB stepinfo definitions on a fine grid with linear interpolation of crossings."""
    res = {}
    dev = np.abs(y - yinit)
    k = int(np.argmax(dev))
    res["peak"], res["peak_time"] = float(dev[k]), float(t[k])
    delta = yfinal - yinit
    if delta == 0:
        return res
    s = np.sign(delta)

    def cross(level):
        f = s * (y - level)
        idx = np.nonzero(f >= 0)[0]
        if idx.size == 0:
            return None, None
        i = int(idx[0])
        if i == 0:
            return 0, float(t[0])
        t0, t1, f0, f1 = t[i - 1], t[i], f[i - 1], f[i]
        return i, float(t0 + (t1 - t0) * (-f0) / (f1 - f0))

    ilo, tlo = cross(yinit + rl[0] * delta)
    ihi, thi = cross(yinit + rl[1] * delta)
    if tlo is not None and thi is not None:
        res["rise_time"] = thi - tlo
        level = yinit + rl[1] * delta
        tail = y[ihi:]
        res["settling_min"] = float(min(tail.min(), level))
        res["settling_max"] = float(max(tail.max(), level))
    res["overshoot"] = float(100 * max(0.0, np.max(s * (y - yfinal))) / abs(delta))
    res["undershoot"] = float(100 * max(0.0, np.max(s * (yinit - y))) / abs(delta))
    band = st * abs(delta)
    err = np.abs(y - yfinal) - band
    out = np.nonzero(err > 0)[0]
    if out.size == 0:
        res["settling_time"] = float(t[0])
    else:
        i = int(out[-1])
        if i + 1 < t.size:
            res["settling_time"] = float(t[i] + (t[i + 1] - t[i]) * err[i] / (err[i] - err[i + 1]))
    return res


def fine_step(a, b, c, d, j, tfinal, npts):
    n = a.shape[0]
    t = np.linspace(0.0, tfinal, npts)
    h = t[1] - t[0]
    blk = np.zeros((n + 1, n + 1))
    blk[:n, :n] = a * h
    blk[:n, n] = b[:, j] * h
    e = sla.expm(blk)
    ad, bd = e[:n, :n], e[:n, n]
    # Recurrence via powers in blocks: x_k = sum ... ; plain loop on numpy is fine at this size.
    x = np.zeros(n)
    xs = np.empty((npts, n))
    for k in range(npts):
        xs[k] = x
        x = ad @ x + bd
    return t, xs @ c.T + d[:, j][None, :]


def gen_stepinfo(S):
    out = []
    for name, e in S.items():
        if e["ts"] is not None:
            continue
        g = ct.ss(model(e))
        a, b, c, d = (np.asarray(g.A), np.asarray(g.B), np.asarray(g.C), np.asarray(g.D))
        rec = {"name": name, "model": model_json(e), "stable": is_stable_strict(g), "channels": []}
        if not rec["stable"]:
            out.append(rec)
            continue
        dc = d - c @ np.linalg.solve(a, b)
        tf0 = float(default_t(g)[-1])
        for j in range(g.ninputs):
            tfinal = tf0
            for _ in range(10):
                t, y = fine_step(a, b, c, d, j, tfinal, 200001)
                ok = True
                for i in range(g.noutputs):
                    band = 0.02 * abs(dc[i, j])
                    k0 = int(0.8 * t.size)
                    if np.max(np.abs(y[k0:, i] - dc[i, j])) > 0.5 * band:
                        ok = False
                if ok:
                    break
                tfinal *= 2
            for i in range(g.noutputs):
                r = matlab_stepinfo(t, y[:, i], float(dc[i, j]))
                r.update({"output": i, "input": j, "y_final": float(dc[i, j]), "t_final": tfinal})
                rec["channels"].append(r)
        out.append(rec)
    return out


# ---------------------------------------------------------------- frequency responses and margins
def gen_freq(S):
    out = []
    for name, e in S.items():
        g = model(e)
        if g.isdtime(strict=True):
            w = np.logspace(-2, math.log10(0.99 * math.pi / g.dt), 200)
        else:
            wd = ct.freqplot._default_frequency_range(g)
            w = np.logspace(math.log10(wd[0]), math.log10(wd[-1]), 200)
        gs = ct.ss(g) if "ss" in e else g
        H = np.asarray(gs(1j * w) if not g.isdtime(strict=True) else gs(np.exp(1j * w * g.dt)))
        if H.ndim == 1:
            H = H[None, None, :]
        rec = {"name": name, "model": model_json(e), "w": w.tolist(), "re": H.real.tolist(), "im": H.imag.tolist()}
        if g.issiso():
            h = H[0, 0]
            rec["mag"] = np.abs(h).tolist()
            rec["phase_deg"] = (np.unwrap(np.angle(h)) * 180 / math.pi).tolist()
            if "tf" in e:
                wd = ct.freqplot._default_frequency_range(g)
                rec["default_w"] = [float(wd[0]), float(wd[-1]), int(wd.size)]
        out.append(rec)
    return out


def gen_margins(S):
    out = []
    for name, e in S.items():
        g = model(e)
        if not g.issiso():
            continue
        gt = ct.tf(g)
        gm, pm, sm, wpc, wgc, wms = ct.stability_margins(gt)
        GM, PM, SM, W180, WC, WS = ct.stability_margins(gt, returnall=True)
        # Independent check of every crossing found by the polynomial method.
        ok = True
        for w in np.atleast_1d(WC):
            z = gt(1j * w) if gt.isctime() else gt(np.exp(1j * w * gt.dt))
            ok &= abs(abs(z) - 1) < 1e-8
        # Sensitivity peaks and balanced disk margin on a very fine grid (numpy, not the Rust code).
        if gt.isctime():
            wd = ct.freqplot._default_frequency_range(gt)
            top = max(wd[-1] * 100, 1e3 * max([abs(x) for x in np.atleast_1d(WC)] + [1.0]))
            wf = np.logspace(math.log10(wd[0]) - 2, math.log10(top), 400001)
            L = gt(1j * wf)
            # Endpoints: L(0) (if finite) and L(j inf) (the ratio of leading coefficients if biproper).
            num, den = gt.num[0][0], gt.den[0][0]
            linf = num[0] / den[0] if len(num) == len(den) else 0.0
            ends = [linf] + ([num[-1] / den[-1]] if den[-1] != 0 else [])
            L = np.concatenate([L, np.array(ends, dtype=complex)])
        else:
            wf = np.linspace(0, math.pi / gt.dt, 400001)
            L = gt(np.exp(1j * wf * gt.dt))
        Sv = np.abs(1 / (1 + L))
        Tv = np.abs(L / (1 + L))
        Dv = np.abs((1 - L) / (1 + L))
        cl = ct.feedback(gt, 1)
        rec = {"name": name, "model": model_json(e), "gm": fl(gm), "pm": fl(pm), "sm": fl(sm), "wpc": fl(wpc), "wgc": fl(wgc), "wms": fl(wms),
               "all_gm": [fl(x) for x in np.atleast_1d(GM)], "all_wpc": [fl(x) for x in np.atleast_1d(W180)],
               "all_pm": [fl(x) for x in np.atleast_1d(PM)], "all_wgc": [fl(x) for x in np.atleast_1d(WC)],
               "all_sm": [fl(x) for x in np.atleast_1d(SM)], "all_wms": [fl(x) for x in np.atleast_1d(WS)],
               "poly_check_ok": bool(ok), "closed_loop_stable": is_stable(cl),
               "ms": fl(np.max(Sv)), "mt": fl(np.max(Tv)), "st_peak": fl(np.max(Dv))}
        out.append(rec)
    return out


def gen_rlocus(S):
    out = []
    gains = [0.0, 0.01, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0]
    for name, e in S.items():
        if "tf" not in e:
            continue
        g = model(e)
        r = ct.root_locus_map(g, gains)
        loci = np.asarray(r.loci)
        out.append({"name": name, "model": model_json(e), "gains": gains, "roots": [cplx(row) for row in loci]})
    return out


def main():
    S = systems()
    os.makedirs(OUT, exist_ok=True)
    jobs = {"discretize": gen_discretize, "time": gen_time, "stepinfo": gen_stepinfo, "freq": gen_freq,
            "margins": gen_margins, "rlocus": gen_rlocus}
    only = sys.argv[1:] or list(jobs)
    for k in only:
        data = {"generator": "tools/gen_lti_response.py", "python_control": ct.__version__,
                "scipy": __import__("scipy").__version__, "numpy": np.__version__, "cases": jobs[k](S)}
        path = os.path.join(OUT, f"response_{k}.json")
        with open(path, "w") as f:
            json.dump(data, f, allow_nan=False, separators=(",", ":"))
        print(path, os.path.getsize(path), "bytes")


if __name__ == "__main__":
    main()
