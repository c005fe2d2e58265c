//! `cefas-lti` for Python: models, analysis, responses, matrix equations. Each function calls the library
//! function named in its doc; results are numpy arrays or dicts the Python layer turns into dataclasses.

use cefas_lti::analysis::{self, GramKind};
use cefas_lti::connect;
use cefas_lti::discretize::{self, C2dMethod};
use cefas_lti::matrix_eq::{self, riccati::RiccatiSolution};
use cefas_lti::response::freq::{self, default_frequencies, default_frequencies_tf};
use cefas_lti::response::margins::{self, AllMargins, MarginMethod};
use cefas_lti::response::rlocus as rlocus_mod;
use cefas_lti::response::stepinfo::{self as stepinfo_mod, StepInfo, StepInfoOptions};
use cefas_lti::response::time::{self, time_vector, Hold, ResponseKind};
use cefas_lti::{Model, Ss, Tf};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::*;
use crate::errors::{Error, PyRes};
use crate::model::{PyLti, Sys};

/// Builds a dict from `key => value` pairs.
#[macro_export]
macro_rules! dict {
    ($py:expr, { $($k:literal => $v:expr),* $(,)? }) => {{
        let d = pyo3::types::PyDict::new($py);
        $( d.set_item($k, $v)?; )*
        d
    }};
}

/// Poles (`cefas_lti::Tf::poles`, `Ss::poles`: eigenvalues of `A`).
#[pyfunction]
pub fn poles<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyAny>> {
    let p = match &sys.model {
        Model::Tf(t) => t.poles()?,
        Model::Zpk(z) => z.poles().to_vec(),
        Model::Ss(s) => s.poles()?,
    };
    Ok(cvec_out(py, &p).into_any())
}

/// Zeros (`Tf::zeros`; transmission zeros of a state-space model, `cefas_lti::analysis::zeros`).
#[pyfunction]
pub fn zeros<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyAny>> {
    let z = match &sys.model {
        Model::Tf(t) => t.zeros()?,
        Model::Zpk(z) => z.zeros().to_vec(),
        Model::Ss(s) => analysis::zeros(s)?,
    };
    Ok(cvec_out(py, &z).into_any())
}

/// DC gain `G(0)` (continuous) or `G(1)` (discrete): `Tf::dc_gain`, `cefas_lti::analysis::dc_gain`.
#[pyfunction]
pub fn dcgain<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyAny>> {
    Ok(match &sys.model {
        Model::Ss(s) => mat_out(py, &analysis::dc_gain(s)?).into_any(),
        _ => pyo3::types::PyFloat::new(py, sys.tf()?.dc_gain()).into_any(),
    })
}

/// Discretization (`cefas_lti::discretize::c2d`, `c2d_tf`): `zoh`, `foh`, `tustin`, `impulse`; Tustin with
/// `prewarp` (rad/s).
#[pyfunction]
#[pyo3(signature = (sys, ts, method="zoh", prewarp=None))]
pub fn c2d(sys: Sys<'_>, ts: f64, method: &str, prewarp: Option<f64>) -> PyRes<PyLti> {
    let mut m = C2dMethod::parse(method)?;
    if let (C2dMethod::Tustin { .. }, Some(w)) = (m, prewarp) {
        m = C2dMethod::Tustin { prewarp: Some(w) };
    }
    Ok(match &sys.model {
        Model::Ss(s) => PyLti::new(discretize::c2d(s, ts, m)?),
        _ => PyLti::new(discretize::c2d_tf(&sys.tf()?, ts, m)?),
    })
}

/// Continuous model of a discrete one by the matrix logarithm (inverse zoh): `cefas_lti::discretize::d2c`.
#[pyfunction]
pub fn d2c(sys: Sys<'_>) -> PyRes<PyLti> {
    Ok(match &sys.model {
        Model::Ss(s) => PyLti::new(discretize::d2c(s)?),
        _ => PyLti::new(discretize::d2c_tf(&sys.tf()?)?),
    })
}

