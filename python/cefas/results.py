"""Result dataclasses: small records with numpy fields, unpacking like python-control's return values.

Each class names the Rust function that computed it. ``to_pandas()`` (pandas imported lazily) where
python-control has it (time and frequency responses) and for the tables of identification, training and
sweeps.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Dict, Iterator, List, Optional

import numpy as np


def _pandas():
    try:
        import pandas as pd  # noqa: WPS433 (lazy: pandas is optional)
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pd


class _Record:
    """Common helpers: ``to_dict()``."""

    def to_dict(self) -> Dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class TimeResponse(_Record):
    """A time response (``cefas_lti::response::time``): ``t`` (N,), ``y`` (outputs, [inputs,] N), ``x`` states
    when asked, ``divergence`` the message when the response overflowed. Unpacks as ``t, y`` (python-control's
    ``TimeResponseData``)."""

    t: np.ndarray
    y: np.ndarray
    x: Optional[np.ndarray] = None
    divergence: Optional[str] = None

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.t, self.y))

    def to_pandas(self):
        """One column ``time`` and one per channel (``y[i]`` or ``y[i][j]``)."""
        pd = _pandas()
        cols: Dict[str, np.ndarray] = {"time": self.t}
        y = np.asarray(self.y)
        if y.ndim == 1:
            cols["y[0]"] = y
        elif y.ndim == 2:
            for i in range(y.shape[0]):
                cols[f"y[{i}]"] = y[i]
        else:
            for i in range(y.shape[0]):
                for j in range(y.shape[1]):
                    cols[f"y[{i}][{j}]"] = y[i, j]
        return pd.DataFrame(cols)


@dataclass(frozen=True)
class FrequencyResponse(_Record):
    """Frequency response (``cefas_lti::response::freq::freqresp``): ``omega`` (rad/s), complex ``response``
    (outputs, inputs, N), ``magnitude`` and ``phase`` (radians). Unpacks as ``mag, phase, omega``
    (``control.matlab.freqresp``)."""

    omega: np.ndarray
    response: np.ndarray
    magnitude: np.ndarray
    phase: np.ndarray

    def __iter__(self):
        return iter((self.magnitude, self.phase, self.omega))

    def to_pandas(self):
        pd = _pandas()
        cols: Dict[str, np.ndarray] = {"omega": self.omega}
        for i in range(self.response.shape[0]):
            for j in range(self.response.shape[1]):
                cols[f"H[{i}][{j}]"] = self.response[i, j]
        return pd.DataFrame(cols)


@dataclass(frozen=True)
class BodeResult(_Record):
    """Bode data (``cefas_lti::response::freq::bode``): ``mag`` absolute, ``phase_deg`` unwrapped degrees,
    ``phase`` the same in radians, ``omega`` rad/s; SISO arrays are 1-D. Unpacks as ``mag, phase, omega``
    (``control.matlab.bode``, phase in radians)."""

    mag: np.ndarray
    phase: np.ndarray
    omega: np.ndarray
    phase_deg: np.ndarray

    def __iter__(self):
        return iter((self.mag, self.phase, self.omega))

    def to_pandas(self):
        pd = _pandas()
        return pd.DataFrame({"omega": self.omega, "mag": np.ravel(self.mag) if self.mag.ndim == 1 else list(self.mag),
                             "phase_deg": np.ravel(self.phase_deg) if self.phase_deg.ndim == 1 else list(self.phase_deg)})


@dataclass(frozen=True)
class NyquistResult(_Record):
    """Nyquist curve of one channel (``cefas_lti::response::freq::nyquist``): ``response = re + j im`` at
    ``omega``."""

    omega: np.ndarray
    response: np.ndarray

    def __iter__(self):
        return iter((self.response.real, self.response.imag, self.omega))


@dataclass(frozen=True)
class RootLocus(_Record):
    """Root locus (``cefas_lti::response::rlocus``): ``roots[gain, branch]`` and ``gains``. Unpacks as
    ``roots, gains`` (``control.rlocus``)."""

    roots: np.ndarray
    gains: np.ndarray

    def __iter__(self):
        return iter((self.roots, self.gains))


@dataclass(frozen=True)
class StabilityMargins(_Record):
    """Minimum margins (``AllMargins::minimum``, python-control's ``stability_margins``): gain margin ``gm``
    (ratio), phase margin ``pm`` (degrees), stability margin ``sm = min |1 + L|``, their frequencies ``wpc``
    (phase crossover), ``wgc`` (gain crossover), ``wms``. Unpacks as ``gm, pm, sm, wpc, wgc, wms``."""

    gm: float
    pm: float
    sm: float
    wpc: float
    wgc: float
    wms: float

    def __iter__(self):
        return iter((self.gm, self.pm, self.sm, self.wpc, self.wgc, self.wms))


@dataclass(frozen=True)
class Margins(_Record):
    """``margin``'s result: unpacks as ``gm, pm, wpc, wgc`` (``control.margin``: ``gm, pm, wcg, wcp``)."""

    gm: float
    pm: float
    wpc: float
    wgc: float

    def __iter__(self):
        return iter((self.gm, self.pm, self.wpc, self.wgc))


@dataclass(frozen=True)
class AllMargins(_Record):
    """Every crossing (``cefas_lti::response::margins::all_margins``; MATLAB ``allmargin``), sorted by
    frequency, with ``minimum`` the margins python-control reports."""

    gain_margins: np.ndarray
    gm_frequencies: np.ndarray
    phase_margins: np.ndarray
    pm_frequencies: np.ndarray
    stability_margins: np.ndarray
    sm_frequencies: np.ndarray
    closed_loop_stable: bool
    method: str
    dc_gain_crossover: Optional[float]
    nyquist_gain_margin: Optional[float]
    minimum: StabilityMargins


@dataclass(frozen=True)
class DiskMargin(_Record):
    """Balanced SISO disk margin (``cefas_lti::response::margins::disk_margin``): ``alpha = 2/||S - T||_inf``,
    its frequency, the tolerated gain range ``[gain_low, gain_high]`` and phase ``phase_deg``."""

    alpha: float
    frequency: float
    gain_low: float
    gain_high: float
    phase_deg: float


_STEPINFO_KEYS = {
    "RiseTime": "rise_time",
    "SettlingTime": "settling_time",
    "SettlingMin": "settling_min",
    "SettlingMax": "settling_max",
    "Overshoot": "overshoot",
    "Undershoot": "undershoot",
    "Peak": "peak",
    "PeakTime": "peak_time",
}


@dataclass(frozen=True)
class StepInfo(_Record):
    """Step-response characteristics (``cefas_lti::response::stepinfo``; MATLAB ``stepinfo``). Also indexable
    by MATLAB's keys (``info["RiseTime"]``), as python-control's ``step_info`` dict."""

    rise_time: float
    settling_time: float
    settling_min: float
    settling_max: float
    overshoot: float
    undershoot: float
    peak: float
    peak_time: float

    @classmethod
    def from_matlab(cls, d: Dict[str, float]) -> "StepInfo":
        return cls(**{v: d[k] for k, v in _STEPINFO_KEYS.items()})

    def __getitem__(self, key: str) -> float:
        return getattr(self, _STEPINFO_KEYS[key])

    def keys(self):
        return _STEPINFO_KEYS.keys()


@dataclass(frozen=True)
class RiccatiResult(_Record):
    """Algebraic Riccati solution (``cefas_lti::matrix_eq::riccati``): ``X``, closed-loop eigenvalues ``L``,
    gain ``G``, relative ``residual`` ``||Res||_F / (sum of the terms' norms)``, ``residual_abs``, the condition
    estimate and the Newton refinement steps. Unpacks as ``X, L, G`` (``control.care``)."""

    X: np.ndarray
    L: np.ndarray
    G: np.ndarray
    residual: float
    residual_abs: float
    condition: float
    refinement_steps: int

    def __iter__(self):
        return iter((self.X, self.L, self.G))


@dataclass(frozen=True)
class LqrResult(_Record):
    """LQR design (``cefas_control::lqr``): gain ``K``, Riccati solution ``S``, closed-loop poles ``E``, the
    Riccati residual and condition. Unpacks as ``K, S, E`` (``control.lqr``)."""

    K: np.ndarray
    S: np.ndarray
    E: np.ndarray
    residual: float
    condition: float

    def __iter__(self):
        return iter((self.K, self.S, self.E))


@dataclass(frozen=True)
class KalmanResult(_Record):
    """Steady-state Kalman design (``cefas_control::kalman``): gain ``L``, error covariance ``P``, estimator
    poles ``E`` (``M``, ``Z``: the discrete current-estimate gain and covariance). Unpacks as ``L, P, E``
    (``control.lqe``)."""

    L: np.ndarray
    P: np.ndarray
    E: np.ndarray
    M: Optional[np.ndarray]
    Z: Optional[np.ndarray]
    residual: float
    condition: float

    def __iter__(self):
        return iter((self.L, self.P, self.E))


@dataclass(frozen=True)
class LqgResult(_Record):
    """LQG regulator (``cefas_control::lqg::lqg``): the ``controller`` (y -> u) and both designs."""

    controller: Any
    regulator: LqrResult
    filter: KalmanResult


@dataclass(frozen=True)
class PidTuneResult(_Record):
    """PID tuning (``cefas_control::pidtune``): ``kind``, parallel gains ``kp, ki, kd, tf`` and the rest of the
    ``TuneResult`` (loop report, crossover, notes) in ``details``."""

    kind: str
    kp: float
    ki: float
    kd: float
    tf: float
    details: Dict[str, Any]


@dataclass(frozen=True)
class FitMetrics(_Record):
    """Fit figures (``cefas_sysid::fit``): NRMSE ``fit`` (%), ``mse``, ``fpe``, ``aic``, ``naic``, ``aicc``,
    ``bic``, samples ``n``, parameters ``n_params``."""

    fit: float
    mse: float
    fpe: float
    aic: float
    naic: float
    aicc: float
    bic: float
    n: int
    n_params: int


@dataclass(frozen=True)
class TfestResult(_Record):
    """``tfest``'s estimate (``cefas_sysid::tfest``): continuous ``model``, input ``delay`` (samples), ``ts``,
    ``params`` ``[a_1..a_n, b_0..b_m]`` with ``std_errors`` and ``covariance``, ``noise_variance``, ``metrics``,
    the SRIVC start's ``init_fit``, ``iterations``, ``converged``."""

    model: Any
    delay: int
    ts: float
    params: np.ndarray
    std_errors: np.ndarray
    covariance: np.ndarray
    noise_variance: float
    metrics: FitMetrics
    init_fit: float
    iterations: int
    converged: bool


@dataclass(frozen=True)
class ArxResult(_Record):
    """ARX estimate (``cefas_sysid::arx``): ``a = [1, a_1..]``, ``b = [b_1..]``, delay ``nk``; ``model`` the
    discrete transfer function ``q^-nk B/A``."""

    a: np.ndarray
    b: np.ndarray
    nk: int
    ts: float
    std_errors: np.ndarray
    noise_variance: float
    metrics: FitMetrics
    model: Any = None


@dataclass(frozen=True)
class OeResult(_Record):
    """Output-error estimate (``cefas_sysid::oe``): ``b``, ``f = [1, f_1..]``, delay ``nk``; ``model`` the
    discrete transfer function ``q^-nk B/F``."""

    b: np.ndarray
    f: np.ndarray
    nk: int
    ts: float
    std_errors: np.ndarray
    iterations: int
    metrics: FitMetrics
    model: Any = None


@dataclass(frozen=True)
class N4sidResult(_Record):
    """Subspace estimate (``cefas_sysid::n4sid``): discrete ``model``, ``order``, the ``singular_values`` it
    was chosen from, initial state ``x0``, ``metrics``."""

    model: Any
    order: int
    singular_values: np.ndarray
    x0: np.ndarray
    metrics: FitMetrics


@dataclass(frozen=True)
class Comparison(_Record):
    """``compare``'s result (``cefas_sysid::compare``): model output ``yhat`` per experiment and ``metrics``."""

    yhat: List[np.ndarray]
    metrics: FitMetrics

    @property
    def fit(self) -> float:
        return self.metrics.fit


@dataclass(frozen=True)
class TrainResult(_Record):
    """A training run (``cefas_rl::Trainer`` as ``cefas train`` runs it): the resolved ``config``, the episode
    ``log``, ``stop_reason``, the delivered ``policy`` (its JSON as a dict), checksums, ``best_episode`` and
    the delivered policy's ``evaluation`` (``summary`` and ``rollouts``)."""

    config: Dict[str, Any]
    log: List[Dict[str, Any]]
    stop_reason: str
    total_steps: int
    policy: Dict[str, Any]
    policy_checksum: str
    weights_checksum: str
    best_episode: Optional[int]
    evaluation: Dict[str, Any]

    @property
    def rewards(self) -> np.ndarray:
        """Episode rewards."""
        return np.array([r["reward"] for r in self.log], dtype=float)

    @property
    def final_average_reward(self) -> float:
        return float(self.log[-1]["average_reward"]) if self.log else float("nan")

    def to_pandas(self):
        """The episode log, one row per episode."""
        return _pandas().DataFrame(self.log)


@dataclass(frozen=True)
class EvaluationResult(_Record):
    """A policy's evaluation (``cefas_rl::ThesisEvaluator``): ``summary`` and one ``rollouts`` record per
    reference (``cefas_control::metrics``)."""

    summary: Dict[str, Any]
    rollouts: List[Dict[str, Any]] = field(default_factory=list)

    def to_pandas(self):
        return _pandas().DataFrame(self.rollouts)


@dataclass(frozen=True)
class PlantInfo(_Record):
    """A registry entry (``cefas_plant::registry``)."""

    name: str
    description: str
    input: str
    input_unit: str
    output: str
    output_unit: str
    time_scale_s: float
    kind: str


@dataclass(frozen=True)
class LinearModel(_Record):
    """A plant's linear model about its operating point (``PlantEntry::linear_model``)."""

    model: Any
    u0: float
    y0: float
    note: str


@dataclass(frozen=True)
class Simulation(_Record):
    """An open-loop plant simulation: ``t`` (N+1,), ``y`` (outputs, N+1), ``output_names``."""

    t: np.ndarray
    y: np.ndarray
    output_names: List[str]

    def __iter__(self):
        return iter((self.t, self.y))

    def to_pandas(self):
        cols: Dict[str, Any] = {"time": self.t}
        for name, row in zip(self.output_names, self.y):
            cols[name] = row
        return _pandas().DataFrame(cols)


@dataclass(frozen=True)
class ReportRun(_Record):
    """A report run (``cefas_thesis::report::run``): ``index`` (index.html) and one record per section."""

    index: str
    sections: List[Dict[str, Any]]

    @property
    def failed(self) -> List[str]:
        return [s["id"] for s in self.sections if s["status"] == "failed"]
