//! `cefas-sysid` for Python: identification data, tfest, ARX, OE, N4SID, compare.

use cefas_sysid::compare::{compare_tf, Comparison};
use cefas_sysid::fit::FitMetrics;
use cefas_sysid::n4sid::{compare_ss, n4sid as n4sid_fn, N4sidOptions, SubspaceMethod};
use cefas_sysid::tfest::{Delay, InitialCondition};
use cefas_sysid::{arx as arx_mod, oe as oe_mod, IdData, TfestOptions};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::*;
use crate::dict;
use crate::errors::{Error, PyRes};
use crate::model::{PyLti, Sys};

/// Identification data (`cefas_sysid::IdData`): outputs `y[channel, k]` and inputs `u[channel, k]` sampled
/// every `ts` seconds; more experiments by `merge`.
#[pyclass(name = "IdData", module = "cefas._cefas", frozen)]
#[derive(Clone)]
pub struct PyIdData {
    /// The data.
    pub data: IdData,
}

#[pymethods]
impl PyIdData {
    #[new]
    fn new(y: PyReadonlyArray2<'_, f64>, u: PyReadonlyArray2<'_, f64>, ts: f64) -> PyRes<Self> {
        Ok(PyIdData {
            data: IdData::new(rows_in(&y), rows_in(&u), ts)?,
        })
    }
    /// Sample time (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.data.ts()
    }
    /// Number of experiments.
    #[getter]
    fn n_experiments(&self) -> usize {
        self.data.n_experiments()
    }
    /// Outputs of experiment `e` as `[channel, k]`.
    #[pyo3(signature = (e=0))]
    fn y<'py>(&self, py: Python<'py>, e: usize) -> PyRes<Bound<'py, PyAny>> {
        let ex = self.experiment_checked(e)?;
        Ok(rows_out(py, &ex.y).into_any())
    }
    /// Inputs of experiment `e` as `[channel, k]`.
    #[pyo3(signature = (e=0))]
    fn u<'py>(&self, py: Python<'py>, e: usize) -> PyRes<Bound<'py, PyAny>> {
        let ex = self.experiment_checked(e)?;
        Ok(rows_out(py, &ex.u).into_any())
    }
    /// Both data sets as experiments of one (`IdData::merge`).
    fn merge(&self, other: &PyIdData) -> PyRes<PyIdData> {
        Ok(PyIdData {
            data: self.data.merge(&other.data)?,
        })
    }
    /// Samples `start..stop` of every experiment (`IdData::slice`).
    fn slice(&self, start: usize, stop: usize) -> PyRes<PyIdData> {
        Ok(PyIdData {
            data: self.data.slice(start..stop)?,
        })
    }
    fn __len__(&self) -> usize {
        self.data.total_len()
    }
    fn __repr__(&self) -> String {
        format!(
            "IdData({} outputs, {} inputs, {} samples in {} experiment(s), ts={})",
            self.data.n_outputs(),
            self.data.n_inputs(),
            self.data.total_len(),
            self.data.n_experiments(),
            self.data.ts()
        )
    }
    /// Pickling (one experiment: `IdData(y, u, ts)`; more: merged back).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyRes<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let exps: Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)> = self
            .data
            .experiments()
            .iter()
            .map(|e| (rows_out(py, &e.y).into_any(), rows_out(py, &e.u).into_any()))
            .collect();
        let f = py.import("cefas._cefas")?.getattr("_iddata_from_experiments")?;
        let args = (exps, self.data.ts()).into_pyobject(py)?.into_any();
        Ok((f, args))
    }
}

impl PyIdData {
    fn experiment_checked(&self, e: usize) -> PyRes<&cefas_sysid::data::Experiment> {
        self.data
            .experiments()
            .get(e)
            .ok_or_else(|| Error::input("sysid", "e", format!("experiment {e} of {}", self.data.n_experiments())))
    }
}