fn both_tf(a: &PyLti, b: &PyLti) -> PyRes<Option<(Tf, Tf)>> {
    Ok(match (a.as_tf()?, b.as_tf()?) {
        (Some(x), Some(y)) => Some((x, y)),
        _ => None,
    })
}

/// Feedback `G / (1 - sign G H)` (`sign = -1`: negative feedback): `Tf::feedback` for two transfer functions,
/// `cefas_lti::connect::feedback` otherwise.
#[pyfunction]
#[pyo3(signature = (sys1, sys2, sign=-1.0))]
pub fn feedback(sys1: Sys<'_>, sys2: Sys<'_>, sign: f64) -> PyRes<PyLti> {
    Ok(match both_tf(&sys1, &sys2)? {
        Some((g, h)) => PyLti::new(g.feedback(&h, sign)?),
        None => PyLti::new(connect::feedback(&sys1.ss()?, &sys2.ss()?, sign)?),
    })
}

/// Series connection `sys2 sys1` (`sys1` first): `Tf::series`, `cefas_lti::connect::series`.
#[pyfunction]
pub fn series(sys1: Sys<'_>, sys2: Sys<'_>) -> PyRes<PyLti> {
    Ok(match both_tf(&sys1, &sys2)? {
        Some((a, b)) => PyLti::new(a.series(&b)?),
        None => PyLti::new(connect::series(&sys1.ss()?, &sys2.ss()?)?),
    })
}

/// Parallel connection `sys1 + sys2`: `Tf::parallel`, `cefas_lti::connect::parallel`.
#[pyfunction]
pub fn parallel(sys1: Sys<'_>, sys2: Sys<'_>) -> PyRes<PyLti> {
    Ok(match both_tf(&sys1, &sys2)? {
        Some((a, b)) => PyLti::new(a.parallel(&b)?),
        None => PyLti::new(connect::parallel(&sys1.ss()?, &sys2.ss()?)?),
    })
}

/// The negated model (`Tf::neg`, `Ss::neg`).
#[pyfunction]
pub fn negate(sys: Sys<'_>) -> PyRes<PyLti> {
    Ok(match &sys.model {
        Model::Ss(s) => PyLti::new(s.neg()),
        _ => PyLti::new(sys.tf()?.neg()),
    })
}

/// Minimal realization: pole-zero cancellation of a transfer function (`cefas_lti::connect::minreal_tf`) or
/// the controllable and observable part of a state-space model (`minreal_ss`, staircase forms).
#[pyfunction]
#[pyo3(signature = (sys, tol=None))]
pub fn minreal(sys: Sys<'_>, tol: Option<f64>) -> PyRes<PyLti> {
    Ok(match &sys.model {
        Model::Ss(s) => PyLti::new(connect::minreal_ss(s, tol)?),
        _ => PyLti::new(connect::minreal_tf(&sys.tf()?, tol)?.tf),
    })
}

/// Balanced truncation to `order` states (`cefas_lti::analysis::balred`): the reduced model, the Hankel
/// singular values and the bound `2 sum_{i > r} sigma_i` on `||G - G_r||_inf`.
#[pyfunction]
pub fn balred<'py>(py: Python<'py>, sys: Sys<'_>, order: usize) -> PyRes<Bound<'py, PyDict>> {
    let r = analysis::balred(&sys.ss()?, order)?;
    Ok(dict!(py, {
        "sys" => PyLti::new(r.sys),
        "hsv" => vec_out(py, r.hsv),
        "error_bound" => r.error_bound,
    }))
}

/// Controllability matrix `[B, AB, ..., A^{n-1} B]` (`cefas_lti::analysis::ctrb`).
#[pyfunction]
pub fn ctrb<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
) -> PyRes<Bound<'py, PyAny>> {
    let (a, b) = (mat_in(&a), mat_in(&b));
    if a.nrows() != a.ncols() || b.nrows() != a.nrows() {
        return Err(Error::input(
            "lti",
            "B",
            format!("A is {}x{}, B has {} rows", a.nrows(), a.ncols(), b.nrows()),
        ));
    }
    Ok(mat_out(py, &analysis::ctrb(&a, &b)).into_any())
}

