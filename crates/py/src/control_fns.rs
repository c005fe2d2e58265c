//! `cefas-control` for Python: LQR, Kalman, LQG, LQI, PID tuning.

use cefas_control::kalman::{self, EstimatorForm, KalmanDesign};
use cefas_control::lqg as lqg_mod;
use cefas_control::lqr::{self as lqr_mod, LqrDesign};
use cefas_control::pidtune::{self as pidtune_mod, PidType, TuneOptions};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::*;
use crate::dict;
use crate::errors::{Error, PyRes};
use crate::model::{PyLti, Sys};

fn lqr_dict<'py>(py: Python<'py>, d: &LqrDesign) -> PyRes<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "K" => mat_out(py, &d.k), "S" => mat_out(py, &d.s), "E" => cvec_out(py, &d.poles),
        "residual" => d.residual, "condition" => d.condition,
    }))
}

fn kalman_dict<'py>(py: Python<'py>, d: &KalmanDesign) -> PyRes<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "L" => mat_out(py, &d.l), "P" => mat_out(py, &d.p), "E" => cvec_out(py, &d.poles),
        "M" => d.m.as_ref().map(|m| mat_out(py, m)), "Z" => d.z.as_ref().map(|m| mat_out(py, m)),
        "residual" => d.residual, "condition" => d.condition,
    }))
}

/// Continuous LQR `u = -K x` minimizing `int x'Qx + u'Ru + 2x'Nu` (`cefas_control::lqr::lqr`, by the CARE).
#[pyfunction]
#[pyo3(signature = (sys, q, r, n=None))]
pub fn lqr<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    n: Option<PyReadonlyArray2<'_, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    let n = mat_opt(&n);
    let s = sys.ss()?;
    let d = if s.domain().is_discrete() {
        lqr_mod::dlqr(&s, &mat_in(&q), &mat_in(&r), n.as_ref())?
    } else {
        lqr_mod::lqr(&s, &mat_in(&q), &mat_in(&r), n.as_ref())?
    };
    lqr_dict(py, &d)
}

/// LQR from the matrices `(A, B)` (`cefas_control::lqr::lqr_ab`, or `dlqr_ab` with `discrete`).
#[pyfunction]
#[pyo3(signature = (a, b, q, r, n=None, discrete=false))]
pub fn lqr_ab<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    n: Option<PyReadonlyArray2<'_, f64>>,
    discrete: bool,
) -> PyRes<Bound<'py, PyDict>> {
    let n = mat_opt(&n);
    let (a, b, q, r) = (mat_in(&a), mat_in(&b), mat_in(&q), mat_in(&r));
    let d = if discrete {
        lqr_mod::dlqr_ab(&a, &b, &q, &r, n.as_ref())?
    } else {
        lqr_mod::lqr_ab(&a, &b, &q, &r, n.as_ref())?
    };
    lqr_dict(py, &d)
}

/// Discrete LQR of a discrete model (`cefas_control::lqr::dlqr`, by the DARE).
#[pyfunction]
#[pyo3(signature = (sys, q, r, n=None))]
pub fn dlqr<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    n: Option<PyReadonlyArray2<'_, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    let n = mat_opt(&n);
    lqr_dict(py, &lqr_mod::dlqr(&sys.ss()?, &mat_in(&q), &mat_in(&r), n.as_ref())?)
}

/// LQR with integral action on the outputs (`cefas_control::lqr::lqi`: the plant augmented by `xi' = -y`).
#[pyfunction]
#[pyo3(signature = (sys, q, r, n=None))]
pub fn lqi<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    n: Option<PyReadonlyArray2<'_, f64>>,
) -> PyRes<Bound<'py, PyDict>> {
    let n = mat_opt(&n);
    lqr_dict(py, &lqr_mod::lqi(&sys.ss()?, &mat_in(&q), &mat_in(&r), n.as_ref())?)
}

