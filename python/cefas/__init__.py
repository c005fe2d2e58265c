"""cefas: modeling, identification and control of a continuous electric-field-assisted sintering line.

The Python package over the cefas Rust library (the extension module ``cefas._cefas``, PyO3 and rust-numpy).
Names and argument orders follow python-control's ``control.matlab`` layer::

    import numpy as np, cefas
    G = cefas.tf([1.0], [1.0, 2.0, 1.0])
    t, y = cefas.step(G, np.linspace(0, 10, 101))
    X = cefas.care(A, B, Q, R)          # X.X, X.residual, X.condition; unpacks as X, L, G
    results = cefas.sweep(fn, params, backend="ray")

Every function calls one Rust library function (named in its docstring, with the mathematics' reference in
that function's rustdoc); no numerics are implemented in Python. Errors are ``cefas.CefasError`` subclasses
naming the field (``cefas.InputError`` is a ``ValueError`` with ``.field``).

Differences from python-control worth knowing: ``step``, ``impulse``, ``initial`` and ``lsim`` return
``(t, y)`` (``control.matlab`` returns ``(y, t)``); ``step_response`` & co. return a :class:`TimeResponse`
that unpacks as ``(t, y)`` as python-control's ``TimeResponseData`` does. Continuous time is ``dt=None``
(``dt=0`` is accepted too).
"""

from __future__ import annotations

import json as _json
import numbers as _numbers
from typing import Any, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _cefas
from ._cefas import LTI, IdData, __version__
from ._errors import (
    CefasError,
    CefasIOError,
    ControlError,
    InputError,
    LtiError,
    NumericalError,
    PlantError,
    PlantFailure,
    ReportError,
    RlError,
    SysidError,
    UnsupportedError,
    error_class,
)
from .results import (
    AllMargins,
    ArxResult,
    BodeResult,
    Comparison,
    DiskMargin,
    EvaluationResult,
    FitMetrics,
    FrequencyResponse,
    KalmanResult,
    LqgResult,
    LqrResult,
    Margins,
    N4sidResult,
    NyquistResult,
    OeResult,
    PidTuneResult,
    ReportRun,
    RiccatiResult,
    RootLocus,
    StabilityMargins,
    StepInfo,
    TfestResult,
    TimeResponse,
    TrainResult,
)
from .sweep import SweepResult, sweep
from . import plants  # noqa: E402

# ----------------------------------------------------------------------------------------------------------
# argument handling (shapes only: python-control's conventions)


def _dt(dt) -> Optional[float]:
    if dt is None or dt is False:
        return None
    if dt is True:
        raise InputError("dt=True (unspecified sample time) is not supported: give the sample time", "dt")
    dt = float(dt)
    return None if dt == 0.0 else dt


def _vec(x, name: str = "x") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1:
        raise InputError(f"{name} must be a vector, got shape {a.shape}", name)
    return np.ascontiguousarray(a)


def _cvec(x, name: str = "x") -> np.ndarray:
    a = np.asarray(x, dtype=complex)
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1:
        raise InputError(f"{name} must be a vector, got shape {a.shape}", name)
    return np.ascontiguousarray(a)


def _mat(x, name: str = "A") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim > 2:
        raise InputError(f"{name} must be a matrix, got shape {a.shape}", name)
    return np.ascontiguousarray(np.atleast_2d(a))


def _optmat(x, name: str):
    return None if x is None else _mat(x, name)


def _sys(x, like: Optional[LTI] = None, name: str = "sys") -> LTI:
    """An LTI from an LTI, a number (a static gain in ``like``'s time domain) or a python-control model."""
    if isinstance(x, LTI):
        return x
    if isinstance(x, _numbers.Number):
        return _cefas.tf(_vec([float(x)]), _vec([1.0]), like.dt if like is not None else None)
    # python-control objects, by duck typing
    if all(hasattr(x, k) for k in ("A", "B", "C", "D")):
        return ss(x.A, x.B, x.C, x.D, getattr(x, "dt", None))
    if hasattr(x, "num") and hasattr(x, "den"):
        num, den = x.num, x.den
        try:
            num, den = num[0][0], den[0][0]
        except (TypeError, IndexError):
            pass
        return tf(num, den, getattr(x, "dt", None))
    raise InputError(f"{name}: expected a cefas.LTI, a number or a python-control model, got {type(x).__name__}", name)


def _squeeze(y: np.ndarray, sys: LTI) -> np.ndarray:
    """SISO responses as 1-D arrays (python-control's ``squeeze``)."""
    if sys.ninputs == 1 and sys.noutputs == 1:
        return y.reshape(-1)
    return y


def _time(sys: LTI, T, kind: str) -> np.ndarray:
    if T is None:
        return _cefas.time_grid(sys, None, None, kind)
    t = np.asarray(T, dtype=float)
    if t.ndim == 0:
        return _cefas.time_grid(sys, float(t), None, kind)
    return _vec(t, "T")