/// Observability matrix `[C; CA; ...; C A^{n-1}]` (`cefas_lti::analysis::obsv`).
#[pyfunction]
pub fn obsv<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
) -> PyRes<Bound<'py, PyAny>> {
    let (a, c) = (mat_in(&a), mat_in(&c));
    if a.nrows() != a.ncols() || c.ncols() != a.nrows() {
        return Err(Error::input(
            "lti",
            "C",
            format!("A is {}x{}, C has {} columns", a.nrows(), a.ncols(), c.ncols()),
        ));
    }
    Ok(mat_out(py, &analysis::obsv(&a, &c)).into_any())
}

/// Gramian of a stable model (`cefas_lti::analysis::gram`): `"c"` controllability, `"o"` observability.
#[pyfunction]
pub fn gram<'py>(py: Python<'py>, sys: Sys<'_>, kind: &str) -> PyRes<Bound<'py, PyAny>> {
    let k = match kind {
        "c" => GramKind::Controllability,
        "o" => GramKind::Observability,
        other => {
            return Err(Error::input(
                "lti",
                "type",
                format!("invalid type = {other:?}: 'c' (controllability) or 'o' (observability)"),
            ))
        }
    };
    Ok(mat_out(py, &analysis::gram(&sys.ss()?, k)?).into_any())
}

/// Hankel singular values, descending (`cefas_lti::analysis::hsvd`).
#[pyfunction]
pub fn hsvd<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyAny>> {
    Ok(vec_out(py, analysis::hsvd(&sys.ss()?)?).into_any())
}

/// H2 norm (`cefas_lti::analysis::h2norm`) or H-infinity norm with its peak frequency
/// (`hinfnorm`, Bruinsma-Steinbuch): returns `(norm, peak_frequency)`, the frequency NaN for H2.
#[pyfunction]
#[pyo3(signature = (sys, p="2", tol=None))]
pub fn norm(sys: Sys<'_>, p: &str, tol: Option<f64>) -> PyRes<(f64, f64)> {
    let s = sys.ss()?;
    match p {
        "2" => Ok((analysis::h2norm(&s)?, f64::NAN)),
        "inf" => {
            let h = analysis::hinfnorm(&s, tol)?;
            Ok((h.norm, h.peak_frequency))
        }
        other => Err(Error::input("lti", "p", format!("invalid p = {other:?}: 2 or inf"))),
    }
}

fn method_name(m: MarginMethod) -> &'static str {
    match m {
        MarginMethod::Polynomial => "polynomial",
        MarginMethod::FrequencyGrid => "frequency_grid",
    }
}

fn all_margins_of(sys: &PyLti) -> PyRes<AllMargins> {
    Ok(match sys.as_tf()? {
        Some(t) => margins::all_margins_tf(&t)?,
        None => margins::all_margins(&sys.ss()?)?,
    })
}

/// Every crossing of the loop `L` (`cefas_lti::response::margins::all_margins_tf` / `all_margins`) with the
/// minimum margins as python-control's `stability_margins` chooses them (`AllMargins::minimum`).
#[pyfunction]
pub fn all_margins<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyDict>> {
    let a = all_margins_of(&sys)?;
    let m = a.minimum();
    let min = dict!(py, {
        "gm" => m.gain_margin, "pm" => m.phase_margin, "sm" => m.stability_margin,
        "wpc" => m.gm_frequency, "wgc" => m.pm_frequency, "wms" => m.sm_frequency,
    });
    Ok(dict!(py, {
        "minimum" => min,
        "gain_margins" => vec_out(py, a.gain_margins),
        "gm_frequencies" => vec_out(py, a.gm_frequencies),
        "phase_margins" => vec_out(py, a.phase_margins),
        "pm_frequencies" => vec_out(py, a.pm_frequencies),
        "stability_margins" => vec_out(py, a.stability_margins),
        "sm_frequencies" => vec_out(py, a.sm_frequencies),
        "closed_loop_stable" => a.closed_loop_stable,
        "method" => method_name(a.method),
        "dc_gain_crossover" => a.dc_gain_crossover,
        "nyquist_gain_margin" => a.nyquist_gain_margin,
    }))
}

