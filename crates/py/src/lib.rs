//! # cefas-py: the Python package `cefas` over the cefas library
//!
//! The extension module `cefas._cefas`, built by maturin from the repository root (`pip install .`). Every
//! function here wraps one library function (named in its doc) and converts numpy arrays in and out; the
//! Python layer (`python/cefas/`) gives python-control's `control.matlab` names and argument orders, the
//! result dataclasses, `cefas.sweep` and the exception classes. No numerics are implemented here.
//!
//! Errors: every crate's typed error reaches Python as an exception naming the field (`errors`).

pub mod control_fns;
pub mod convert;
pub mod errors;
pub mod lti_fns;
pub mod model;
pub mod study_fns;
pub mod sysid_fns;

use pyo3::prelude::*;

/// The extension module `cefas._cefas`.
#[pymodule]
fn _cefas(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyLti>()?;
    m.add_class::<sysid_fns::PyIdData>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(model::tf, m)?)?;
    m.add_function(wrap_pyfunction!(model::ss, m)?)?;
    m.add_function(wrap_pyfunction!(model::zpk, m)?)?;
    m.add_function(wrap_pyfunction!(model::model_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::poles, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::zeros, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::dcgain, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::c2d, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::d2c, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::feedback, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::series, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::parallel, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::negate, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::minreal, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::balred, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::ctrb, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::obsv, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::gram, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::hsvd, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::norm, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::all_margins, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::disk_margin, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::sensitivity_peaks, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::stepinfo, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::stepinfo_data, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::time_grid, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::step, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::impulse, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::initial, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::lsim, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::default_omega, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::freqresp, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::bode, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::nyquist, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::rlocus, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::lyap, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::dlyap, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::care, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::dare, m)?)?;
    m.add_function(wrap_pyfunction!(lti_fns::ranks, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::lqr_ab, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::dlqr, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::lqi, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::lqe, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::lqg, m)?)?;
    m.add_function(wrap_pyfunction!(control_fns::pidtune, m)?)?;
    m.add_function(wrap_pyfunction!(sysid_fns::_iddata_from_experiments, m)?)?;
    m.add_function(wrap_pyfunction!(sysid_fns::tfest, m)?)?;
    m.add_function(wrap_pyfunction!(sysid_fns::arx, m)?)?;
    m.add_function(wrap_pyfunction!(sysid_fns::oe, m)?)?;
    m.add_function(wrap_pyfunction!(sysid_fns::n4sid, m)?)?;
    m.add_function(wrap_pyfunction!(sysid_fns::compare, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::plant_entries, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::plant_linear_model, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::plant_default_params, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::actuator_model, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::plant_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::train_config, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::train, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(study_fns::control_line, m)?)?;
    Ok(())
}
