//! The plant registry: every built-in plant once, with its name, builder, linear model, units and time scale.
//!
//! `cefas train`, `evaluate`, `compare`, `simulate`, the report and the Python package take their plant names
//! from [`entries`]; adding a plant is one entry here (and its physics in its own module). Each entry builds
//! the plant in its native units (the identified models map volts to pascals as printed; the line's output is
//! already scaled by its `line.output_gain`, MPa by default) and gives the linear model controllers are
//! designed on, with the operating point it is valid about.
//!
//! The time scale is the horizon over which a closed loop on the plant is judged: long enough for a well-tuned
//! loop to settle (tf71's slowest pole is at -0.0054 rad/s: its loops settle in hundreds of seconds, so a 200 s
//! episode cannot judge them).

use cefas_lti::{convert, Plant, SsPlant, Tf};

use crate::catalog::{self, Identified};
use crate::error::{PlantError, Result};
use crate::line::Line;
use crate::linearize;
use crate::params::PlantParams;

/// A named signal with its unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SignalSpec {
    /// What it is.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
}

/// What a registry entry builds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantKind {
    /// A thesis identified model (tables 3.4 and 5.1), exact zoh on its canonical realization.
    Identified(&'static Identified),
    /// The thesis' first-principles line (actuator + gap + static rolling), default parameters (table 3.2).
    Line,
    /// The dynamic line ([`crate::dynamic`]): three inputs (voltage, roll speed, heating), fifteen outputs,
    /// default parameters; its linear model is MIMO ([`crate::dynamic::linearize_dynamic`]).
    DynamicLine,
    /// The dynamic line with the roll speed at its nominal value and the gap temperature held by a PI loop
    /// on the heating: the actuator voltage in, the mean roll pressure (MPa) out, at the nominal operating
    /// point (a plant for the one-input RL environment). The temperature loop is the study's (the line-control
    /// comparison's decentralized PI, in `cefas-control`, which this crate does not depend on): the study
    /// builds it (`cefas_thesis::study::plants::study_plant(name)?.build()`); [`PlantEntry::build`] refuses.
    DynamicLinePressure,
}

/// One built-in plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantEntry {
    /// Name used on the command line and in files.
    pub name: &'static str,
    /// One line on what it is and where it comes from.
    pub description: &'static str,
    /// The input.
    pub input: SignalSpec,
    /// The output.
    pub output: SignalSpec,
    /// Horizon (s) over which a closed loop on this plant is judged.
    pub time_scale_s: f64,
    /// What it builds.
    pub kind: PlantKind,
}

/// The linear model of a plant about an operating point, in the plant's native units.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// Input to output, deviations from the operating point.
    pub tf: Tf,
    /// Input at the operating point.
    pub u0: f64,
    /// Output at the operating point.
    pub y0: f64,
    /// How it was obtained, in words.
    pub note: String,
}

/// The operating point the line's linear model is taken at (its output units, MPa by default): the middle of
/// the thesis' 20-80 MPa reference range.
pub const LINE_NOMINAL_OUTPUT: f64 = 50.0;

const VOLTAGE: SignalSpec = SignalSpec {
    name: "supply voltage",
    unit: "V",
};
const PRESSURE_PA: SignalSpec = SignalSpec {
    name: "roll pressure",
    unit: "Pa",
};