def _omega(sys: LTI, omega) -> np.ndarray:
    if omega is None:
        return _cefas.default_omega(sys)
    return _vec(omega, "omega")


# ----------------------------------------------------------------------------------------------------------
# models


def tf(*args, dt=None) -> LTI:
    """Transfer function ``num(s)/den(s)``, coefficients in descending powers (``cefas_lti::Tf``).

    ``tf(num, den)``, ``tf(num, den, dt)``, ``tf(sys)`` (conversion) and ``tf('s')`` / ``tf('z', dt)``.
    """
    if len(args) == 1 and isinstance(args[0], str):
        if args[0] not in ("s", "z"):
            raise InputError(f"tf({args[0]!r}): 's' or 'z'", "num")
        return _cefas.tf(_vec([1.0, 0.0]), _vec([1.0]), _dt(dt))
    if len(args) == 2 and isinstance(args[0], str):
        return _cefas.tf(_vec([1.0, 0.0]), _vec([1.0]), _dt(args[1]))
    if len(args) == 1:
        return _sys(args[0]).to_tf()
    if len(args) == 3:
        num, den, dt = args
    elif len(args) == 2:
        num, den = args
    else:
        raise InputError("tf(num, den[, dt])", "num")
    return _cefas.tf(_vec(num, "num"), _vec(den, "den"), _dt(dt))


def ss(*args, dt=None) -> LTI:
    """State-space model ``x' = A x + B u, y = C x + D u`` (``cefas_lti::Ss``): ``ss(A, B, C, D[, dt])`` or
    ``ss(sys)``. ``D = 0`` stands for a zero matrix of the right size."""
    if len(args) == 1:
        return _sys(args[0]).to_ss()
    if len(args) == 5:
        a, b, c, d, dt = args
    elif len(args) == 4:
        a, b, c, d = args
    else:
        raise InputError("ss(A, B, C, D[, dt])", "A")
    a, b, c = _mat(a, "A"), _mat(b, "B"), _mat(c, "C")
    if a.size == 0:
        a = np.zeros((0, 0))
    d = np.asarray(d, dtype=float)
    if d.ndim == 0 and d == 0.0:
        d = np.zeros((c.shape[0], b.shape[1]))
    return _cefas.ss(a, b, c, _mat(d, "D"), _dt(dt))


def zpk(zeros, poles, gain, dt=None) -> LTI:
    """Zero-pole-gain model ``k prod(s - z_i) / prod(s - p_i)`` (``cefas_lti::Zpk``)."""
    return _cefas.zpk(_cvec(zeros, "zeros"), _cvec(poles, "poles"), float(gain), _dt(dt))


def c2d(sysc, Ts: float, method: str = "zoh", prewarp_frequency: Optional[float] = None) -> LTI:
    """Discretization with sample time ``Ts`` (``cefas_lti::discretize::c2d``): ``zoh``, ``foh``, ``tustin``
    (optionally prewarped), ``impulse``."""
    return _cefas.c2d(_sys(sysc), float(Ts), method, prewarp_frequency)


sample_system = c2d


def d2c(sysd, method: str = "zoh") -> LTI:
    """Continuous model of a zoh-discretized one (matrix logarithm; ``cefas_lti::discretize::d2c``)."""
    if method != "zoh":
        raise InputError(f"invalid method = {method!r}: d2c inverts 'zoh'", "method")
    return _cefas.d2c(_sys(sysd))


def feedback(sys1, sys2=1, sign: float = -1) -> LTI:
    """Feedback ``sys1 / (1 - sign sys1 sys2)``; ``sign=-1`` negative feedback (``cefas_lti::connect``)."""
    s1 = _sys(sys1, name="sys1")
    return _cefas.feedback(s1, _sys(sys2, s1, "sys2"), float(sign))


def series(*systems) -> LTI:
    """Series connection ``sys_n ... sys_2 sys_1`` (``sys1`` first; ``cefas_lti::connect::series``)."""
    if not systems:
        raise InputError("series needs at least one system", "sys1")
    out = _sys(systems[0], name="sys1")
    for k, s in enumerate(systems[1:], start=2):
        out = _cefas.series(out, _sys(s, out, f"sys{k}"))
    return out


def parallel(*systems) -> LTI:
    """Parallel connection ``sys_1 + ... + sys_n`` (``cefas_lti::connect::parallel``)."""
    if not systems:
        raise InputError("parallel needs at least one system", "sys1")
    out = _sys(systems[0], name="sys1")
    for k, s in enumerate(systems[1:], start=2):
        out = _cefas.parallel(out, _sys(s, out, f"sys{k}"))
    return out


def negate(sys) -> LTI:
    """``-sys``."""
    return _cefas.negate(_sys(sys))