/// Rebuilds data from `[(y, u), ...]` experiments (the pickle path).
#[pyfunction]
pub fn _iddata_from_experiments(
    exps: Vec<(PyReadonlyArray2<'_, f64>, PyReadonlyArray2<'_, f64>)>,
    ts: f64,
) -> PyRes<PyIdData> {
    let mut it = exps.iter();
    let Some((y, u)) = it.next() else {
        return Err(Error::input("sysid", "experiments", "no experiment"));
    };
    let mut d = IdData::new(rows_in(y), rows_in(u), ts)?;
    for (y, u) in it {
        d = d.merge(&IdData::new(rows_in(y), rows_in(u), ts)?)?;
    }
    Ok(PyIdData { data: d })
}

fn fit_dict<'py>(py: Python<'py>, m: &FitMetrics) -> PyRes<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "fit" => m.fit, "mse" => m.mse, "fpe" => m.fpe, "aic" => m.aic, "naic" => m.naic, "aicc" => m.aicc,
        "bic" => m.bic, "n" => m.n, "n_params" => m.n_params,
    }))
}

fn ic(s: &str) -> PyRes<InitialCondition> {
    match s {
        "estimate" => Ok(InitialCondition::Estimate),
        "zero" => Ok(InitialCondition::Zero),
        other => Err(Error::input(
            "sysid",
            "initial_condition",
            format!("invalid initial_condition = {other:?}: 'estimate' or 'zero'"),
        )),
    }
}

/// Continuous-time transfer function with `n_poles` poles and `n_zeros` zeros from sampled data
/// (`cefas_sysid::tfest`: SRIVC initialization, Levenberg-Marquardt on the simulation error; MATLAB's
/// `tfest`). `delay` samples fixed, or searched up to `max_delay`.
#[pyfunction]
#[pyo3(signature = (data, n_poles, n_zeros, delay=0, max_delay=None, initial_condition="estimate",
                    enforce_stability=false, max_iterations=50))]
pub fn tfest<'py>(
    py: Python<'py>,
    data: &PyIdData,
    n_poles: usize,
    n_zeros: usize,
    delay: usize,
    max_delay: Option<usize>,
    initial_condition: &str,
    enforce_stability: bool,
    max_iterations: usize,
) -> PyRes<Bound<'py, PyDict>> {
    let opts = TfestOptions {
        delay: match max_delay {
            Some(max) => Delay::Search { max },
            None => Delay::Fixed(delay),
        },
        enforce_stability,
        initial_condition: ic(initial_condition)?,
        max_iterations,
        ..TfestOptions::default()
    };
    let d = data.data.clone();
    let e = py.detach(|| cefas_sysid::tfest(&d, n_poles, n_zeros, &opts))?;
    Ok(dict!(py, {
        "model" => PyLti::new(e.model.clone()),
        "delay" => e.delay, "ts" => e.ts,
        "params" => vec_out(py, e.params.clone()), "std_errors" => vec_out(py, e.std_errors.clone()),
        "covariance" => rows_out(py, &e.covariance),
        "noise_variance" => e.noise_variance,
        "metrics" => fit_dict(py, &e.metrics)?,
        "init_fit" => e.init_fit, "iterations" => e.iterations, "converged" => e.converged,
    }))
}

/// ARX model `A(q) y = B(q) u(k - nk) + e` by least squares (`cefas_sysid::arx::arx`), MATLAB's
/// `arx(data, [na nb nk])`.
#[pyfunction]
pub fn arx<'py>(py: Python<'py>, data: &PyIdData, na: usize, nb: usize, nk: usize) -> PyRes<Bound<'py, PyDict>> {
    let m = arx_mod::arx(&data.data, na, nb, nk)?;
    Ok(dict!(py, {
        "a" => vec_out(py, m.a.clone()), "b" => vec_out(py, m.b.clone()), "nk" => m.nk, "ts" => m.ts,
        "std_errors" => vec_out(py, m.std_errors.clone()), "noise_variance" => m.noise_variance,
        "metrics" => fit_dict(py, &m.metrics)?,
    }))
}

