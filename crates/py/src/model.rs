//! The one Python model class, `cefas.LTI`: a transfer function, state-space or zero-pole-gain model
//! (`cefas_lti::Model`) in continuous or discrete time.

use cefas_lti::model_file::{model_from_str, model_to_value};
use cefas_lti::{Domain, Model, Ss, Tf, Zpk};
use numpy::{Complex64, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::convert::{cvec_in, cvec_out, mat_in, mat_out, vec_in, vec_out};
use crate::errors::PyRes;

/// A linear time-invariant model (`cefas_lti::Model`): `kind` is `"tf"`, `"ss"` or `"zpk"`; `dt` is `None`
/// in continuous time and the sample time otherwise. Build it with `cefas.tf`, `cefas.ss` or `cefas.zpk`.
#[pyclass(name = "LTI", module = "cefas._cefas", frozen)]
#[derive(Clone)]
pub struct PyLti {
    /// The model.
    pub model: Model,
}

impl PyLti {
    /// Wraps a model.
    pub fn new(model: impl Into<Model>) -> Self {
        PyLti { model: model.into() }
    }
    /// As state space.
    pub fn ss(&self) -> PyRes<Ss> {
        Ok(self.model.to_ss()?)
    }
    /// As state space, borrowed when the model is one (no copy on the per-call path of the responses).
    pub fn ss_ref(&self) -> PyRes<std::borrow::Cow<'_, Ss>> {
        Ok(match &self.model {
            Model::Ss(s) => std::borrow::Cow::Borrowed(s),
            m => std::borrow::Cow::Owned(m.to_ss()?),
        })
    }
    /// As a SISO transfer function.
    pub fn tf(&self) -> PyRes<Tf> {
        Ok(self.model.to_tf()?)
    }
    /// The transfer function when the model is one (or a zpk), `None` for state space: the SISO functions take
    /// the polynomial path on transfer functions as python-control does.
    pub fn as_tf(&self) -> PyRes<Option<Tf>> {
        Ok(match &self.model {
            Model::Tf(t) => Some(t.clone()),
            Model::Zpk(_) => Some(self.model.to_tf()?),
            Model::Ss(_) => None,
        })
    }
}

/// A transfer function `num(s)/den(s)` (descending powers).
#[pyfunction]
#[pyo3(signature = (num, den, dt=None))]
pub fn tf(num: PyReadonlyArray1<'_, f64>, den: PyReadonlyArray1<'_, f64>, dt: Option<f64>) -> PyRes<PyLti> {
    let d = Domain::from_ts(dt)?;
    Ok(PyLti::new(Tf::with_domain(&vec_in(&num), &vec_in(&den), d)?))
}

/// A state-space model `x' = A x + B u`, `y = C x + D u`.
#[pyfunction]
#[pyo3(signature = (a, b, c, d, dt=None))]
pub fn ss(
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
    d: PyReadonlyArray2<'_, f64>,
    dt: Option<f64>,
) -> PyRes<PyLti> {
    let dom = Domain::from_ts(dt)?;
    Ok(PyLti::new(Ss::with_domain(
        mat_in(&a),
        mat_in(&b),
        mat_in(&c),
        mat_in(&d),
        dom,
    )?))
}

/// A zero-pole-gain model `k prod(s - z) / prod(s - p)`.
#[pyfunction]
#[pyo3(signature = (zeros, poles, gain, dt=None))]
pub fn zpk(
    zeros: PyReadonlyArray1<'_, Complex64>,
    poles: PyReadonlyArray1<'_, Complex64>,
    gain: f64,
    dt: Option<f64>,
) -> PyRes<PyLti> {
    let dom = Domain::from_ts(dt)?;
    Ok(PyLti::new(Zpk::with_domain(
        &cvec_in(&zeros),
        &cvec_in(&poles),
        gain,
        dom,
    )?))
}

/// Reads a model from the JSON of a model file (`{"tf": {"num": [...], "den": [...]}, "ts": null}`, ...).
#[pyfunction]
pub fn model_from_json(text: &str) -> PyRes<PyLti> {
    Ok(PyLti::new(model_from_str(text)?))
}