def minreal(sys, tol: Optional[float] = None, verbose: bool = False) -> LTI:
    """Minimal realization: pole-zero cancellation with python-control's tolerance for a transfer function
    (``cefas_lti::connect::minreal_tf``), the controllable and observable part of a state-space model
    (``minreal_ss``)."""
    return _cefas.minreal(_sys(sys), tol)


def balred(sys, orders: int, method: str = "truncate", return_info: bool = False):
    """Balanced truncation to ``orders`` states (``cefas_lti::analysis::balred``); ``return_info=True`` also
    returns the Hankel singular values and the error bound ``2 sum_{i>r} sigma_i``."""
    if method != "truncate":
        raise InputError(f"invalid method = {method!r}: 'truncate'", "method")
    d = _cefas.balred(_sys(sys), int(orders))
    if return_info:
        return d["sys"], d["hsv"], d["error_bound"]
    return d["sys"]


# ----------------------------------------------------------------------------------------------------------
# analysis


def poles(sys) -> np.ndarray:
    """Poles (roots of the denominator; eigenvalues of ``A``)."""
    return _cefas.poles(_sys(sys))


pole = poles


def zeros(sys) -> np.ndarray:
    """Zeros (numerator roots; transmission zeros of a state-space model, ``cefas_lti::analysis::zeros``)."""
    return _cefas.zeros(_sys(sys))


zero = zeros


def dcgain(sys):
    """DC gain ``G(0)`` (continuous) or ``G(1)`` (discrete): a number for SISO models, a matrix otherwise."""
    s = _sys(sys)
    g = _cefas.dcgain(s)
    if isinstance(g, np.ndarray) and g.shape == (1, 1):
        return float(g[0, 0])
    return g


def ctrb(A, B=None) -> np.ndarray:
    """Controllability matrix ``[B, AB, ..., A^{n-1}B]``; ``ctrb(sys)`` takes ``(A, B)`` of a model."""
    if isinstance(A, LTI):
        return _cefas.ctrb(A.A, A.B)
    return _cefas.ctrb(_mat(A, "A"), _mat(B, "B"))


def obsv(A, C=None) -> np.ndarray:
    """Observability matrix ``[C; CA; ...; CA^{n-1}]``; ``obsv(sys)`` takes ``(A, C)`` of a model."""
    if isinstance(A, LTI):
        return _cefas.obsv(A.A, A.C)
    return _cefas.obsv(_mat(A, "A"), _mat(C, "C"))


def gram(sys, type: str) -> np.ndarray:  # noqa: A002 (python-control's name)
    """Controllability (``'c'``) or observability (``'o'``) Gramian of a stable model (Lyapunov equations;
    ``cefas_lti::analysis::gram``)."""
    return _cefas.gram(_sys(sys), type)


def hsvd(sys) -> np.ndarray:
    """Hankel singular values, descending (``cefas_lti::analysis::hsvd``)."""
    return _cefas.hsvd(_sys(sys))


def norm(sys, p: Union[int, float, str] = 2, tol: Optional[float] = None, return_frequency: bool = False):
    """H2 (``p=2``) or H-infinity (``p='inf'`` or ``np.inf``, Bruinsma-Steinbuch) norm
    (``cefas_lti::analysis::h2norm``, ``hinfnorm``); ``return_frequency`` adds the H-infinity peak frequency."""
    key = "inf" if (isinstance(p, str) and p == "inf") or p == np.inf else ("2" if p == 2 else str(p))
    n, w = _cefas.norm(_sys(sys), key, tol)
    return (n, w) if return_frequency else n


def stability_margins(sys) -> StabilityMargins:
    """Minimum gain, phase and stability margins as python-control's ``stability_margins`` chooses them."""
    return all_margins(sys).minimum


def margin(sys) -> Margins:
    """``gm, pm, wpc, wgc = margin(sys)``: gain margin (ratio), phase margin (degrees), phase-crossover and
    gain-crossover frequencies (python-control's ``margin``: ``gm, pm, wcg, wcp``)."""
    m = stability_margins(sys)
    return Margins(m.gm, m.pm, m.wpc, m.wgc)


def all_margins(sys) -> AllMargins:
    """Every gain, phase and stability margin of the loop with its frequency (MATLAB ``allmargin``;
    ``cefas_lti::response::margins::all_margins``)."""
    d = dict(_cefas.all_margins(_sys(sys)))
    d["minimum"] = StabilityMargins(**d["minimum"])
    return AllMargins(**d)


allmargin = all_margins


def disk_margin(sys) -> DiskMargin:
    """Balanced disk margin of the SISO loop ``L`` (``cefas_lti::response::margins::disk_margin``)."""
    return DiskMargin(**_cefas.disk_margin(_sys(sys)))


def sensitivity_peaks(sys) -> dict:
    """``Ms = sup |1/(1+L)|`` and ``Mt = sup |L/(1+L)|`` with their frequencies."""
    return dict(_cefas.sensitivity_peaks(_sys(sys)))