/// The balanced SISO disk margin (`cefas_lti::response::margins::disk_margin_tf` / `disk_margin`).
#[pyfunction]
pub fn disk_margin<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyDict>> {
    let d = match sys.as_tf()? {
        Some(t) => margins::disk_margin_tf(&t)?,
        None => margins::disk_margin(&sys.ss()?)?,
    };
    Ok(dict!(py, {
        "alpha" => d.alpha, "frequency" => d.frequency, "gain_low" => d.gain_low,
        "gain_high" => d.gain_high, "phase_deg" => d.phase_deg,
    }))
}

/// Sensitivity peaks `Ms = sup |S|`, `Mt = sup |T|` (`cefas_lti::response::margins::sensitivity_peaks_tf`).
#[pyfunction]
pub fn sensitivity_peaks<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyDict>> {
    let s = match sys.as_tf()? {
        Some(t) => margins::sensitivity_peaks_tf(&t)?,
        None => margins::sensitivity_peaks(&sys.ss()?)?,
    };
    Ok(dict!(py, {
        "ms" => s.ms, "ms_frequency" => s.ms_frequency, "mt" => s.mt, "mt_frequency" => s.mt_frequency,
    }))
}

fn stepinfo_dict<'py>(py: Python<'py>, s: &StepInfo) -> PyRes<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "RiseTime" => s.rise_time, "SettlingTime" => s.settling_time, "SettlingMin" => s.settling_min,
        "SettlingMax" => s.settling_max, "Overshoot" => s.overshoot, "Undershoot" => s.undershoot,
        "Peak" => s.peak, "PeakTime" => s.peak_time,
    }))
}

/// Step-response characteristics (`cefas_lti::response::stepinfo::stepinfo`, the one definition; MATLAB's
/// `stepinfo`), with MATLAB's `SettlingTimeThreshold` and `RiseTimeLimits`: a list (outputs) of lists (inputs)
/// of dicts.
#[pyfunction]
#[pyo3(signature = (sys, settling_threshold=0.02, rise_limits=(0.1, 0.9)))]
pub fn stepinfo<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    settling_threshold: f64,
    rise_limits: (f64, f64),
) -> PyRes<Vec<Vec<Bound<'py, PyDict>>>> {
    let opts = StepInfoOptions {
        settling_threshold,
        rise_limits,
    };
    let infos = match &sys.model {
        Model::Ss(s) => stepinfo_mod::stepinfo(s, &opts)?,
        _ => vec![vec![stepinfo_mod::stepinfo_tf(&sys.tf()?, &opts)?]],
    };
    infos
        .iter()
        .map(|row| row.iter().map(|s| stepinfo_dict(py, s)).collect())
        .collect()
}

/// Step characteristics of sampled data `y(t)` (`cefas_lti::response::stepinfo::stepinfo_data`).
#[pyfunction]
#[pyo3(signature = (t, y, y_final, y_init=0.0, settling_threshold=0.02, rise_limits=(0.1, 0.9)))]
pub fn stepinfo_data<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
    y_final: f64,
    y_init: f64,
    settling_threshold: f64,
    rise_limits: (f64, f64),
) -> PyRes<Bound<'py, PyDict>> {
    let opts = StepInfoOptions {
        settling_threshold,
        rise_limits,
    };
    let s = stepinfo_mod::stepinfo_data(&vec_in(&t), &vec_in(&y), y_final, y_init, &opts)?;
    stepinfo_dict(py, &s)
}

