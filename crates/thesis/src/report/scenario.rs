//! The scenario of a report: every default, overridable from a TOML file (one table per section; unknown keys
//! and out-of-range values are rejected with the key named). It depends on nothing else in the report.

use anyhow::Result;
use cefas_plant::linearize::trim;
use cefas_plant::{line::Line, params::PlantParams};
use serde::Deserialize;

use crate::study::plants::{plant_defaults, TrainConfig};
use crate::InputError;

/// The whole scenario of a run. Every field has a documented default; a TOML file overrides any of them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Seed of every random draw (PRBS, noise, RL).
    pub seed: u64,
    /// Identified models (figs. 4.2, 5.2, 5.3).
    pub models: ModelsCfg,
    /// Root locus and Nyquist of tf051 (fig. 5.3).
    pub stability: StabilityCfg,
    /// Linear actuator (figs. 3.7, 4.1).
    pub actuator: ActuatorCfg,
    /// PRBS experiment and identification (figs. 3.9-3.15, 5.1; tables 3.4, 5.1).
    pub identification: IdentCfg,
    /// PID on the nonlinear line (fig. 4.4, table 5.2 row 1).
    pub line_pid: LinePidCfg,
    /// DDPG training and evaluation (figs. 5.4-5.6) and the comparison's references.
    pub rl: RlCfg,
    /// The plant parameters of the simulated sections (identification rig, line PID).
    pub plant: PlantCfg,
    /// The user's own identification data (chapter 3.2 then runs on it instead of the simulated rig).
    pub data: DataCfg,
}

/// `[plant]`: which plant parameters the simulated sections use.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantCfg {
    /// A built-in preset (`default` or `thesis-as-run`, `cefas_plant::params::PlantParams::preset`).
    pub preset: Option<String>,
    /// A plant parameter file (TOML, `cefas_plant::params`); excludes `preset`. Relative to the working directory.
    pub params: Option<std::path::PathBuf>,
}

impl PlantCfg {
    /// The plant parameters: the file, else the preset, else the defaults (tables 3.1, 3.2). Errors name
    /// `plant.preset` / `plant.params`.
    pub fn params(&self) -> Result<PlantParams> {
        match (&self.preset, &self.params) {
            (Some(_), Some(_)) => Err(range_err("plant", "give either plant.preset or plant.params, not both")),
            (Some(name), None) => PlantParams::preset(name).map_err(|e| range_err("plant.preset", e.to_string())),
            (None, Some(path)) => PlantParams::from_file(path).map_err(|e| range_err("plant.params", e.to_string())),
            (None, None) => Ok(PlantParams::default()),
        }
    }
}

/// `[data]`: the user's identification data, in script B.4's layout (`act_data01.xlsx`): column 0 time (s,
/// uniform), column 1 the pressure at (-1.25,0) (Pa), column 2 the pressure at (0,0) (Pa), column 3 the actuator
/// movement (m), and, since B.4 loads it from `u_input.mat`, column 4 the input voltage `u` (V). CSV or
/// XLSX/XLS/ODS (by extension); a header row is allowed.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DataCfg {
    /// The data file of zone (-1.25,0) (and of zone (0,0) too when `file00` is not given).
    pub file: Option<std::path::PathBuf>,
    /// A separate file for zone (0,0) (same layout; its column 2 is used): one file per zone.
    pub file00: Option<std::path::PathBuf>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            seed: 2024,
            models: ModelsCfg::default(),
            stability: StabilityCfg::default(),
            actuator: ActuatorCfg::default(),
            identification: IdentCfg::default(),
            line_pid: LinePidCfg::default(),
            rl: RlCfg::default(),
            plant: PlantCfg::default(),
            data: DataCfg::default(),
        }
    }
}

/// Identified-model figures.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelsCfg {
    /// Final time of the impulse responses of fig. 5.2, seconds.
    pub impulse_t_final: f64,
    /// Samples of each impulse response.
    pub impulse_points: usize,
}

impl Default for ModelsCfg {
    fn default() -> Self {
        ModelsCfg {
            impulse_t_final: 1500.0,
            impulse_points: 3001,
        }
    }
}

/// Stability figures of tf051.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilityCfg {
    /// Most frequency points of the (adaptive) Nyquist grid.
    pub nyquist_points: usize,
}

impl Default for StabilityCfg {
    fn default() -> Self {
        StabilityCfg { nyquist_points: 4000 }
    }
}

/// Actuator figures.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorCfg {
    /// Step voltage of fig. 3.7, volts (within the ±10 V supply).
    pub step_voltage: f64,
    /// Final time of fig. 3.7, seconds.
    pub t_final: f64,
}

impl Default for ActuatorCfg {
    fn default() -> Self {
        ActuatorCfg {
            step_voltage: 1.0,
            t_final: 2.0,
        }
    }
}

/// An out-of-range scenario value: an input error naming the key.
pub fn range_err(key: &str, msg: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(InputError(format!("config key `{key}`: {msg}")))
}

/// A positive finite value, or an error naming the key.
pub fn check_pos(key: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(range_err(key, format!("must be positive and finite, got {v}")));
    }
    Ok(())
}

/// A count within `lo..=hi`, or an error naming the key.
pub fn check_count(key: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
    if !(lo..=hi).contains(&v) {
        return Err(range_err(key, format!("must be within {lo}..={hi}, got {v}")));
    }
    Ok(())
}