def stepinfo(sys, SettlingTimeThreshold: float = 0.02, RiseTimeLimits: Tuple[float, float] = (0.1, 0.9)):
    """Step-response characteristics (MATLAB ``stepinfo``, ``cefas_lti::response::stepinfo``): a
    :class:`StepInfo` for SISO models, a list (outputs) of lists (inputs) otherwise."""
    s = _sys(sys)
    rows = _cefas.stepinfo(s, float(SettlingTimeThreshold), tuple(map(float, RiseTimeLimits)))
    infos = [[StepInfo.from_matlab(d) for d in row] for row in rows]
    if len(infos) == 1 and len(infos[0]) == 1:
        return infos[0][0]
    return infos


step_info = stepinfo


def stepinfo_data(t, y, yfinal: float, yinit: float = 0.0, SettlingTimeThreshold: float = 0.02,
                  RiseTimeLimits: Tuple[float, float] = (0.1, 0.9)) -> StepInfo:
    """Step characteristics of sampled data (``cefas_lti::response::stepinfo::stepinfo_data``)."""
    d = _cefas.stepinfo_data(_vec(t, "t"), _vec(y, "y"), float(yfinal), float(yinit),
                             float(SettlingTimeThreshold), tuple(map(float, RiseTimeLimits)))
    return StepInfo.from_matlab(d)


# ----------------------------------------------------------------------------------------------------------
# responses


def step_response(sys, T=None, return_x: bool = False, squeeze: bool = True) -> TimeResponse:
    """Unit step response of every input channel, exact at the samples (``cefas_lti::response::time::step``).
    ``T``: a time vector, a final time, or None (automatic, from the poles). ``y`` is ``(outputs, inputs, N)``,
    1-D for SISO models."""
    s = _sys(sys)
    t, y, x, div = _cefas.step(s, _time(s, T, "step"), bool(return_x), bool(squeeze))
    return TimeResponse(t, y, x, div)


def step(sys, T=None, return_x: bool = False):
    """``t, y = step(sys, T)``: the unit step response (see :func:`step_response`); ``y`` 1-D for SISO models,
    ``(outputs, inputs, N)`` otherwise."""
    s = sys if type(sys) is LTI else _sys(sys)
    if type(T) is np.ndarray and T.ndim == 1 and T.dtype == np.float64:
        t = T  # the per-call path: no conversion (the benchmark's)
    else:
        t = _time(s, T, "step")
    t, y, x, _ = _cefas.step(s, t, bool(return_x), True)
    return (t, y, x) if return_x else (t, y)


def impulse_response(sys, T=None, return_x: bool = False, squeeze: bool = True) -> TimeResponse:
    """Unit impulse response (``cefas_lti::response::time::impulse``)."""
    s = _sys(sys)
    t, y, x, div = _cefas.impulse(s, _time(s, T, "impulse"), bool(return_x))
    return TimeResponse(t, _squeeze(y, s) if squeeze else y, x, div)


def impulse(sys, T=None, return_x: bool = False):
    """``t, y = impulse(sys, T)``."""
    r = impulse_response(sys, T, return_x)
    return (r.t, r.y, r.x) if return_x else (r.t, r.y)


def initial_response(sys, T=None, X0=0.0, return_x: bool = False, squeeze: bool = True) -> TimeResponse:
    """Free response from the initial state ``X0`` (``cefas_lti::response::time::initial``)."""
    s = _sys(sys)
    x0 = np.asarray(X0, dtype=float)
    if x0.ndim == 0:
        x0 = np.full(s.nstates, float(x0))
    t, y, x, div = _cefas.initial(s, _time(s, T, "impulse"), _vec(x0, "X0"), bool(return_x))
    if squeeze and s.noutputs == 1:
        y = y.reshape(-1)
    return TimeResponse(t, y, x, div)


def initial(sys, T=None, X0=0.0, return_x: bool = False):
    """``t, y = initial(sys, T, X0)``."""
    r = initial_response(sys, T, X0, return_x)
    return (r.t, r.y, r.x) if return_x else (r.t, r.y)


def forced_response(sys, T, U=0.0, X0=0.0, hold: str = "foh", return_x: bool = False,
                    squeeze: bool = True) -> TimeResponse:
    """Response to the input ``U`` (``(inputs, N)``, or ``(N,)`` for one input) from ``X0``, the input linear
    (``hold='foh'``, python-control's and scipy's default) or held (``'zoh'``) between samples
    (``cefas_lti::response::time::lsim``)."""
    s = _sys(sys)
    t = _vec(T, "T")
    u = np.asarray(U, dtype=float)
    if u.ndim == 0:
        u = np.full((s.ninputs, t.size), float(u))
    elif u.ndim == 1:
        u = u.reshape(1, -1) if s.ninputs == 1 else u.reshape(-1, 1)
    x0 = np.asarray(X0, dtype=float)
    x0 = None if (x0.ndim == 0 and x0 == 0.0) else (np.full(s.nstates, float(x0)) if x0.ndim == 0 else _vec(x0, "X0"))
    tt, y, x, div = _cefas.lsim(s, _mat(u, "U"), t, x0, hold, bool(return_x))
    if squeeze and s.noutputs == 1:
        y = y.reshape(-1)
    return TimeResponse(tt, y, x, div)