/// The automatic time grid of a response (`cefas_lti::response::time::time_vector`, what `cefas lti step`
/// uses): `t_final` and `dt` default from the poles.
#[pyfunction]
#[pyo3(signature = (sys, t_final=None, dt=None, kind="step"))]
pub fn time_grid<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    t_final: Option<f64>,
    dt: Option<f64>,
    kind: &str,
) -> PyRes<Bound<'py, PyAny>> {
    let k = match kind {
        "step" => ResponseKind::Step,
        _ => ResponseKind::Impulse,
    };
    Ok(vec_out(py, time_vector(&sys.ss()?, t_final, dt, k)?).into_any())
}

fn divergence(d: &Option<time::Divergence>) -> Option<String> {
    d.as_ref().map(|d| d.to_string())
}

/// Unit step response of every input channel, exact at the samples (`cefas_lti::response::time::step`):
/// `(t, y[output, input, k], x or None, divergence message or None)`; `squeeze`: `y` 1-D for a SISO model.
#[pyfunction]
#[pyo3(signature = (sys, t, return_x=false, squeeze=false))]
pub fn step<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    t: PyReadonlyArray1<'_, f64>,
    return_x: bool,
    squeeze: bool,
) -> PyRes<(
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
    Option<String>,
)> {
    let s = sys.ss_ref()?;
    let owned;
    let tv: &[f64] = match t.as_slice() {
        Ok(x) => x,
        Err(_) => {
            owned = vec_in(&t);
            &owned
        }
    };
    let r = py.detach(|| time::step(&s, tv, return_x))?;
    let div = divergence(&r.divergence);
    let x = r.x.as_ref().map(|x| cube_out(py, x).into_any());
    let y = if squeeze && r.y.len() == 1 && r.y[0].len() == 1 {
        let mut y = r.y;
        vec_out(py, y.pop().and_then(|mut row| row.pop()).unwrap_or_default()).into_any()
    } else {
        cube_out(py, &r.y).into_any()
    };
    Ok((vec_out(py, r.t).into_any(), y, x, div))
}

/// Unit impulse response (`cefas_lti::response::time::impulse`), as [`step`].
#[pyfunction]
#[pyo3(signature = (sys, t, return_x=false))]
pub fn impulse<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    t: PyReadonlyArray1<'_, f64>,
    return_x: bool,
) -> PyRes<(
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
    Option<String>,
)> {
    let s = sys.ss()?;
    let t = vec_in(&t);
    let r = py.detach(|| time::impulse(&s, &t, return_x))?;
    Ok((
        vec_out(py, r.t).into_any(),
        cube_out(py, &r.y).into_any(),
        r.x.as_ref().map(|x| cube_out(py, x).into_any()),
        divergence(&r.divergence),
    ))
}

/// Free response from `x0` (`cefas_lti::response::time::initial`): `(t, y[output, k], x or None, divergence)`.
#[pyfunction]
#[pyo3(signature = (sys, t, x0, return_x=false))]
pub fn initial<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    t: PyReadonlyArray1<'_, f64>,
    x0: PyReadonlyArray1<'_, f64>,
    return_x: bool,
) -> PyRes<(
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
    Option<String>,
)> {
    let s = sys.ss()?;
    let r = time::initial(&s, &vec_in(&x0), &vec_in(&t), return_x)?;
    Ok((
        vec_out(py, r.t).into_any(),
        rows_out(py, &r.y).into_any(),
        r.x.as_ref().map(|x| rows_out(py, x).into_any()),
        divergence(&r.divergence),
    ))
}