#[pymethods]
impl PyLti {
    /// `"tf"`, `"ss"` or `"zpk"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.model {
            Model::Tf(_) => "tf",
            Model::Ss(_) => "ss",
            Model::Zpk(_) => "zpk",
        }
    }
    /// Sample time (`None`: continuous time).
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.model.domain().ts()
    }
    /// Number of inputs.
    #[getter]
    fn ninputs(&self) -> usize {
        match &self.model {
            Model::Ss(s) => s.n_inputs(),
            _ => 1,
        }
    }
    /// Number of outputs.
    #[getter]
    fn noutputs(&self) -> usize {
        match &self.model {
            Model::Ss(s) => s.n_outputs(),
            _ => 1,
        }
    }
    /// Number of states (the order of a transfer function).
    #[getter]
    fn nstates(&self) -> PyRes<usize> {
        Ok(match &self.model {
            Model::Ss(s) => s.n_states(),
            Model::Tf(t) => t.order(),
            Model::Zpk(z) => z.poles().len(),
        })
    }
    /// Numerator coefficients (descending powers) of a SISO model.
    #[getter]
    fn num<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, self.tf()?.num().to_vec()))
    }
    /// Denominator coefficients (descending powers) of a SISO model.
    #[getter]
    fn den<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, self.tf()?.den().to_vec()))
    }
    /// State matrix of the state-space realization.
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray2<f64>>> {
        Ok(mat_out(py, self.ss()?.a()))
    }
    /// Input matrix.
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray2<f64>>> {
        Ok(mat_out(py, self.ss()?.b()))
    }
    /// Output matrix.
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray2<f64>>> {
        Ok(mat_out(py, self.ss()?.c()))
    }
    /// Feedthrough matrix.
    #[getter(D)]
    fn d<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray2<f64>>> {
        Ok(mat_out(py, self.ss()?.d()))
    }
    /// Zeros of a zpk model (the model's zeros for the others: see `cefas.zeros`).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray1<Complex64>>> {
        Ok(match &self.model {
            Model::Zpk(z) => cvec_out(py, z.zeros()),
            _ => cvec_out(py, &self.tf()?.zeros()?),
        })
    }
    /// Poles of a zpk model.
    #[getter]
    fn p<'py>(&self, py: Python<'py>) -> PyRes<Bound<'py, PyArray1<Complex64>>> {
        Ok(match &self.model {
            Model::Zpk(z) => cvec_out(py, z.poles()),
            _ => cvec_out(py, &self.tf()?.poles()?),
        })
    }
    /// Gain of a zpk model.
    #[getter]
    fn k(&self) -> PyRes<f64> {
        Ok(match &self.model {
            Model::Zpk(z) => z.gain(),
            _ => cefas_lti::convert::tf2zpk(&self.tf()?)?.gain(),
        })
    }
    /// The state-space realization (controllable canonical form for a transfer function).
    fn to_ss(&self) -> PyRes<PyLti> {
        Ok(PyLti::new(self.ss()?))
    }
    /// The transfer function (SISO).
    fn to_tf(&self) -> PyRes<PyLti> {
        Ok(PyLti::new(self.tf()?))
    }
    /// The zero-pole-gain form (SISO).
    fn to_zpk(&self) -> PyRes<PyLti> {
        Ok(PyLti::new(cefas_lti::convert::tf2zpk(&self.tf()?)?))
    }
    /// The model as a model file's JSON (what `cefas lti` reads).
    fn to_json(&self) -> String {
        model_to_value(&self.model).to_string()
    }
    /// Pickling (Ray ships models between processes): the model file's JSON.
    fn __reduce__(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, (String,))> {
        let f = py.import("cefas._cefas")?.getattr("model_from_json")?;
        Ok((f.unbind(), (self.to_json(),)))
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyLti>().is_ok_and(|o| o.get().model == self.model)
    }
    /// `self * other`: `other` first, then `self` (python-control's product; `cefas_lti::connect::series`).
    fn __mul__(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        match self.coerce(other)? {
            Some(o) => Ok(Some(PyLti::combine(&o, self, "series")?)),
            None => Ok(None),
        }
    }
    fn __rmul__(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        match self.coerce(other)? {
            Some(o) => Ok(Some(PyLti::combine(self, &o, "series")?)),
            None => Ok(None),
        }
    }
    /// `self + other` (`cefas_lti::connect::parallel`).
    fn __add__(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        match self.coerce(other)? {
            Some(o) => Ok(Some(PyLti::combine(self, &o, "parallel")?)),
            None => Ok(None),
        }
    }
    fn __radd__(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        match self.coerce(other)? {
            Some(o) => Ok(Some(PyLti::combine(&o, self, "parallel")?)),
            None => Ok(None),
        }
    }
    /// `-self`.
    fn __neg__(&self) -> PyRes<PyLti> {
        Ok(match &self.model {
            Model::Ss(s) => PyLti::new(s.neg()),
            _ => PyLti::new(self.tf()?.neg()),
        })
    }
    fn __sub__(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        match self.coerce(other)? {
            Some(o) => Ok(Some(PyLti::combine(self, &o.__neg__()?, "parallel")?)),
            None => Ok(None),
        }
    }
    fn __rsub__(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        match self.coerce(other)? {
            Some(o) => Ok(Some(PyLti::combine(&o, &self.__neg__()?, "parallel")?)),
            None => Ok(None),
        }
    }
    /// Negative unit feedback around `self` with `other` in the return path (`sign=-1`).
    #[pyo3(signature = (other=None, sign=-1.0))]
    fn feedback(&self, other: Option<&Bound<'_, PyAny>>, sign: f64) -> PyRes<PyLti> {
        use cefas_lti::connect;
        let h = match other {
            Some(o) => self
                .coerce(o)?
                .ok_or_else(|| crate::errors::Error::input("lti", "other", "expected an LTI or a number"))?,
            None => PyLti::new(Tf::with_domain(&[1.0], &[1.0], self.model.domain())?),
        };
        if let (Some(x), Some(y)) = (self.as_tf()?, h.as_tf()?) {
            return Ok(PyLti::new(x.feedback(&y, sign)?));
        }
        Ok(PyLti::new(connect::feedback(&self.ss()?, &h.ss()?, sign)?))
    }

    fn __repr__(&self) -> String {
        let dt = match self.model.domain().ts() {
            Some(t) => format!(", dt={t}"),
            None => String::new(),
        };
        match &self.model {
            Model::Tf(t) => format!("LTI(tf, num={:?}, den={:?}{dt})", t.num(), t.den()),
            Model::Ss(s) => format!(
                "LTI(ss, {} states, {} inputs, {} outputs{dt})",
                s.n_states(),
                s.n_inputs(),
                s.n_outputs()
            ),
            Model::Zpk(z) => format!(
                "LTI(zpk, zeros={:?}, poles={:?}, k={}{dt})",
                z.zeros(),
                z.poles(),
                z.gain()
            ),
        }
    }
}