def lsim(sys, U=0.0, T=None, X0=0.0, hold: str = "foh", return_x: bool = False):
    """``t, y = lsim(sys, U, T, X0)`` (``control.matlab.lsim``'s arguments; see :func:`forced_response`)."""
    if T is None:
        raise InputError("lsim needs the time vector T", "T")
    r = forced_response(sys, T, U, X0, hold, return_x)
    return (r.t, r.y, r.x) if return_x else (r.t, r.y)


def frequency_response(sys, omega=None) -> FrequencyResponse:
    """Complex frequency response at ``omega`` rad/s (``cefas_lti::response::freq::freqresp``)."""
    s = _sys(sys)
    w = _omega(s, omega)
    h = _cefas.freqresp(s, w)
    return FrequencyResponse(w, h, np.abs(h), np.unwrap(np.angle(h), axis=-1))


def freqresp(sys, omega=None) -> FrequencyResponse:
    """``mag, phase, omega = freqresp(sys, omega)`` (phase in radians; see :func:`frequency_response`)."""
    return frequency_response(sys, omega)


def bode(sys, omega=None, squeeze: bool = True) -> BodeResult:
    """``mag, phase, omega = bode(sys, omega)``: magnitude (absolute) and unwrapped phase (radians; degrees in
    ``.phase_deg``) (``cefas_lti::response::freq::bode``). No plot: plot ``mag`` and ``phase_deg``."""
    s = _sys(sys)
    w = _omega(s, omega)
    mag, ph = _cefas.bode(s, w)
    if squeeze and s.ninputs == 1 and s.noutputs == 1:
        mag, ph = mag.reshape(-1), ph.reshape(-1)
    return BodeResult(mag, np.deg2rad(ph), w, ph)


bode_plot = bode


def nyquist(sys, omega=None, output: int = 0, input: int = 0) -> NyquistResult:  # noqa: A002
    """Nyquist curve ``H(jw)`` of one channel (``cefas_lti::response::freq::nyquist``); unpacks as
    ``re, im, omega``."""
    s = _sys(sys)
    w = _omega(s, omega)
    re, im = _cefas.nyquist(s, w, int(output), int(input))
    return NyquistResult(w, re + 1j * im)


def rlocus(sys, gains=None) -> RootLocus:
    """Root locus of ``1 + k L(s)`` (``cefas_lti::response::rlocus``: adaptive gains, continuous branches);
    ``roots, gains = rlocus(L)``."""
    g = None if gains is None else _vec(gains, "gains")
    roots, k = _cefas.rlocus(_sys(sys), g)
    return RootLocus(roots, k)


root_locus = rlocus


# ----------------------------------------------------------------------------------------------------------
# matrix equations


def lyap(A, Q) -> np.ndarray:
    """Solves ``A X + X A^T + Q = 0`` (Bartels-Stewart; ``cefas_lti::matrix_eq::lyap``)."""
    return _cefas.lyap(_mat(A, "A"), _mat(Q, "Q"))


def dlyap(A, Q) -> np.ndarray:
    """Solves ``A X A^T - X + Q = 0`` (``cefas_lti::matrix_eq::dlyap``)."""
    return _cefas.dlyap(_mat(A, "A"), _mat(Q, "Q"))


def care(A, B, Q, R=None, S=None) -> RiccatiResult:
    """Continuous algebraic Riccati equation ``A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q = 0`` (Laub's
    Schur method with Newton refinement; ``cefas_lti::matrix_eq::riccati::care``). The result carries the
    relative residual and a condition estimate; ``X, L, G = care(...)`` as python-control."""
    b = _mat(B, "B")
    r = np.eye(b.shape[1]) if R is None else _mat(R, "R")
    return RiccatiResult(**_cefas.care(_mat(A, "A"), b, _mat(Q, "Q"), r, _optmat(S, "S")))


def dare(A, B, Q, R=None, S=None) -> RiccatiResult:
    """Discrete algebraic Riccati equation ``A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q =
    0`` (extended symplectic pencil; ``cefas_lti::matrix_eq::riccati::dare``), with residual and condition."""
    b = _mat(B, "B")
    r = np.eye(b.shape[1]) if R is None else _mat(R, "R")
    return RiccatiResult(**_cefas.dare(_mat(A, "A"), b, _mat(Q, "Q"), r, _optmat(S, "S")))


