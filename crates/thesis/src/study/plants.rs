//! The thesis' plants as the study uses them: the registry's entries (`cefas_plant::registry`) with the
//! environment every closed loop on them shares (sample time, voltage limits, output scaling to MPa, the
//! termination band, the reference range: [`cefas_rl::EnvParams`], the thesis' RL environment of section 4.4),
//! and the configuration of `cefas train`.

use std::path::Path;

use anyhow::{Context, Result};
use cefas_lti::Plant;
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::registry::{self, PlantEntry, PlantKind};
use cefas_rl::{DdpgParams, EnvParams, TrainParams};
use serde::{Deserialize, Serialize};

use super::line_control::{self, LineControlConfig};
use super::presets;
use crate::InputError;

/// The plants the report compares the controllers on (section "control").
pub const STUDY_PLANTS: [&str; 4] = ["tf21_sys", "tf71", "tf051", "line"];

/// The plants `cefas train` and `cefas evaluate` accept ([`study_plant`]): [`STUDY_PLANTS`] and
/// [`line_control::PRESSURE_PLANT`], the dynamic line's pressure channel with the temperature PI loop closed
/// (built here: [`StudyPlant::build`]), on which the line-control comparison's agent is trained.
pub const TRAINING_PLANTS: [&str; 5] = ["tf21_sys", "tf71", "tf051", "line", line_control::PRESSURE_PLANT];

/// Seed of the evaluation references (`summary.json` of `cefas train`, `cefas evaluate`, the report).
pub const EVAL_SEED: u64 = 2024;

/// The registry entry of a study plant ([`StudyPlant`]); any other name is an input error listing the study's
/// plants.
pub fn study_plant(name: &str) -> Result<StudyPlant> {
    if !TRAINING_PLANTS.contains(&name) {
        return Err(anyhow::Error::new(InputError(format!(
            "plant {name:?}: unknown; known plants: {}",
            TRAINING_PLANTS.join(", ")
        ))));
    }
    Ok(StudyPlant(registry::find(name)?))
}

/// A study plant: its registry entry (name, units, time scale, linear model, through `Deref`) and its builder,
/// which builds the registry's plants as the registry does and [`PlantKind::DynamicLinePressure`] as the
/// study closes it ([`line_control::pressure_loop_plant`] on the default line and loop settings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyPlant(pub &'static PlantEntry);

impl std::ops::Deref for StudyPlant {
    type Target = PlantEntry;
    fn deref(&self) -> &PlantEntry {
        self.0
    }
}

impl StudyPlant {
    /// The plant, in its native units, at its default initial state.
    pub fn build(&self) -> cefas_plant::Result<Box<dyn Plant>> {
        match self.0.kind {
            PlantKind::DynamicLinePressure => {
                line_control::pressure_loop_plant(DynamicLineParams::default(), &LineControlConfig::default())
                    .map(|p| Box::new(p) as Box<dyn Plant>)
                    .map_err(|e| cefas_plant::PlantError::param("plant", self.0.name, format!("{e:#}")))
            }
            _ => self.0.build(),
        }
    }
}

/// The resolved configuration of a training run (`config.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Plant name.
    pub plant: String,
    /// Seed.
    pub seed: u64,
    /// Environment.
    pub env: EnvParams,
    /// Agent.
    pub agent: DdpgParams,
    /// Training.
    pub train: TrainParams,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            plant: "tf21_sys".into(),
            seed: 1,
            env: EnvParams::default(),
            agent: DdpgParams::default(),
            train: TrainParams::default(),
        }
    }
}

/// The defaults that learn on each plant ([`presets`]; docs/validation.md, RL section).
pub fn plant_defaults(name: &str) -> TrainConfig {
    let p = presets::preset(name).unwrap_or_else(|| presets::Preset {
        env: EnvParams::default(),
        agent: DdpgParams::default(),
        train: TrainParams::default(),
    });
    TrainConfig {
        plant: name.into(),
        seed: 1,
        env: p.env,
        agent: p.agent,
        train: p.train,
    }
}

fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(bv) if bv.is_table() && v.is_table() => merge(bv, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// The plant defaults overridden by a TOML file (unknown keys are an error naming the key).
pub fn resolve_config(plant: &str, file: Option<&Path>) -> Result<TrainConfig> {
    let defaults = plant_defaults(plant);
    let Some(path) = file else { return Ok(defaults) };
    let input = |m: String| anyhow::Error::new(InputError(m));
    let text =
        std::fs::read_to_string(path).map_err(|e| input(format!("cannot read config {}: {e}", path.display())))?;
    let over: toml::Value = toml::from_str(&text).map_err(|e| input(format!("config {}: {e}", path.display())))?;
    let mut base = toml::Value::try_from(&defaults).context("serializing defaults")?;
    merge(&mut base, over);
    let c: TrainConfig = base
        .try_into()
        .map_err(|e| input(format!("config {}: {e}", path.display())))?;
    if c.plant != plant {
        return Err(input(format!(
            "config {}: plant = {:?} but --plant {plant}",
            path.display(),
            c.plant
        )));
    }
    Ok(c)
}

/// The loop settings every controller is judged in on `plant`: the plant's environment defaults (limits,
/// sample time, output gain, termination band, reference range) with the episode length replaced by the
/// plant's time scale from the registry (stated in every evaluation's output).
pub fn evaluation_env(plant: &str) -> Result<EnvParams> {
    let entry = study_plant(plant)?;
    let mut env = plant_defaults(plant).env;
    env.final_time = entry.time_scale_s;
    Ok(env)
}

impl TrainConfig {
    /// The checks `cefas train` makes before it trains, for a configuration read from a file (a run's
    /// `config.json` given to `cefas evaluate` or `cefas train --resume`): a study plant, an environment that
    /// fits it (`EnvParams::validate`, one input, `output_index` among its outputs, at most
    /// `cefas_rl::limits::MAX_EPISODE_STEPS` steps per episode), and valid, bounded agent and training
    /// options. Every failure is an [`InputError`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let input = |e: cefas_rl::RlError| anyhow::Error::new(InputError(e.to_string()));
        let plant = study_plant(&self.plant)?.build()?;
        cefas_rl::ThesisEnv::new(plant, self.env.clone()).map_err(input)?;
        self.agent.validate().map_err(input)?;
        self.train.validate().map_err(input)
    }
}