impl PyLti {
    /// `other` as a model: an `LTI`, or a number as a static gain in this model's time domain.
    fn coerce(&self, other: &Bound<'_, PyAny>) -> PyRes<Option<PyLti>> {
        if let Ok(o) = other.cast::<PyLti>() {
            return Ok(Some(o.get().clone()));
        }
        match other.extract::<f64>() {
            Ok(k) => Ok(Some(PyLti::new(Tf::with_domain(&[k], &[1.0], self.model.domain())?))),
            Err(_) => Ok(None),
        }
    }

    fn combine(a: &PyLti, b: &PyLti, op: &str) -> PyRes<PyLti> {
        use cefas_lti::connect;
        if let (Some(x), Some(y)) = (a.as_tf()?, b.as_tf()?) {
            return Ok(PyLti::new(match op {
                "series" => x.series(&y)?,
                "parallel" => x.parallel(&y)?,
                _ => x.feedback(&y, -1.0)?,
            }));
        }
        let (x, y) = (a.ss()?, b.ss()?);
        Ok(PyLti::new(match op {
            "series" => connect::series(&x, &y)?,
            "parallel" => connect::parallel(&x, &y)?,
            _ => connect::feedback(&x, &y, -1.0)?,
        }))
    }
}

/// Model arguments: an `LTI` (Python turns numbers into static gains first).
pub type Sys<'a> = PyRef<'a, PyLti>;