# ----------------------------------------------------------------------------------------------------------
# designs


def _lqr_result(d) -> LqrResult:
    return LqrResult(**d)


def lqr(*args, N=None) -> LqrResult:
    """Linear-quadratic regulator ``u = -K x`` (``cefas_control::lqr``): ``lqr(sys, Q, R[, N])`` or
    ``lqr(A, B, Q, R[, N])``; ``K, S, E = lqr(...)``. A discrete model gets the discrete design."""
    if isinstance(args[0], LTI) or not isinstance(args[0], (np.ndarray, list, tuple, _numbers.Number)):
        sys, q, r, *rest = args
        n = rest[0] if rest else N
        return _lqr_result(_cefas.lqr(_sys(sys), _mat(q, "Q"), _mat(r, "R"), _optmat(n, "N")))
    a, b, q, r, *rest = args
    n = rest[0] if rest else N
    return _lqr_result(_cefas.lqr_ab(_mat(a, "A"), _mat(b, "B"), _mat(q, "Q"), _mat(r, "R"), _optmat(n, "N"), False))


def dlqr(*args, N=None) -> LqrResult:
    """Discrete LQR (``cefas_control::lqr::dlqr``): ``dlqr(sys, Q, R[, N])`` or ``dlqr(A, B, Q, R[, N])``."""
    if isinstance(args[0], LTI):
        sys, q, r, *rest = args
        n = rest[0] if rest else N
        return _lqr_result(_cefas.dlqr(sys, _mat(q, "Q"), _mat(r, "R"), _optmat(n, "N")))
    a, b, q, r, *rest = args
    n = rest[0] if rest else N
    return _lqr_result(_cefas.lqr_ab(_mat(a, "A"), _mat(b, "B"), _mat(q, "Q"), _mat(r, "R"), _optmat(n, "N"), True))


def lqi(sys, Q, R, N=None) -> LqrResult:
    """LQR with integral action on the outputs (``cefas_control::lqr::lqi``; the augmented state is
    ``[x; xi]``, ``xi' = -y``)."""
    return _lqr_result(_cefas.lqi(_sys(sys), _mat(Q, "Q"), _mat(R, "R"), _optmat(N, "N")))


def lqe(*args, NN=None, discrete: bool = False) -> KalmanResult:
    """Steady-state Kalman filter (``cefas_control::kalman::lqe``): ``lqe(A, G, C, QN, RN[, NN])`` or
    ``lqe(sys, QN, RN)`` (noise through ``B``); ``L, P, E = lqe(...)``."""
    if isinstance(args[0], LTI):
        sys, qn, rn, *rest = args
        a, g, c = sys.A, sys.B, sys.C
        discrete = discrete or sys.dt is not None
    else:
        a, g, c, qn, rn, *rest = args
    nn = rest[0] if rest else NN
    d = _cefas.lqe(_mat(a, "A"), _mat(g, "G"), _mat(c, "C"), _mat(qn, "QN"), _mat(rn, "RN"), _optmat(nn, "NN"),
                   bool(discrete))
    return KalmanResult(**d)


def dlqe(*args, NN=None) -> KalmanResult:
    """Discrete steady-state Kalman filter (``cefas_control::kalman::dlqe``)."""
    return lqe(*args, NN=NN, discrete=True)


def lqg(sys, Q, R, QN, RN, G=None, form: str = "current") -> LqgResult:
    """LQG regulator: LQR on ``(Q, R)`` and a Kalman filter on ``(QN, RN)`` with noise input ``G`` (default
    the identity) (``cefas_control::lqg::lqg``); the controller maps ``y`` to ``u``."""
    d = _cefas.lqg(_sys(sys), _mat(Q, "Q"), _mat(R, "R"), _mat(QN, "QN"), _mat(RN, "RN"), _optmat(G, "G"), form)
    return LqgResult(d["controller"], LqrResult(**d["regulator"]), KalmanResult(**d["filter"]))


def pidtune(sys, type: str = "PI", wc: Optional[float] = None, phase_margin: float = 60.0,  # noqa: A002
            ms_max: float = 2.0) -> PidTuneResult:
    """PID tuning for a phase margin at a crossover (MATLAB ``pidtune``; ``cefas_control::pidtune``):
    ``type`` P, I, PI, PD, PID or PIDF; ``wc`` the crossover (automatic under ``ms_max`` when None)."""
    d = _json.loads(_cefas.pidtune(_sys(sys), type, wc, float(phase_margin), float(ms_max)))
    g = d.get("gains", {})
    return PidTuneResult(str(d.get("kind")), g.get("kp"), g.get("ki"), g.get("kd"), g.get("tf"), d)


# ----------------------------------------------------------------------------------------------------------
# identification