impl Config {
    /// Checks every value's range; the error names the key.
    pub fn validate(&self) -> Result<()> {
        check_pos("models.impulse_t_final", self.models.impulse_t_final)?;
        check_count("models.impulse_points", self.models.impulse_points, 10, 1_000_000)?;
        check_count("stability.nyquist_points", self.stability.nyquist_points, 10, 1_000_000)?;
        check_pos("actuator.t_final", self.actuator.t_final)?;
        let v = self.actuator.step_voltage;
        if !(v.is_finite() && v.abs() <= 10.0 && v != 0.0) {
            return Err(range_err(
                "actuator.step_voltage",
                format!("must be nonzero within ±10 V, got {v}"),
            ));
        }
        self.identification.validate()?;
        self.line_pid.validate()?;
        self.rl.validate()?;
        self.plant.params()?;
        if self.data.file00.is_some() && self.data.file.is_none() {
            return Err(range_err(
                "data.file00",
                "needs data.file (the zone (-1.25,0) data) as well",
            ));
        }
        Ok(())
    }

    /// The `--quick` scenario: shorter sweeps and training, same defaults otherwise.
    pub fn quicken(&mut self) {
        self.models.impulse_points = self.models.impulse_points.min(1501);
        self.stability.nyquist_points = self.stability.nyquist_points.min(2000);
        self.rl.episodes = self.rl.episodes.min(QUICK_EPISODES);
        self.rl.references = self.rl.references.min(QUICK_REFERENCES);
    }
}

/// Scenario of the PID on the nonlinear line (`[line_pid]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinePidCfg {
    /// Trim mean roll pressure (MPa).
    pub pressure: f64,
    /// Reference step in percent of the trim pressure.
    pub step_percent: f64,
    /// Controller sample time (s).
    pub ts: f64,
    /// Simulated time (s).
    pub t_final: f64,
}

impl Default for LinePidCfg {
    fn default() -> Self {
        LinePidCfg {
            pressure: 50.0,
            step_percent: 10.0,
            ts: 1e-3,
            t_final: 3.0,
        }
    }
}

/// Scenario of the RL sections (`[rl]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RlCfg {
    /// Training episodes on tf21_sys (default: `cefas train`'s, 40; the quick run caps it at 3).
    pub episodes: usize,
    /// Seed of the training run (default: `cefas train`'s, 1).
    pub seed: u64,
    /// Random references of the evaluation and the comparison (seed 2024, as `cefas evaluate`).
    pub references: usize,
}

impl Default for RlCfg {
    fn default() -> Self {
        RlCfg {
            episodes: plant_defaults("tf21_sys").train.max_episodes,
            seed: TrainConfig::default().seed,
            references: 20,
        }
    }
}

impl RlCfg {
    /// Range checks; errors name the key.
    pub fn validate(&self) -> Result<()> {
        check_count("rl.episodes", self.episodes, 1, 5000)?;
        check_count("rl.references", self.references, 1, 1000)?;
        Ok(())
    }
}

impl LinePidCfg {
    /// Range checks; errors name the key.
    pub fn validate(&self) -> Result<()> {
        check_pos("line_pid.pressure", self.pressure)?;
        // the trim pressure must be one the line can hold (its operating envelope)
        let line = Line::new(&PlantParams::default()).map_err(|e| anyhow::anyhow!("line: {e}"))?;
        if let Err(e) = trim(&line, self.pressure) {
            return Err(range_err("line_pid.pressure", e));
        }
        check_pos("line_pid.ts", self.ts)?;
        check_pos("line_pid.t_final", self.t_final)?;
        if self.ts > self.t_final / 10.0 {
            return Err(range_err(
                "line_pid.ts",
                format!("must be at most t_final/10 = {}, got {}", self.t_final / 10.0, self.ts),
            ));
        }
        let s = self.step_percent;
        if !(s.is_finite() && s != 0.0 && s.abs() <= 50.0) {
            return Err(range_err(
                "line_pid.step_percent",
                format!("must be nonzero within ±50, got {s}"),
            ));
        }
        Ok(())
    }
}

/// Identification scenario (`[identification]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentCfg {
    /// Fraction of the rolls' largest draft reached at full stroke (0 < f <= 1).
    pub draft_fraction: f64,
    /// Samples of the estimation part (the rest validates); script B.4 uses 801 of 1001.
    pub estimation_samples: usize,
    /// Levenberg-Marquardt iterations of each `tfest` (the quick run uses fewer).
    pub max_iterations: usize,
    /// Enforce stable models during estimation (script B.5: `EnforceStability = true`).
    pub enforce_stability: bool,
}

impl Default for IdentCfg {
    fn default() -> Self {
        IdentCfg {
            draft_fraction: 0.5,
            estimation_samples: 801,
            max_iterations: 50,
            enforce_stability: true,
        }
    }
}

impl IdentCfg {
    /// Range checks; errors name the key.
    pub fn validate(&self) -> Result<()> {
        let f = self.draft_fraction;
        if !(f.is_finite() && f > 0.0 && f <= 1.0) {
            return Err(range_err(
                "identification.draft_fraction",
                format!("must be within (0, 1], got {f}"),
            ));
        }
        check_count("identification.estimation_samples", self.estimation_samples, 100, 900)?;
        check_count("identification.max_iterations", self.max_iterations, 1, 1000)?;
        Ok(())
    }
}

/// Episodes of the RL training in `--quick`.
pub const QUICK_EPISODES: usize = 3;
/// Evaluation references in `--quick`.
pub const QUICK_REFERENCES: usize = 5;