/// Output-error model `y = B(q)/F(q) u(k - nk) + e` (`cefas_sysid::oe::oe`, Gauss-Newton on the simulation
/// error), MATLAB's `oe(data, [nb nf nk])`.
#[pyfunction]
pub fn oe<'py>(py: Python<'py>, data: &PyIdData, nb: usize, nf: usize, nk: usize) -> PyRes<Bound<'py, PyDict>> {
    let m = oe_mod::oe(&data.data, nb, nf, nk)?;
    Ok(dict!(py, {
        "b" => vec_out(py, m.b.clone()), "f" => vec_out(py, m.f.clone()), "nk" => m.nk, "ts" => m.ts,
        "std_errors" => vec_out(py, m.std_errors.clone()), "iterations" => m.iterations,
        "metrics" => fit_dict(py, &m.metrics)?,
    }))
}

/// Discrete state-space model by subspace identification (`cefas_sysid::n4sid::n4sid`: PO-MOESP or N4SID
/// weighting, order at the largest singular-value gap unless given).
#[pyfunction]
#[pyo3(signature = (data, order=None, block_rows=15, method="moesp", feedthrough=true))]
pub fn n4sid<'py>(
    py: Python<'py>,
    data: &PyIdData,
    order: Option<usize>,
    block_rows: usize,
    method: &str,
    feedthrough: bool,
) -> PyRes<Bound<'py, PyDict>> {
    let method = match method {
        "moesp" => SubspaceMethod::Moesp,
        "n4sid" => SubspaceMethod::N4sid,
        other => {
            return Err(Error::input(
                "sysid",
                "method",
                format!("invalid method = {other:?}: 'moesp' or 'n4sid'"),
            ))
        }
    };
    let opts = N4sidOptions {
        block_rows,
        order,
        method,
        feedthrough,
    };
    let r = n4sid_fn(&data.data, &opts)?;
    Ok(dict!(py, {
        "model" => PyLti::new(r.model.clone()), "order" => r.order,
        "singular_values" => vec_out(py, r.singular_values.clone()), "x0" => vec_out(py, r.x0.clone()),
        "metrics" => fit_dict(py, &r.metrics)?,
    }))
}

fn comparison<'py>(py: Python<'py>, c: &Comparison) -> PyRes<Bound<'py, PyDict>> {
    Ok(dict!(py, {
        "yhat" => c.yhat.iter().map(|y| vec_out(py, y.clone())).collect::<Vec<_>>(),
        "metrics" => fit_dict(py, &c.metrics)?,
    }))
}

/// A model's simulated output against the data with its fit (`cefas_sysid::compare::compare_tf` for a
/// continuous transfer function with an input delay in samples; `cefas_sysid::n4sid::compare_ss` for a discrete
/// state-space model, one result per output). MATLAB's `compare`.
#[pyfunction]
#[pyo3(signature = (data, model, delay=0, initial_condition="estimate", n_params=None))]
pub fn compare<'py>(
    py: Python<'py>,
    data: &PyIdData,
    model: Sys<'_>,
    delay: usize,
    initial_condition: &str,
    n_params: Option<usize>,
) -> PyRes<Vec<Bound<'py, PyDict>>> {
    match &model.model {
        cefas_lti::Model::Ss(s) if s.domain().is_discrete() => {
            compare_ss(s, &data.data)?.iter().map(|c| comparison(py, c)).collect()
        }
        _ => {
            let t = model.tf()?;
            let np = n_params.unwrap_or(t.num().len() + t.den().len() - 1);
            Ok(vec![comparison(
                py,
                &compare_tf(&t, delay, &data.data, ic(initial_condition)?, np)?,
            )?])
        }
    }
}