/// Steady-state Kalman gain for `x' = A x + B u + G w`, `y = C x + v` (`cefas_control::kalman::lqe`, or
/// `dlqe` with `discrete`): python-control's `lqe(A, G, C, QN, RN, NN)`.
#[pyfunction]
#[pyo3(signature = (a, g, c, qn, rn, nn=None, discrete=false))]
pub fn lqe<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    g: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
    qn: PyReadonlyArray2<'_, f64>,
    rn: PyReadonlyArray2<'_, f64>,
    nn: Option<PyReadonlyArray2<'_, f64>>,
    discrete: bool,
) -> PyRes<Bound<'py, PyDict>> {
    let nn = mat_opt(&nn);
    let (a, g, c, qn, rn) = (mat_in(&a), mat_in(&g), mat_in(&c), mat_in(&qn), mat_in(&rn));
    let d = if discrete {
        kalman::dlqe(&a, &g, &c, &qn, &rn, nn.as_ref())?
    } else {
        kalman::lqe(&a, &g, &c, &qn, &rn, nn.as_ref())?
    };
    kalman_dict(py, &d)
}

/// LQG regulator: LQR on `(Q, R)` and a Kalman filter on `(QN, RN)` with noise input `G` (default `I`)
/// (`cefas_control::lqg::lqg`); the controller as a model from `y` to `u`, and both designs.
#[pyfunction]
#[pyo3(signature = (sys, q, r, qn, rn, g=None, form="current"))]
pub fn lqg<'py>(
    py: Python<'py>,
    sys: Sys<'_>,
    q: PyReadonlyArray2<'_, f64>,
    r: PyReadonlyArray2<'_, f64>,
    qn: PyReadonlyArray2<'_, f64>,
    rn: PyReadonlyArray2<'_, f64>,
    g: Option<PyReadonlyArray2<'_, f64>>,
    form: &str,
) -> PyRes<Bound<'py, PyDict>> {
    let form = match form {
        "current" => EstimatorForm::Current,
        "predictor" => EstimatorForm::Predictor,
        other => {
            return Err(Error::input(
                "control",
                "form",
                format!("invalid form = {other:?}: 'current' or 'predictor'"),
            ))
        }
    };
    let g = mat_opt(&g);
    let d = lqg_mod::lqg(
        &sys.ss()?,
        &mat_in(&q),
        &mat_in(&r),
        g.as_ref(),
        &mat_in(&qn),
        &mat_in(&rn),
        form,
    )?;
    Ok(dict!(py, {
        "controller" => PyLti::new(d.controller),
        "regulator" => lqr_dict(py, &d.regulator)?,
        "filter" => kalman_dict(py, &d.filter)?,
    }))
}

fn pid_type(s: &str) -> PyRes<PidType> {
    Ok(match s.to_ascii_uppercase().as_str() {
        "P" => PidType::P,
        "I" => PidType::I,
        "PI" => PidType::PI,
        "PD" => PidType::PD,
        "PID" => PidType::PID,
        "PIDF" => PidType::PIDF,
        other => {
            return Err(Error::input(
                "control",
                "type",
                format!("invalid type = {other:?}: P, I, PI, PD, PID or PIDF"),
            ))
        }
    })
}

/// PID tuning for a phase margin at a crossover (`cefas_control::pidtune::pidtune`, MATLAB's `pidtune`
/// method: the crossover chosen automatically under a peak-sensitivity bound unless given). The result as
/// JSON (`TuneResult`: kind, gains, the loop report, notes).
#[pyfunction]
#[pyo3(signature = (sys, kind="PI", crossover=None, phase_margin=60.0, ms_max=2.0))]
pub fn pidtune(sys: Sys<'_>, kind: &str, crossover: Option<f64>, phase_margin: f64, ms_max: f64) -> PyRes<String> {
    let opts = TuneOptions {
        phase_margin,
        crossover,
        ms_max,
        ..TuneOptions::default()
    };
    let r = pidtune_mod::pidtune(&sys.tf()?, pid_type(kind)?, &opts)?;
    serde_json::to_string(&r).map_err(|e| Error::input("control", "result", e.to_string()))
}