/// Forced response to `u[input, k]` from `x0` with the input held (`"zoh"`) or linear (`"foh"`) between
/// samples (`cefas_lti::response::time::lsim`): `(t, y[output, k], x or None, divergence)`.
#[pyfunction]
#[pyo3(signature = (sys, u, t, x0=None, hold="foh", return_x=false))]
pub fn lsim<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    u: PyReadonlyArray2<'_, f64>,
    t: PyReadonlyArray1<'_, f64>,
    x0: Option<PyReadonlyArray1<'_, f64>>,
    hold: &str,
    return_x: bool,
) -> PyRes<(
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
    Option<String>,
)> {
    let h = match hold {
        "zoh" => Hold::Zoh,
        "foh" => Hold::Foh,
        other => {
            return Err(Error::input(
                "lti",
                "hold",
                format!("invalid hold = {other:?}: 'zoh' or 'foh'"),
            ))
        }
    };
    let s = sys.ss()?;
    let x0 = x0.as_ref().map(vec_in);
    let r = time::lsim(&s, &rows_in(&u), &vec_in(&t), x0.as_deref(), h, return_x)?;
    Ok((
        vec_out(py, r.t).into_any(),
        rows_out(py, &r.y).into_any(),
        r.x.as_ref().map(|x| rows_out(py, x).into_any()),
        divergence(&r.divergence),
    ))
}

/// The default frequency grid of a model (`cefas_lti::response::freq::default_frequencies_tf` /
/// `default_frequencies`, what `cefas lti bode` starts from).
#[pyfunction]
pub fn default_omega<'py>(py: Python<'py>, sys: Sys<'_>) -> PyRes<Bound<'py, PyAny>> {
    let w = match sys.as_tf()? {
        Some(t) => default_frequencies_tf(&t)?,
        None => default_frequencies(&sys.ss()?)?,
    };
    Ok(vec_out(py, w).into_any())
}

/// Complex frequency response `H[output, input, k]` at `omega` (`cefas_lti::response::freq::freqresp`).
#[pyfunction]
pub fn freqresp<'py>(py: Python<'py>, sys: Sys<'_>, omega: PyReadonlyArray1<'_, f64>) -> PyRes<Bound<'py, PyAny>> {
    let r = freq::freqresp(&sys.ss()?, &vec_in(&omega))?;
    Ok(ccube_out(py, &r.h).into_any())
}

/// Bode magnitude (absolute) and unwrapped phase (degrees) per channel (`cefas_lti::response::freq::bode`):
/// `(mag[output, input, k], phase_deg[output, input, k])`.
#[pyfunction]
pub fn bode<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    omega: PyReadonlyArray1<'_, f64>,
) -> PyRes<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let w = vec_in(&omega);
    let b = match sys.as_tf()? {
        Some(t) => vec![vec![freq::bode_tf(&t, &w)?]],
        None => freq::bode(&sys.ss()?, &w)?,
    };
    let mag: Vec<Vec<Vec<f64>>> = b.iter().map(|r| r.iter().map(|c| c.mag.clone()).collect()).collect();
    let ph: Vec<Vec<Vec<f64>>> = b
        .iter()
        .map(|r| r.iter().map(|c| c.phase_deg.clone()).collect())
        .collect();
    Ok((cube_out(py, &mag).into_any(), cube_out(py, &ph).into_any()))
}

/// Nyquist curve `H(j w)` of one channel (`cefas_lti::response::freq::nyquist_tf` / `nyquist`):
/// `(re, im)`.
#[pyfunction]
#[pyo3(signature = (sys, omega, output=0, input=0))]
pub fn nyquist<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    omega: PyReadonlyArray1<'_, f64>,
    output: usize,
    input: usize,
) -> PyRes<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let w = vec_in(&omega);
    let n = match sys.as_tf()? {
        Some(t) => freq::nyquist_tf(&t, &w)?,
        None => freq::nyquist(&sys.ss()?, output, input, &w)?,
    };
    Ok((vec_out(py, n.re).into_any(), vec_out(py, n.im).into_any()))
}

