//! Every crate's typed error as a Python exception naming the field.
//!
//! A Rust error becomes an [`Error`]: the crate it came from (`lti`, `control`, `sysid`, `plant`, `rl`,
//! `thesis`), its kind (`input`: what the caller gave is wrong, `numerical`: a method failed with figures,
//! `unsupported`: the operation is not defined for this model, `plant`: the plant refused a state, `io`), the
//! field it names (when it names one) and the message. The Python package (`cefas/_errors.py`) turns it into
//! an instance of a class that is both the crate's class (`cefas.LtiError`, `cefas.ControlError`, ...) and the
//! kind's class (`cefas.InputError`, a `ValueError`; `cefas.NumericalError`, an `ArithmeticError`;
//! `cefas.UnsupportedError`; `cefas.PlantFailure`), all under `cefas.CefasError`, with `.field`.

use cefas_control::ControlError;
use cefas_lti::LtiError;
use cefas_plant::PlantError;
use cefas_rl::RlError;
use cefas_sysid::SysidError;
use pyo3::prelude::*;

/// A cefas error on its way to Python (or a Python error raised while building a result, passed through);
/// boxed, so that `Result`s stay small.
#[derive(Debug)]
pub struct Error(Box<ErrorInfo>);

impl std::ops::Deref for Error {
    type Target = ErrorInfo;
    fn deref(&self) -> &ErrorInfo {
        &self.0
    }
}

impl std::ops::DerefMut for Error {
    fn deref_mut(&mut self) -> &mut ErrorInfo {
        &mut self.0
    }
}

impl From<ErrorInfo> for Error {
    fn from(i: ErrorInfo) -> Self {
        Error(Box::new(i))
    }
}

/// What an [`Error`] holds.
#[derive(Debug)]
pub struct ErrorInfo {
    /// A Python exception raised by the binding's own calls into Python, passed through as it is.
    pub raised: Option<PyErr>,
    /// The crate: `lti`, `control`, `sysid`, `plant`, `rl`, `thesis`.
    pub krate: &'static str,
    /// `input`, `numerical`, `unsupported`, `plant` or `io`.
    pub kind: &'static str,
    /// The field (argument, parameter, matrix) the error names.
    pub field: Option<String>,
    /// The crate's message.
    pub message: String,
}

/// Result of the binding's functions.
pub type PyRes<T> = std::result::Result<T, Error>;

impl Error {
    /// An input error of the binding itself (a shape the Rust API cannot express), reported as `lti`'s.
    pub fn input(krate: &'static str, field: &str, message: impl Into<String>) -> Self {
        ErrorInfo {
            raised: None,
            krate,
            kind: "input",
            field: Some(field.to_string()),
            message: message.into(),
        }
        .into()
    }
}

fn new(krate: &'static str, kind: &'static str, field: Option<&str>, message: String) -> Error {
    ErrorInfo {
        raised: None,
        krate,
        kind,
        field: field.map(|f| f.to_string()),
        message,
    }
    .into()
}

impl From<LtiError> for Error {
    fn from(e: LtiError) -> Self {
        let msg = e.to_string();
        match &e {
            LtiError::DimensionMismatch { what, .. }
            | LtiError::NonFinite { what, .. }
            | LtiError::Invalid { what, .. } => new("lti", "input", Some(what), msg),
            LtiError::Incompatible(_) | LtiError::Parse(_) => new("lti", "input", None, msg),
            LtiError::Unsupported(_) => new("lti", "unsupported", None, msg),
            LtiError::Singular { what, .. } => new("lti", "numerical", Some(what), msg),
            LtiError::NotConverged { method, .. } => new("lti", "numerical", Some(method), msg),
            LtiError::Plant(f) => match f.error().downcast_ref::<PlantError>() {
                Some(p) => p.clone().into(),
                None => new("plant", "plant", None, msg),
            },
            _ => new("lti", "numerical", None, msg),
        }
    }
}

impl From<ControlError> for Error {
    fn from(e: ControlError) -> Self {
        let msg = e.to_string();
        match e {
            ControlError::Lti(l) => l.into(),
            ControlError::InvalidParameter { ref field, .. } => new("control", "input", Some(field), msg),
            ControlError::DimensionMismatch { ref what, .. } => new("control", "input", Some(what), msg),
            ControlError::Profile { ref path, .. } => new("control", "input", Some(path), msg),
            ControlError::SampleTimeMismatch { .. } => new("control", "input", Some("ts"), msg),
            ControlError::NoConversion { ref form, .. } => new("control", "unsupported", Some(form), msg),
            ControlError::NoStabilizingController { .. }
            | ControlError::DisturbanceNotDetectable { .. }
            | ControlError::NotConverged { .. } => new("control", "numerical", None, msg),
            ControlError::Solver { ref solver, .. } => new("control", "numerical", Some(solver), msg),
            _ => new("control", "numerical", None, msg),
        }
    }
}