static ENTRIES: [PlantEntry; 7] = [
    PlantEntry {
        name: "tf21_sys",
        description: "identified model tf21_sys (table 5.1: 2 poles, 1 zero)",
        input: VOLTAGE,
        output: PRESSURE_PA,
        time_scale_s: 200.0,
        kind: PlantKind::Identified(&catalog::CATALOG[2]),
    },
    PlantEntry {
        name: "tf71",
        description: "identified model tf71 (table 5.1: 7 poles, 1 zero)",
        input: VOLTAGE,
        output: PRESSURE_PA,
        time_scale_s: 1000.0,
        kind: PlantKind::Identified(&catalog::CATALOG[1]),
    },
    PlantEntry {
        name: "tf051",
        description: "identified model tf051 (table 3.4 / B.2: 5 poles, 1 zero)",
        input: VOLTAGE,
        output: PRESSURE_PA,
        time_scale_s: 200.0,
        kind: PlantKind::Identified(&catalog::CATALOG[0]),
    },
    PlantEntry {
        name: "line",
        description: "the first-principles line: 7-state actuator, gap and static rolling (table 3.2 defaults)",
        input: VOLTAGE,
        output: SignalSpec {
            name: "mean roll pressure",
            unit: "MPa",
        },
        time_scale_s: 200.0,
        kind: PlantKind::Line,
    },
    PlantEntry {
        name: "tf71_LA",
        description: "identified model tf71_LA (table 5.1: 7 poles, 1 zero, with the linear actuator)",
        input: VOLTAGE,
        output: PRESSURE_PA,
        time_scale_s: 1000.0,
        kind: PlantKind::Identified(&catalog::CATALOG[3]),
    },
    PlantEntry {
        name: "dynamic_line",
        description: "the dynamic CEFAS line: actuator with two-way force coupling, roll drive, joule heating, \
                      thermal line, densification (docs/model.md, the dynamic line)",
        input: SignalSpec {
            name: "actuator voltage, roll speed, heating power",
            unit: "V, rpm, W",
        },
        output: SignalSpec {
            name: "roll force, mean pressure, gap temperature, exit density, auxiliaries",
            unit: "N, Pa, K, -, ...",
        },
        time_scale_s: 600.0,
        kind: PlantKind::DynamicLine,
    },
    PlantEntry {
        name: "dynamic_line_pressure",
        description: "the dynamic CEFAS line's pressure channel: roll speed nominal, gap temperature held by the \
                      line-control PI loop on the heating, at the nominal operating point",
        input: VOLTAGE,
        output: SignalSpec {
            name: "mean roll pressure",
            unit: "MPa",
        },
        time_scale_s: 6.0,
        kind: PlantKind::DynamicLinePressure,
    },
];

/// Every built-in plant.
pub fn entries() -> &'static [PlantEntry] {
    &ENTRIES
}

/// The names of the built-in plants, in registry order.
pub fn names() -> Vec<&'static str> {
    ENTRIES.iter().map(|e| e.name).collect()
}

/// The entry called `name`; an unknown name is an error listing the known ones.
pub fn find(name: &str) -> Result<&'static PlantEntry> {
    ENTRIES
        .iter()
        .find(|e| e.name == name)
        .ok_or_else(|| PlantError::param("plant", name, format!("unknown; known plants: {}", names().join(", "))))
}

impl PlantEntry {
    /// The plant, in its native units, at its default initial state.
    pub fn build(&self) -> Result<Box<dyn Plant>> {
        Ok(match self.kind {
            PlantKind::Identified(m) => Box::new(SsPlant::new(convert::tf2ss(&m.tf_pa()?)?)),
            PlantKind::Line => Box::new(Line::new(&PlantParams::default())?),
            PlantKind::DynamicLine => Box::new(crate::dynamic::DynamicLine::new(
                crate::dynamic::DynamicLineParams::default(),
            )?),
            PlantKind::DynamicLinePressure => return Err(study_built(self.name)),
        })
    }

    /// The linear model controllers are designed on, with its operating point. Identified models: the
    /// transfer function as printed, about `(0, 0)`. The line: its linearization about
    /// [`LINE_NOMINAL_OUTPUT`] reduced to the integrator and the lightly damped pair
    /// ([`linearize::reduced_model`]).
    pub fn linear_model(&self) -> Result<LinearModel> {
        match self.kind {
            PlantKind::Identified(m) => Ok(LinearModel {
                tf: m.tf_pa()?,
                u0: 0.0,
                y0: 0.0,
                note: format!("identified model ({})", m.source),
            }),
            PlantKind::Line => {
                let line = Line::new(&PlantParams::default())?;
                let trim = linearize::trim(&line, LINE_NOMINAL_OUTPUT)?;
                let (tf, note) = linearize::reduced_model(&line, &trim)?;
                Ok(LinearModel {
                    tf,
                    u0: trim.voltage,
                    y0: trim.output,
                    note,
                })
            }
            PlantKind::DynamicLine => Err(PlantError::param(
                "plant",
                self.name,
                "a MIMO plant: its linear model is cefas_plant::dynamic::linearize_dynamic (an Ss with named channels)",
            )),
            PlantKind::DynamicLinePressure => Err(PlantError::param(
                "plant",
                self.name,
                "no linear model: the dynamic line's 2x2 linearization is \
                 cefas_thesis::study::line_control::design_model",
            )),
        }
    }
}

fn study_built(name: &str) -> PlantError {
    PlantError::param(
        "plant",
        name,
        "closed with the study's temperature loop: built by cefas_thesis::study::plants::study_plant",
    )
}