/// Root locus of `1 + k L` (`cefas_lti::response::rlocus::rlocus`, adaptive gains and continuous branches;
/// `rlocus_at` at given gains): `(roots[gain, branch], gains)`.
#[pyfunction]
#[pyo3(signature = (sys, gains=None))]
pub fn rlocus<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    gains: Option<PyReadonlyArray1<'_, f64>>,
) -> PyRes<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let l = sys.tf()?;
    match gains {
        Some(g) => {
            let g = vec_in(&g);
            let r = rlocus_mod::rlocus_at(&l, &g)?;
            Ok((crows_out(py, &r).into_any(), vec_out(py, g).into_any()))
        }
        None => {
            let r = rlocus_mod::rlocus(&l)?;
            Ok((crows_out(py, &r.roots).into_any(), vec_out(py, r.gains).into_any()))
        }
    }
}

/// Continuous Lyapunov equation `A X + X A^T + Q = 0` (`cefas_lti::matrix_eq::lyap`, Bartels-Stewart).
#[pyfunction]
pub fn lyap<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    q: PyReadonlyArray2<'_, f64>,
) -> PyRes<Bound<'py, PyAny>> {
    Ok(mat_out(py, &matrix_eq::lyap(&mat_in(&a), &mat_in(&q))?).into_any())
}

/// Discrete Lyapunov (Stein) equation `A X A^T - X + Q = 0` (`cefas_lti::matrix_eq::dlyap`).
#[pyfunction]
pub fn dlyap<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    q: PyReadonlyArray2<'_, f64>,
) -> PyRes<Bound<'py, PyAny>> {
    Ok(mat_out(py, &matrix_eq::dlyap(&mat_in(&a), &mat_in(&q))?).into_any())
}

/// A Riccati solution as a dict: `X`, `L` (closed-loop eigenvalues), `G` (gain), `residual` (relative),
/// `residual_abs`, `condition`, `refinement_steps`.
pub fn riccati_dict<'py>(py: Python<'py>, s: &RiccatiSolution) -> PyRes<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "X" => mat_out(py, &s.x), "L" => cvec_out(py, &s.closed_loop_poles), "G" => mat_out(py, &s.gain),
        "residual" => s.residual, "residual_abs" => s.residual_abs, "condition" => s.condition,
        "refinement_steps" => s.refinement_steps,
    }))
}

/// CARE `0 = A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q` (`cefas_lti::matrix_eq::riccati::care`: Laub's
/// Schur method with Newton refinement; relative residual and condition estimate).
#[pyfunction]
#[pyo3(signature = (a, b, q, r, s=None))]
pub fn care<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    s: Option<PyReadonlyArray2<'_, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    let s = mat_opt(&s);
    let sol = matrix_eq::riccati::care(&mat_in(&a), &mat_in(&b), &mat_in(&q), &mat_in(&r), s.as_ref())?;
    riccati_dict(py, &sol)
}

/// DARE `0 = A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q`
/// (`cefas_lti::matrix_eq::riccati::dare`: extended symplectic pencil, ordered Schur form, Hewer refinement).
#[pyfunction]
#[pyo3(signature = (a, b, q, r, s=None))]
pub fn dare<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    s: Option<PyReadonlyArray2<'_, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    let s = mat_opt(&s);
    let sol = matrix_eq::riccati::dare(&mat_in(&a), &mat_in(&b), &mat_in(&q), &mat_in(&r), s.as_ref())?;
    riccati_dict(py, &sol)
}

/// Controllability, observability and minimality by the Kalman rank test on a scaled model
/// (`cefas_lti::analysis::ctrb_rank`, `obsv_rank`): `(ctrb_rank, obsv_rank, n)`.
#[pyfunction]
pub fn ranks(sys: Sys<'_>) -> PyRes<(usize, usize, usize)> {
    let s: Ss = sys.ss()?;
    let c = analysis::ctrb_rank(&s, None)?;
    let o = analysis::obsv_rank(&s, None)?;
    Ok((c.rank, o.rank, s.n_states()))
}