impl From<SysidError> for Error {
    fn from(e: SysidError) -> Self {
        let msg = e.to_string();
        match e {
            SysidError::Lti(l) => l.into(),
            SysidError::Io { ref path, .. } => new("sysid", "io", Some(path), msg),
            SysidError::Cell { ref column, .. } | SysidError::NonUniformTime { ref column, .. } => {
                new("sysid", "input", Some(column), msg)
            }
            SysidError::RaggedRow { .. } => new("sysid", "input", Some("row"), msg),
            SysidError::NoColumn { ref name, .. } => new("sysid", "input", Some(name), msg),
            SysidError::InvalidParam { ref field, .. } => new("sysid", "input", Some(field), msg),
            SysidError::Dimension { ref what, .. } | SysidError::TooFewSamples { ref what, .. } => {
                new("sysid", "input", Some(what), msg)
            }
            SysidError::ConstantChannel { ref channel, .. } => new("sysid", "input", Some(channel), msg),
            SysidError::NotConverged { ref method, .. } => new("sysid", "numerical", Some(method), msg),
            SysidError::Numerical { ref what, .. } => new("sysid", "numerical", Some(what), msg),
            _ => new("sysid", "numerical", None, msg),
        }
    }
}

impl From<PlantError> for Error {
    fn from(e: PlantError) -> Self {
        let msg = e.to_string();
        match e {
            PlantError::Lti(l) => l.into(),
            PlantError::InvalidParam { ref field, .. } => new("plant", "input", Some(field), msg),
            PlantError::Parse(_) => new("plant", "input", None, msg),
            PlantError::TrimFailed { .. } => new("plant", "numerical", None, msg),
            PlantError::StateOutOfRange { ref quantity, .. } => new("plant", "plant", Some(quantity), msg),
            _ => new("plant", "plant", None, msg),
        }
    }
}

impl From<RlError> for Error {
    fn from(e: RlError) -> Self {
        let msg = e.to_string();
        match e {
            RlError::Plant(l) => l.into(),
            RlError::Loop(c) => c.into(),
            RlError::InvalidParameter { ref field, .. } => new("rl", "input", Some(field), msg),
            RlError::DimensionMismatch { ref what, .. } | RlError::NonFinite { ref what, .. } => {
                new("rl", "input", Some(what), msg)
            }
            RlError::Checkpoint { ref path, .. } | RlError::Io { ref path, .. } => new("rl", "io", Some(path), msg),
            _ => new("rl", "numerical", None, msg),
        }
    }
}

/// Classifies an `anyhow::Error` of the thesis crate (the report, the study): the first typed error in its
/// chain decides the crate and kind (`cefas_thesis::InputError` is the thesis' input error); the message is the
/// whole chain (`a: b: c`).
pub fn thesis(e: anyhow::Error) -> Error {
    let message = e.chain().map(|c| c.to_string()).collect::<Vec<_>>().join(": ");
    for c in e.chain() {
        let typed: Option<Error> = if let Some(x) = c.downcast_ref::<cefas_thesis::InputError>() {
            Some(new("thesis", "input", field_in(&x.0).as_deref(), String::new()))
        } else if let Some(x) = c.downcast_ref::<LtiError>() {
            Some(x.clone().into())
        } else if let Some(x) = c.downcast_ref::<ControlError>() {
            Some(x.clone().into())
        } else if let Some(x) = c.downcast_ref::<SysidError>() {
            Some(x.clone().into())
        } else {
            c.downcast_ref::<PlantError>().map(|x| x.clone().into())
        };
        if let Some(mut t) = typed {
            t.message = message;
            return t;
        }
    }
    new("thesis", "numerical", None, message)
}

/// The field a free-text input error names: the text before its first colon (a scenario key, a flag without
/// its dashes, a path).
fn field_in(msg: &str) -> Option<String> {
    let head = msg.split(':').next().unwrap_or(msg).trim();
    if head.is_empty() {
        None
    } else {
        Some(head.trim_start_matches("--").to_string())
    }
}

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        ErrorInfo {
            raised: Some(e),
            krate: "py",
            kind: "python",
            field: None,
            message: String::new(),
        }
        .into()
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        let mut e = e.0;
        if let Some(raised) = e.raised.take() {
            return raised;
        }
        Python::attach(|py| {
            let made = py
                .import("cefas._errors")
                .and_then(|m| m.getattr("make"))
                .and_then(|f| f.call1((e.krate, e.kind, e.field.clone(), e.message.clone())));
            match made {
                Ok(exc) => PyErr::from_value(exc),
                Err(err) => err,
            }
        })
    }
}
