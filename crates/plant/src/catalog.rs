//! The thesis' identified models (tables 3.4 and 5.1, `model-notes.md`) as named plants.
//!
//! Each maps supply voltage (V) to roll pressure in Pa as printed; the plant form multiplies the output by
//! `output_gain = 1e-6` so the controlled variable is in MPa (as the thesis' RL environment and reference
//! ranges use it). The coefficients are kept exactly as printed, so tf051 and tf71_LA have right-half-plane
//! poles and tf051 and tf71 right-half-plane zeros, against the thesis' claim that all are stable.

use cefas_lti::{convert, SsPlant, Tf};

use crate::error::{PlantError, Result};

/// Gain that scales the catalog models' Pa output to MPa.
pub const PA_TO_MPA: f64 = 1e-6;

/// A named identified model.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// Name as in the thesis.
    pub name: &'static str,
    /// Where it comes from.
    pub source: &'static str,
    /// Numerator, descending powers (Pa per V).
    pub num: &'static [f64],
    /// Denominator, descending powers.
    pub den: &'static [f64],
}

/// The four identified models.
pub const CATALOG: [Identified; 4] = [
    Identified {
        name: "tf051",
        source: "table 3.4 / B.2: 5 poles, 1 zero",
        num: &[7670.0, -1187.0],
        den: &[1.0, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6],
    },
    Identified {
        name: "tf71",
        source: "table 5.1: 7 poles, 1 zero",
        num: &[1625.0, -1295.0],
        den: &[1.0, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4],
    },
    Identified {
        name: "tf21_sys",
        source: "table 5.1: 2 poles, 1 zero",
        num: &[7.5e6, 4.6e6],
        den: &[1.0, 0.75, 7.4e-8],
    },
    Identified {
        name: "tf71_LA",
        source: "table 5.1: 7 poles, 1 zero, with the linear actuator",
        num: &[7821.0, -226.5],
        den: &[1.0, 0.6, 0.28, 0.08, 0.02, 0.002, 9e-6, 1.5e-6],
    },
];

impl Identified {
    /// The transfer function voltage -> pressure in Pa, as printed.
    pub fn tf_pa(&self) -> Result<Tf> {
        Ok(Tf::new(self.num, self.den)?)
    }

    /// The transfer function voltage -> pressure in MPa (`tf_pa` times [`PA_TO_MPA`]).
    pub fn tf(&self) -> Result<Tf> {
        Ok(self.tf_pa()?.scaled(PA_TO_MPA))
    }

    /// The MPa model as an exact (zoh) [`SsPlant`] on its controllable canonical realization.
    pub fn plant(&self) -> Result<SsPlant> {
        Ok(SsPlant::new(convert::tf2ss(&self.tf()?)?))
    }
}

/// Names of the catalog models.
pub fn names() -> Vec<&'static str> {
    CATALOG.iter().map(|m| m.name).collect()
}

/// Looks a model up by name (case-sensitive, as in the thesis).
pub fn get(name: &str) -> Result<&'static Identified> {
    CATALOG
        .iter()
        .find(|m| m.name == name)
        .ok_or_else(|| PlantError::param("model", name, format!("unknown; known models: {}", names().join(", "))))
}