def iddata(y, u, Ts: float) -> IdData:
    """Identification data (``cefas_sysid::IdData``): ``y`` and ``u`` as ``(N,)`` or ``(channels, N)``."""
    y, u = np.asarray(y, dtype=float), np.asarray(u, dtype=float)
    y = y.reshape(1, -1) if y.ndim == 1 else y
    u = u.reshape(1, -1) if u.ndim == 1 else u
    return IdData(np.ascontiguousarray(y), np.ascontiguousarray(u), float(Ts))


def _fit(d) -> FitMetrics:
    return FitMetrics(**d)


def tfest(data: IdData, np_: int, nz: Optional[int] = None, delay: int = 0, max_delay: Optional[int] = None,
          initial_condition: str = "estimate", enforce_stability: bool = False,
          max_iterations: int = 50) -> TfestResult:
    """Continuous transfer function with ``np_`` poles and ``nz`` zeros (default ``np_ - 1``) from sampled
    data (MATLAB ``tfest``; ``cefas_sysid::tfest``: SRIVC start, Levenberg-Marquardt on the simulation
    error)."""
    nz = max(np_ - 1, 0) if nz is None else nz
    d = dict(_cefas.tfest(data, int(np_), int(nz), int(delay), max_delay, initial_condition,
                          bool(enforce_stability), int(max_iterations)))
    d["metrics"] = _fit(d["metrics"])
    return TfestResult(**d)


def _polyq(b, nk, a):
    """The discrete transfer function ``q^-nk B(q^-1)/A(q^-1)`` in descending powers of ``z``."""
    b = np.concatenate([np.zeros(nk), np.asarray(b, dtype=float)])
    a = np.asarray(a, dtype=float)
    n = max(len(b), len(a))
    return np.concatenate([b, np.zeros(n - len(b))]), np.concatenate([a, np.zeros(n - len(a))])


def arx(data: IdData, orders: Sequence[int]) -> ArxResult:
    """ARX model ``A(q) y = B(q) u(t - nk) + e`` by least squares, ``orders = [na, nb, nk]`` (MATLAB ``arx``;
    ``cefas_sysid::arx``)."""
    na, nb, nk = (int(o) for o in orders)
    d = dict(_cefas.arx(data, na, nb, nk))
    d["metrics"] = _fit(d["metrics"])
    num, den = _polyq(d["b"], d["nk"], d["a"])
    d["model"] = tf(num, den, d["ts"])
    return ArxResult(**d)


def oe(data: IdData, orders: Sequence[int]) -> OeResult:
    """Output-error model ``y = B(q)/F(q) u(t - nk) + e``, ``orders = [nb, nf, nk]`` (MATLAB ``oe``;
    ``cefas_sysid::oe``)."""
    nb, nf, nk = (int(o) for o in orders)
    d = dict(_cefas.oe(data, nb, nf, nk))
    d["metrics"] = _fit(d["metrics"])
    num, den = _polyq(d["b"], d["nk"], d["f"])
    d["model"] = tf(num, den, d["ts"])
    return OeResult(**d)


def n4sid(data: IdData, order: Optional[int] = None, block_rows: int = 15, method: str = "moesp",
          feedthrough: bool = True) -> N4sidResult:
    """Discrete state-space model by subspace identification (MATLAB ``n4sid``; ``cefas_sysid::n4sid``)."""
    d = dict(_cefas.n4sid(data, order, int(block_rows), method, bool(feedthrough)))
    d["metrics"] = _fit(d["metrics"])
    return N4sidResult(**d)


def compare(data: IdData, model, delay: int = 0, initial_condition: str = "estimate",
            n_params: Optional[int] = None):
    """A model's simulated output against the data with its fit (MATLAB ``compare``;
    ``cefas_sysid::compare``). A :class:`Comparison`, or a list of them (one per output) for a discrete
    state-space model."""
    if isinstance(model, (TfestResult,)):
        delay, model = model.delay, model.model
    elif isinstance(model, (N4sidResult,)):
        model = model.model
    out = [Comparison(d["yhat"], _fit(d["metrics"])) for d in
           _cefas.compare(data, _sys(model), int(delay), initial_condition, n_params)]
    return out[0] if len(out) == 1 else out


# ----------------------------------------------------------------------------------------------------------
# RL and the report


_NONFINITE = {"inf": float("inf"), "-inf": float("-inf"), "nan": float("nan")}


def _finite_names(v):
    """The library's JSON names for non-finite numbers ("inf", "-inf", "nan") as floats."""
    if isinstance(v, dict):
        return {k: _finite_names(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_finite_names(x) for x in v]
    if isinstance(v, str) and v in _NONFINITE:
        return _NONFINITE[v]
    return v


def train_config(plant: str = "tf21_sys", **overrides) -> dict:
    """The resolved training configuration: the plant's defaults overridden key by key (``seed``, ``env``,
    ``agent``, ``train`` dicts), as ``cefas train --config`` resolves it."""
    return _json.loads(_cefas.train_config(plant, _json.dumps(overrides) if overrides else None))


def train(plant: str = "tf21_sys", seed: Optional[int] = None, episodes: Optional[int] = None,
          config: Optional[dict] = None, out: Optional[str] = None, eval_references: int = 20) -> TrainResult:
    """Trains the DDPG (or TD3) agent on a study plant as ``cefas train`` does (``cefas_rl::Trainer``): the
    plant's defaults overridden by ``config`` (``{"agent": {...}, "train": {...}, "env": {...}}``), ``seed``
    and ``episodes`` (``train.max_episodes``); files written only with ``out``. Same seed, same result."""
    over = dict(config or {})
    if seed is not None:
        over["seed"] = int(seed)
    if episodes is not None:
        over.setdefault("train", {})
        over["train"] = dict(over["train"], max_episodes=int(episodes))
    c = _cefas.train_config(plant, _json.dumps(over) if over else None)
    d = _json.loads(_cefas.train(c, out, int(eval_references)))
    d["evaluation"] = _finite_names(d["evaluation"])
    d["log"] = _finite_names(d["log"])
    return TrainResult(**d)


def evaluate(policy, plant: str = "tf21_sys", references: int = 20, seed: int = 2024,
             env: Optional[dict] = None) -> EvaluationResult:
    """Evaluates a policy (a :class:`TrainResult`, its ``policy`` dict, or a ``policy.json`` path) on a study
    plant's loop (``cefas_rl::ThesisEvaluator``, ``references`` seeded random references)."""
    if isinstance(policy, TrainResult):
        if env is None:
            env = policy.config.get("env")
        policy = policy.policy
    if isinstance(policy, str) and not policy.lstrip().startswith("{"):
        with open(policy, encoding="utf-8") as f:
            policy = f.read()
    text = policy if isinstance(policy, str) else _json.dumps(policy)
    d = _json.loads(_cefas.evaluate(text, plant, int(references), int(seed),
                                    None if env is None else _json.dumps(env)))
    return EvaluationResult(**_finite_names(d))


def control_line(controller: str = "mpc", scenario: str = "pressure-step", config: Optional[dict] = None,
                 params: Optional[dict] = None) -> dict:
    """Pressure and gap temperature together on the dynamic line, as ``cefas control line`` runs it
    (``cefas_thesis::study::line_control::run_line_control``): ``controller`` ``"pid"`` (decentralized PI with
    a static decoupler), ``"lqg"`` (MIMO LQI + Kalman), ``"mpc"`` (constrained offset-free MPC) or ``"rl"``
    (a DDPG pressure policy beside the PI temperature loop); ``scenario`` ``"pressure-step"``,
    ``"temperature-step"``, ``"thickness-step"``, ``"friction-step"`` or ``"speed-ramp"``. ``config`` overrides
    the study's settings key by key (the TOML of ``--config`` as a dict, e.g. ``{"mpc": {"prediction_horizon":
    50}}``), ``params`` the dynamic line's parameters (``--params``, e.g. ``{"actuator": {"voltage_limit_v":
    20.0}}``); an unknown key raises :class:`InputError` naming it. Returns the run as a dict: the figures of
    ``cefas control line --json`` (``outputs.pressure_pa``, ``outputs.t_gap_k``, ``constraint_violations``,
    ``max_solve_time_s``, ...) and ``trajectory`` with ``t`` and every input's and output's ``values`` as numpy
    arrays."""
    d = _json.loads(_cefas.control_line(str(controller), str(scenario),
                                        _json.dumps(config) if config else None,
                                        _json.dumps(params) if params else None))
    tr = d["trajectory"]
    tr["t"] = np.asarray(tr["t"], dtype=float)
    for sig in tr["inputs"] + tr["outputs"]:
        sig["values"] = np.asarray(sig["values"], dtype=float)
        if sig.get("reference") is not None:
            sig["reference"] = np.asarray(sig["reference"], dtype=float)
    tr["solve_time_s"] = np.asarray(tr["solve_time_s"], dtype=float)
    return d


def reproduce(out: str, scenario: Optional[str] = None, quick: bool = False,
              only: Optional[Sequence[str]] = None) -> ReportRun:
    """Reproduces the thesis report into the folder ``out`` (``cefas_thesis::report::run``, as
    ``cefas reproduce``): ``scenario`` a scenario TOML file, ``quick`` the short scenario, ``only`` section
    ids."""
    index, sections = _cefas.reproduce(str(out), None if scenario is None else str(scenario), bool(quick),
                                       list(only or []))
    return ReportRun(index, [dict(s) for s in sections])


__all__ = [n for n in dir() if not n.startswith("_") and n not in {
    "np", "annotations", "Any", "Iterable", "List", "Optional", "Sequence", "Tuple", "Union", "results"}]
