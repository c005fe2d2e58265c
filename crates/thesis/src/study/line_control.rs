//! Pressure and temperature together on the dynamic line (issue 15): a decentralized PID with a static
//! decoupler, the MIMO LQG/LQI and the constrained MPC, each designed on the line's linearization at its
//! nominal operating point, and a trained RL agent, run in closed loop on the nonlinear dynamic line
//! (`cefas_plant::DynamicLine`) through the one loop [`cefas_control::simulate`], on five scenarios
//! ([`LineScenario`]).
//!
//! **Loop.** The controllers drive the actuator voltage `V_a` and the heating `P_h` (power, or current when the
//! line's `[electrical] input = "current"`) and measure the mean roll pressure (in MPa inside the loop,
//! `SimOptions::output_gain` 1e-6; reported in Pa) and the gap temperature (K); the roll-speed reference is not
//! a control input: it is held at its nominal value or follows the speed ramp
//! ([`cefas_control::schedule::ScheduledPlant`]), and disturbance steps are events of the same wrapper
//! (`DynamicLine::set_disturbances` at the step time). The design model is the 2x2 block (inputs `V_a`,
//! `P_h`; outputs pressure, gap temperature) of `cefas_plant::dynamic::linearize_dynamic` at the nominal
//! point, in deviations from it; the PID and the MPC run about the operating point through
//! [`cefas_control::schedule::DeviationController`], the LQI carries it itself.
//!
//! **Controllers** (weights and limits in [`LineControlConfig`], TOML-overridable):
//! - `pid`: [`cefas_control::decouple::DecentralizedPid`], pressure paired with the voltage and temperature with
//!   the heating (the RGA pairing), PI loops with back-calculation anti-windup behind the normalized static
//!   decoupler `W = G(0)^{-1} diag(G(0))`;
//! - `lqg`: [`cefas_control::lqg::MimoLqiController`] (LQI with one integrator per output, steady-state Kalman
//!   filter, conditional integration);
//! - `mpc`: [`cefas_control::Mpc`], hard limits on both inputs and their rates, a soft upper limit on the gap
//!   temperature, input-disturbance model for offset-free tracking;
//! - `rl`: a trained DDPG actor on the voltage ([`cefas_rl::PolicyRuntime`]: the thesis environment's
//!   observation of the pressure error, its integral and the pressure in MPa, and its action scaling), acting
//!   every agent sample (0.1 s by [`PRESSURE_PLANT`]'s preset, a whole number of `ts_s`) and holding its voltage
//!   between, beside the `pid` controller's temperature PI loop on the heating ([`temperature_loop`], the one
//!   design of both, without the decoupler). It is not designed on the linearization: it is trained on
//!   [`PRESSURE_PLANT`] ([`PressureLoopLine`]: the line with that temperature loop closed and the roll speed
//!   nominal, voltage in, pressure out; `cefas train --plant dynamic_line_pressure`), and `[rl]`
//!   ([`LineRlSettings`]) says where its policy comes from: `policy` (what `cefas train` wrote,
//!   [`load_line_agent`]) or `episodes` trained in place with `seed` ([`train_line_agent`]; neither:
//!   [`LINE_RL_DEFAULT_EPISODES`]); the run's `rl` ([`LineRlSummary`]) names it. [`run_line_control_with`] runs
//!   one agent on several scenarios.
//!
//! Every controller sees the same actuator saturation in the loop (`SimOptions::u_min/u_max`).
//!
//! **Figures per output** ([`LineOutputFigures`]), with `t_e` the scenario's step time (step of a reference,
//! of a disturbance, or start of the speed ramp):
//! - `settling_time_s`: the one `stepinfo` ([`cefas_lti::response::stepinfo::stepinfo_data`], 2 % band) of
//!   the samples from `t_e` on, time measured from `t_e`; for the output whose reference steps, from its value at
//!   `t_e` towards the new reference (band 2 % of the step); for an output whose reference is constant, the
//!   band is 2 % of that output's nominal step ([`ScenarioSettings::pressure_step_fraction`] of the nominal
//!   pressure, [`ScenarioSettings::temperature_step_k`]), i.e. the time after which the output stays within
//!   that band of its reference; `None` if the run ends outside the band;
//! - `overshoot_pct`: `stepinfo`'s overshoot of the stepped output (`None` for an output whose reference does
//!   not step);
//! - `iae`: [`cefas_control::metrics::iae`] of `r - y` over the whole run (Pa·s, K·s);
//! - `max_deviation`: `max |r - y|` over `t >= t_e` (for the output whose reference does not step: the
//!   interaction or the disturbance's peak);
//! - `final_error_pct`: `100 |r - y| / |r|` at the last sample.
//!
//! At the top: `constraint_violations`, the samples at which an applied input lies outside its hard limits or
//! moved by more than its rate limit since the previous sample (relative tolerance 1e-9), with the soft
//! temperature limit's exceedances counted apart ([`ConstraintCounts`]); `max_solve_time_s` and
//! `mean_solve_time_s` of the MPC's QP (`MpcSolveInfo::solve_time_s`, wall time of the data update and the
//! Clarabel solve; `None` for the others).

use std::time::Instant;

use anyhow::{Context, Result};
use cefas_control::decouple::{static_decoupler, DecentralizedPid, Decoupler, StaticDecoupler};
use cefas_control::lqg::{dc_gain, MimoLqiController, MimoLqiWeights};
use cefas_control::metrics::iae;
use cefas_control::mpc::{Mpc, MpcDisturbanceModel, MpcParams, MpcSolveInfo, MpcStatus};
use cefas_control::schedule::{DeviationController, PlantEvent, ScheduledPlant};
use cefas_control::{
    simulate, AntiWindup, Controller, DiscretePid, DiscretePidParams, PidGains, Reference, SimOptions, SimResult,
};
use cefas_lti::response::stepinfo::{stepinfo_data, StepInfoOptions};
use cefas_lti::{LtiError, Mat, Plant, Ss};
use cefas_plant::dynamic::params::DynamicLineParams;
use cefas_plant::dynamic::{linearize_dynamic, out, DynamicDisturbances, SteadyTarget};
use cefas_plant::DynamicLine;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::InputError;

fn input_error(msg: String) -> anyhow::Error {
    anyhow::Error::new(InputError(msg))
}

/// The controllers compared (`--controller`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LineController {
    /// Decentralized PI with a static decoupler.
    Pid,
    /// MIMO LQG with integral action (LQI + Kalman).
    Lqg,
    /// Constrained offset-free MPC.
    Mpc,
    /// A trained DDPG policy on the pressure (voltage) with the PID's temperature PI loop on the heating.
    Rl,
}

impl LineController {
    /// All, in the report's order.
    pub const ALL: [LineController; 4] = [
        LineController::Pid,
        LineController::Lqg,
        LineController::Mpc,
        LineController::Rl,
    ];

    /// The three designed on the line's linearization (every one but the trained agent).
    pub const DESIGNED: [LineController; 3] = [LineController::Pid, LineController::Lqg, LineController::Mpc];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            LineController::Pid => "pid",
            LineController::Lqg => "lqg",
            LineController::Mpc => "mpc",
            LineController::Rl => "rl",
        }
    }

    /// Parses `pid`, `lqg`, `mpc` or `rl` (an [`InputError`] otherwise).
    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| input_error(format!("--controller {s}: expected pid, lqg, mpc or rl")))
    }
}

/// The scenarios (`--scenario`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LineScenario {
    /// The pressure reference steps up by [`ScenarioSettings::pressure_step_fraction`], temperature held.
    PressureStep,
    /// The temperature reference steps up by [`ScenarioSettings::temperature_step_k`], pressure held.
    TemperatureStep,
    /// The entry thickness steps by [`ScenarioSettings::thickness_step_fraction`].
    ThicknessStep,
    /// The roll friction coefficient steps by [`ScenarioSettings::friction_step_fraction`].
    FrictionStep,
    /// The roll-speed reference ramps to [`ScenarioSettings::speed_ramp_factor`] times its nominal value.
    SpeedRamp,
}

impl LineScenario {
    /// All, in the report's order.
    pub const ALL: [LineScenario; 5] = [
        LineScenario::PressureStep,
        LineScenario::TemperatureStep,
        LineScenario::ThicknessStep,
        LineScenario::FrictionStep,
        LineScenario::SpeedRamp,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            LineScenario::PressureStep => "pressure-step",
            LineScenario::TemperatureStep => "temperature-step",
            LineScenario::ThicknessStep => "thickness-step",
            LineScenario::FrictionStep => "friction-step",
            LineScenario::SpeedRamp => "speed-ramp",
        }
    }

    /// Parses a scenario name (an [`InputError`] listing the names otherwise).
    pub fn parse(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|c| c.name()).collect();
            input_error(format!("--scenario {s}: expected one of {}", names.join(", ")))
        })
    }
}

/// Sizes and times of the scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScenarioSettings {
    /// Time of the step (reference or disturbance) or start of the ramp (s). Default 1 s.
    pub step_time_s: f64,
    /// Pressure step as a fraction of the nominal mean pressure. Default 0.1.
    pub pressure_step_fraction: f64,
    /// Temperature step (K). Default 50 K.
    pub temperature_step_k: f64,
    /// Entry-thickness step as a fraction of the nominal thickness. Default 0.05.
    pub thickness_step_fraction: f64,
    /// Friction step as a fraction of the nominal coefficient. Default 0.2.
    pub friction_step_fraction: f64,
    /// The speed ramp ends at this multiple of the nominal roll speed. Default 1.5.
    pub speed_ramp_factor: f64,
    /// Duration of the speed ramp (s). Default 20 s.
    pub speed_ramp_s: f64,
    /// Duration of the pressure-step run (s). Default 6 s.
    pub pressure_step_duration_s: f64,
    /// Duration of the temperature-step run (s). Default 300 s.
    pub temperature_step_duration_s: f64,
    /// Duration of the thickness-step run (s): the thicker strip reaches the gap after the heated-line
    /// transit. Default 400 s.
    pub thickness_step_duration_s: f64,
    /// Duration of the friction-step run (s). Default 200 s.
    pub friction_step_duration_s: f64,
    /// Duration of the speed-ramp run (s). Default 300 s.
    pub speed_ramp_duration_s: f64,
}

impl Default for ScenarioSettings {
    fn default() -> Self {
        ScenarioSettings {
            step_time_s: 1.0,
            pressure_step_fraction: 0.1,
            temperature_step_k: 50.0,
            thickness_step_fraction: 0.05,
            friction_step_fraction: 0.2,
            speed_ramp_factor: 1.5,
            speed_ramp_s: 20.0,
            pressure_step_duration_s: 6.0,
            temperature_step_duration_s: 300.0,
            thickness_step_duration_s: 400.0,
            friction_step_duration_s: 200.0,
            speed_ramp_duration_s: 300.0,
        }
    }
}

/// Hard input limits and the soft output limit, absolute values (`None`: from the line, see each field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LineLimits {
    /// Actuator voltage range (V). Default `None`: `±actuator.voltage_limit_v` of the line.
    pub voltage_v: Option<[f64; 2]>,
    /// Heating range (W, or A for a current input). Default `None`: `[0, heating_max_factor × nominal]`.
    pub heating: Option<[f64; 2]>,
    /// Upper heating limit as a multiple of the nominal heating when `heating` is not given. Default 2.
    pub heating_max_factor: f64,
    /// Largest voltage change per second (V/s). Default 100 V/s (2 V per 20 ms sample).
    pub voltage_rate_v_per_s: f64,
    /// Largest heating change per second as a multiple of the nominal heating. Default 2 /s.
    pub heating_rate_per_s: f64,
    /// Soft upper limit of the gap temperature above its nominal value (K). Default 60 K.
    pub t_gap_max_above_nominal_k: f64,
}

impl Default for LineLimits {
    fn default() -> Self {
        LineLimits {
            voltage_v: None,
            heating: None,
            heating_max_factor: 2.0,
            voltage_rate_v_per_s: 100.0,
            heating_rate_per_s: 2.0,
            t_gap_max_above_nominal_k: 60.0,
        }
    }
}

/// The decentralized PI loops (pressure in MPa, temperature in K).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinePidSettings {
    /// Proportional gain of the pressure loop (V/MPa). Default 1.37.
    pub pressure_kp: f64,
    /// Integral time of the pressure loop (s). Default 2.9 s.
    pub pressure_ti_s: f64,
    /// Proportional gain of the temperature loop (W/K). Default 740.
    pub temperature_kp: f64,
    /// Integral time of the temperature loop (s). Default 12 s.
    pub temperature_ti_s: f64,
    /// Whether the normalized static decoupler is used. Default true.
    pub decoupler: bool,
}

impl Default for LinePidSettings {
    fn default() -> Self {
        // shaped on the diagonal channels' frequency responses (crossovers near 1 and 0.1 rad/s; see
        // crates/control/tests/suite/mimo_line.rs)
        LinePidSettings {
            pressure_kp: 1.37,
            pressure_ti_s: 2.9,
            temperature_kp: 740.0,
            temperature_ti_s: 12.0,
            decoupler: true,
        }
    }
}

/// The MIMO LQI weights, as multiples of the normalizations `Δp` (the pressure step, MPa) and `ΔT` (5 K): output
/// weights `q_y = [a/Δp², b/ΔT²]` and so on ([`MimoLqiWeights`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LineLqgSettings {
    /// Output weights (times `1/Δp²`, `1/ΔT²`). Default `[1, 1]`.
    pub q_y: [f64; 2],
    /// Integral weights (times `1/Δp²`, `1/ΔT²`). Default `[100, 1]`.
    pub q_i: [f64; 2],
    /// Weight on every state. Default 1e-9.
    pub q_x: f64,
    /// Input weights (V², W²). Default `[1, 1e-8]`.
    pub r: [f64; 2],
    /// Process-noise variances entering with the inputs. Default `[1, 1e6]`.
    pub qn: [f64; 2],
    /// Measurement-noise variances (times `Δp²` for the pressure; K²). Default `[1e-6, 1e-2]`.
    pub rn: [f64; 2],
}

impl Default for LineLqgSettings {
    fn default() -> Self {
        LineLqgSettings {
            q_y: [1.0, 1.0],
            q_i: [100.0, 1.0],
            q_x: 1e-9,
            r: [1.0, 1e-8],
            qn: [1.0, 1e6],
            rn: [1e-6, 1e-2],
        }
    }
}

/// The MPC's horizons and weights (pressure in MPa, temperature in K, inputs in V and W).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LineMpcSettings {
    /// Prediction horizon (samples). Default 30.
    pub prediction_horizon: usize,
    /// Control horizon (samples). Default 4.
    pub control_horizon: usize,
    /// Output weights, times `1/Δp²` and `1/ΔT²` (`ΔT` = 5 K). Default `[10, 4]`.
    pub output_weight: [f64; 2],
    /// Input-rate weights (per V², per W² per sample). Default `[1e-3, 1e-9]`.
    pub input_rate_weight: [f64; 2],
    /// Input weights on `u - u_s` (per V², per W²). Default `[0, 0]`.
    pub input_weight: [f64; 2],
    /// Disturbance model (`input`, `output`). Default `input`.
    pub disturbance_model: MpcDisturbanceModel,
    /// Kalman filter: variance of each integrated disturbance. Default 1.
    pub estimator_disturbance_variance: f64,
    /// Kalman filter: measurement-noise variance. Default 1e-4.
    pub estimator_measurement_variance: f64,
    /// QP tolerance. Default 1e-7.
    pub tolerance: f64,
    /// Order of the prediction model (balanced truncation; `None`: every state of the balanced realization).
    /// Default 12 (the 13th Hankel singular value is 2e-5 of the first).
    pub model_order: Option<usize>,
}

impl Default for LineMpcSettings {
    fn default() -> Self {
        LineMpcSettings {
            prediction_horizon: 30,
            control_horizon: 4,
            output_weight: [10.0, 4.0],
            input_rate_weight: [1e-3, 1e-9],
            input_weight: [0.0, 0.0],
            disturbance_model: MpcDisturbanceModel::Input,
            estimator_disturbance_variance: 1.0,
            estimator_measurement_variance: 1e-4,
            tolerance: 1e-7,
            model_order: Some(12),
        }
    }
}

/// Where the `rl` controller's policy comes from: a run of `cefas train` (`policy`) or training in place
/// (`episodes`, `seed`) on [`PRESSURE_PLANT`]; neither given: [`LINE_RL_DEFAULT_EPISODES`] episodes in place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LineRlSettings {
    /// What `cefas train` wrote: its output directory (`config.json`, `policy.json`), or a `policy.json` or
    /// `checkpoint.bin` in it (the `config.json` beside it gives the environment's scaling); a relative path is
    /// taken from the working directory. Default `None`.
    pub policy: Option<std::path::PathBuf>,
    /// Episodes trained in place (with [`PRESSURE_PLANT`]'s defaults of `cefas train`) when no `policy` is
    /// given. Default `None`: [`LINE_RL_DEFAULT_EPISODES`].
    pub episodes: Option<usize>,
    /// Seed of the training in place. Default 1.
    pub seed: u64,
}

impl Default for LineRlSettings {
    fn default() -> Self {
        LineRlSettings {
            policy: None,
            episodes: None,
            seed: 1,
        }
    }
}

/// Episodes the `rl` controller trains in place when `[rl]` names no policy (small: `cefas control line
/// --controller rl` trains in seconds; `cefas train --plant dynamic_line_pressure` trains the full budget).
pub const LINE_RL_DEFAULT_EPISODES: usize = 20;

/// The study's settings of the line-control comparison; every field has a default and `--config FILE`
/// (TOML: `ts_s`, `[scenario]`, `[limits]`, `[pid]`, `[lqg]`, `[mpc]`, `[rl]`) overrides them (unknown keys
/// refused).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LineControlConfig {
    /// Controller sample time (s). Default 0.02 s.
    pub ts_s: f64,
    /// Scenario sizes and durations.
    pub scenario: ScenarioSettings,
    /// Limits.
    pub limits: LineLimits,
    /// Decentralized PID.
    pub pid: LinePidSettings,
    /// MIMO LQG.
    pub lqg: LineLqgSettings,
    /// MPC.
    pub mpc: LineMpcSettings,
    /// The RL agent's policy.
    pub rl: LineRlSettings,
}

impl Default for LineControlConfig {
    fn default() -> Self {
        LineControlConfig {
            ts_s: 0.02,
            scenario: ScenarioSettings::default(),
            limits: LineLimits::default(),
            pid: LinePidSettings::default(),
            lqg: LineLqgSettings::default(),
            mpc: LineMpcSettings::default(),
            rl: LineRlSettings::default(),
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(input_error(format!("{field} = {v}: must be positive and finite")))
    }
}

impl LineControlConfig {
    /// Reads a TOML file over the defaults (unknown keys and wrong types refused, naming the key) and
    /// validates it.
    pub fn from_toml(text: &str, source: &str) -> Result<Self> {
        let c: LineControlConfig = toml::from_str(text).map_err(|e| input_error(format!("config {source}: {e}")))?;
        c.validate()?;
        Ok(c)
    }

    /// The defaults, or a TOML file over them ([`LineControlConfig::from_toml`]).
    pub fn load(path: Option<&std::path::Path>) -> Result<Self> {
        match path {
            None => Ok(Self::default()),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| input_error(format!("cannot read config {}: {e}", p.display())))?;
                Self::from_toml(&text, &p.display().to_string())
            }
        }
    }

    /// Checks every value ([`InputError`] naming the field).
    pub fn validate(&self) -> Result<()> {
        let s = &self.scenario;
        let l = &self.limits;
        positive("ts_s", self.ts_s)?;
        for (f, v) in [
            ("scenario.pressure_step_fraction", s.pressure_step_fraction),
            ("scenario.temperature_step_k", s.temperature_step_k),
            ("scenario.speed_ramp_s", s.speed_ramp_s),
            ("scenario.pressure_step_duration_s", s.pressure_step_duration_s),
            ("scenario.temperature_step_duration_s", s.temperature_step_duration_s),
            ("scenario.thickness_step_duration_s", s.thickness_step_duration_s),
            ("scenario.friction_step_duration_s", s.friction_step_duration_s),
            ("scenario.speed_ramp_duration_s", s.speed_ramp_duration_s),
            ("limits.heating_max_factor", l.heating_max_factor),
            ("limits.voltage_rate_v_per_s", l.voltage_rate_v_per_s),
            ("limits.heating_rate_per_s", l.heating_rate_per_s),
            ("limits.t_gap_max_above_nominal_k", l.t_gap_max_above_nominal_k),
            ("pid.pressure_ti_s", self.pid.pressure_ti_s),
            ("pid.temperature_ti_s", self.pid.temperature_ti_s),
            (
                "mpc.estimator_disturbance_variance",
                self.mpc.estimator_disturbance_variance,
            ),
            (
                "mpc.estimator_measurement_variance",
                self.mpc.estimator_measurement_variance,
            ),
            ("mpc.tolerance", self.mpc.tolerance),
        ] {
            positive(f, v)?;
        }
        if !(s.step_time_s.is_finite() && s.step_time_s >= 0.0) {
            return Err(input_error(format!(
                "scenario.step_time_s = {}: must be finite and >= 0",
                s.step_time_s
            )));
        }
        for (f, v) in [
            ("scenario.thickness_step_fraction", s.thickness_step_fraction),
            ("scenario.friction_step_fraction", s.friction_step_fraction),
        ] {
            if !(v.is_finite() && v > -1.0) {
                return Err(input_error(format!("{f} = {v}: must be finite and > -1")));
            }
        }
        if !(s.speed_ramp_factor.is_finite() && s.speed_ramp_factor > 0.0) {
            return Err(input_error(format!(
                "scenario.speed_ramp_factor = {}: must be positive",
                s.speed_ramp_factor
            )));
        }
        for (f, r) in [("limits.voltage_v", l.voltage_v), ("limits.heating", l.heating)] {
            if let Some([lo, hi]) = r {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(input_error(format!("{f} = [{lo}, {hi}]: needs finite lo < hi")));
                }
            }
        }
        for (f, v) in [
            ("pid.pressure_kp", self.pid.pressure_kp),
            ("pid.temperature_kp", self.pid.temperature_kp),
        ] {
            if !v.is_finite() {
                return Err(input_error(format!("{f} = {v}: must be finite")));
            }
        }
        let q = &self.lqg;
        for (f, v) in [
            ("lqg.q_y", q.q_y.as_slice()),
            ("lqg.q_i", &q.q_i),
            ("lqg.r", &q.r),
            ("lqg.qn", &q.qn),
            ("lqg.rn", &q.rn),
            ("mpc.output_weight", &self.mpc.output_weight),
            ("mpc.input_rate_weight", &self.mpc.input_rate_weight),
            ("mpc.input_weight", &self.mpc.input_weight),
        ] {
            for (i, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x >= 0.0) {
                    return Err(input_error(format!("{f}[{i}] = {x}: must be finite and >= 0")));
                }
            }
        }
        if !(q.q_x.is_finite() && q.q_x >= 0.0) {
            return Err(input_error(format!("lqg.q_x = {}: must be finite and >= 0", q.q_x)));
        }
        let m = &self.mpc;
        if m.prediction_horizon == 0 || m.prediction_horizon > 500 {
            return Err(input_error(format!(
                "mpc.prediction_horizon = {}: must be in 1..=500",
                m.prediction_horizon
            )));
        }
        if m.control_horizon == 0 || m.control_horizon > m.prediction_horizon {
            return Err(input_error(format!(
                "mpc.control_horizon = {}: must be in 1..=prediction_horizon",
                m.control_horizon
            )));
        }
        let rl = &self.rl;
        if rl.policy.is_some() && rl.episodes.is_some() {
            return Err(input_error(
                "rl.policy and rl.episodes: give one (a trained policy, or episodes to train in place)".into(),
            ));
        }
        if let Some(n) = rl.episodes {
            if n == 0 || n > cefas_rl::limits::MAX_EPISODES {
                return Err(input_error(format!(
                    "rl.episodes = {n}: must be in 1..={}",
                    cefas_rl::limits::MAX_EPISODES
                )));
            }
        }
        let longest = [
            s.pressure_step_duration_s,
            s.temperature_step_duration_s,
            s.thickness_step_duration_s,
            s.friction_step_duration_s,
            s.speed_ramp_duration_s,
        ]
        .into_iter()
        .fold(0.0, f64::max);
        if longest / self.ts_s > 1e6 {
            return Err(input_error(format!(
                "ts_s = {}: a {longest} s run would take more than 1e6 samples",
                self.ts_s
            )));
        }
        Ok(())
    }

    /// The run's duration for a scenario (s).
    pub fn duration(&self, s: LineScenario) -> f64 {
        let c = &self.scenario;
        match s {
            LineScenario::PressureStep => c.pressure_step_duration_s,
            LineScenario::TemperatureStep => c.temperature_step_duration_s,
            LineScenario::ThicknessStep => c.thickness_step_duration_s,
            LineScenario::FrictionStep => c.friction_step_duration_s,
            LineScenario::SpeedRamp => c.speed_ramp_duration_s,
        }
    }
}

/// The line's design model at the nominal point and what the controllers need around it.
#[derive(Debug, Clone)]
pub struct LineDesignModel {
    /// The 2x2 linearization (inputs `V_a`, heating; outputs pressure in MPa, gap temperature in K),
    /// continuous, in deviations.
    pub ss: Ss,
    /// Nominal inputs of the line `[V_a, speed reference, heating]`.
    pub u_nominal: [f64; 3],
    /// Nominal outputs `[pressure (MPa), gap temperature (K)]`.
    pub y_nominal: [f64; 2],
    /// Steady-state gain `G(0)` of the 2x2 model.
    pub dc_gain: Mat,
    /// Input names and units `[voltage, speed, heating]`.
    pub input_names: [(&'static str, &'static str); 3],
}

/// Linearizes the line at its nominal point (`linearize_dynamic`) and keeps the 2x2 block.
pub fn design_model(line: &DynamicLine) -> Result<LineDesignModel> {
    let nom = line
        .nominal_steady_state()
        .context("the dynamic line's nominal operating point could not be solved")?
        .clone();
    let lin = linearize_dynamic(line, SteadyTarget::Voltage(nom.inputs[0]), nom.inputs[1], nom.inputs[2])
        .context("linearizing the line at its nominal point")?;
    let pos = |name: &str| {
        lin.outputs
            .iter()
            .position(|o| o.0 == name)
            .with_context(|| format!("the linearization has no output {name}"))
    };
    let (ip, it) = (pos("mean_pressure")?, pos("gap_temperature")?);
    let ss = &lin.ss;
    let n = ss.n_states();
    let (ins, outs, gain) = ([0usize, 2], [ip, it], [1e-6, 1.0]);
    let b = Mat::from_fn(n, 2, |i, j| ss.b()[(i, ins[j])]);
    let c = Mat::from_fn(2, n, |i, j| gain[i] * ss.c()[(outs[i], j)]);
    let d = Mat::from_fn(2, 2, |i, j| gain[i] * ss.d()[(outs[i], ins[j])]);
    let sys = Ss::new(ss.a().clone(), b, c, d)?;
    let g0 = dc_gain(&sys).context("steady-state gain of the 2x2 linearization")?;
    // The operating point is what the line itself outputs at its nominal steady state (where every run
    // starts); the linearization's own trim (a coarser heated line) is only used for the Jacobian.
    let mut y = vec![0.0; cefas_plant::dynamic::OUTPUTS.len()];
    line.outputs(&mut y);
    Ok(LineDesignModel {
        ss: sys,
        u_nominal: nom.inputs,
        y_nominal: [y[out::PRESSURE] * 1e-6, y[out::T_GAP]],
        dc_gain: g0,
        input_names: line.input_names(),
    })
}

/// Hard limits of the controlled inputs `[V_a, heating]`, absolute, and rates per second.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResolvedLimits {
    /// `[min, max]` of the voltage (V).
    pub voltage: [f64; 2],
    /// `[min, max]` of the heating (W or A).
    pub heating: [f64; 2],
    /// Largest change per second of each input.
    pub rate_per_s: [f64; 2],
    /// Soft upper limit of the gap temperature (K).
    pub t_gap_max_k: f64,
}

fn resolve_limits(cfg: &LineControlConfig, line: &DynamicLine, m: &LineDesignModel) -> Result<ResolvedLimits> {
    let l = &cfg.limits;
    let vl = line.params().actuator.voltage_limit_v;
    let h0 = m.u_nominal[2];
    let r = ResolvedLimits {
        voltage: l.voltage_v.unwrap_or([-vl, vl]),
        heating: l.heating.unwrap_or([0.0, l.heating_max_factor * h0]),
        rate_per_s: [l.voltage_rate_v_per_s, l.heating_rate_per_s * h0.abs()],
        t_gap_max_k: m.y_nominal[1] + l.t_gap_max_above_nominal_k,
    };
    for (f, [lo, hi], x) in [
        ("limits.voltage_v", r.voltage, m.u_nominal[0]),
        ("limits.heating", r.heating, h0),
    ] {
        if !(lo < x && x < hi) {
            return Err(input_error(format!(
                "{f} = [{lo}, {hi}]: the nominal input {x} must lie inside the limits"
            )));
        }
    }
    Ok(r)
}

/// One output's figures (module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LineOutputFigures {
    /// Settling time after the scenario's step (s); `None`: not settled at the end of the run.
    pub settling_time_s: Option<f64>,
    /// Overshoot (%) of the stepped output; `None` for an output whose reference does not step.
    pub overshoot_pct: Option<f64>,
    /// IAE over the run (Pa·s or K·s).
    pub iae: f64,
    /// Largest `|r - y|` after the step (Pa or K).
    pub max_deviation: f64,
    /// `100 |r - y| / |r|` at the end of the run.
    pub final_error_pct: f64,
}

/// The two outputs' figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LineOutputs {
    /// Mean roll pressure.
    pub pressure_pa: LineOutputFigures,
    /// Gap temperature.
    pub t_gap_k: LineOutputFigures,
}

/// Constraint counts over the run (samples).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub struct ConstraintCounts {
    /// Samples with an applied input outside its hard range.
    pub input_range: usize,
    /// Samples with an applied input change larger than its rate limit.
    pub input_rate: usize,
    /// Samples with the gap temperature above its soft limit (not counted in `constraint_violations`).
    pub t_gap_soft_limit: usize,
}

/// The MPC's solver record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct LineSolverSummary {
    /// Samples solved to full or reduced accuracy.
    pub solved: usize,
    /// Samples where the last input was held (iteration limit, numerical error).
    pub held: usize,
    /// Samples where a soft output limit was relaxed.
    pub output_limits_relaxed: usize,
    /// Mean and largest interior-point iterations.
    pub mean_iterations: f64,
    /// Largest iteration count.
    pub max_iterations: u32,
    /// 99th percentile of the QP time (s).
    pub p99_solve_time_s: f64,
}

/// A recorded signal with its limits (for figures).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineSignal {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Values per sample.
    pub values: Vec<f64>,
    /// The reference per sample (outputs only).
    pub reference: Option<Vec<f64>>,
    /// Lower limit, if any.
    pub min: Option<f64>,
    /// Upper limit, if any.
    pub max: Option<f64>,
}

/// Trajectories of a run (every input, every controlled output, references, limits).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineTrajectory {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Voltage, roll-speed reference, heating (applied).
    pub inputs: Vec<LineSignal>,
    /// Pressure (Pa) and gap temperature (K), with their references.
    pub outputs: Vec<LineSignal>,
    /// The MPC's QP time per sample (s; empty for the others).
    pub solve_time_s: Vec<f64>,
}

/// The result of one closed-loop run (`cefas control line --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineControlRun {
    /// Controller name.
    pub controller: String,
    /// Scenario name.
    pub scenario: String,
    /// Per-output figures.
    pub outputs: LineOutputs,
    /// Samples violating a hard limit (input range or rate).
    pub constraint_violations: usize,
    /// The counts behind it, and the soft limit's.
    pub constraints: ConstraintCounts,
    /// Largest QP time per sample (s; MPC only).
    pub max_solve_time_s: Option<f64>,
    /// Mean QP time per sample (s; MPC only).
    pub mean_solve_time_s: Option<f64>,
    /// The MPC's solver record.
    pub solver: Option<LineSolverSummary>,
    /// Fraction of samples at which the loop's actuator saturation clipped the command.
    pub saturation_fraction: f64,
    /// Whether the run stopped early (a non-finite output).
    pub terminated: bool,
    /// Step time of the scenario (s).
    pub step_time_s: f64,
    /// Controller sample time (s).
    pub ts_s: f64,
    /// The limits used.
    pub limits: ResolvedLimits,
    /// Wall time of the run (s).
    pub wall_time_s: f64,
    /// The `rl` controller's policy: where it came from (`None` for the others).
    pub rl: Option<LineRlSummary>,
    /// Trajectories.
    pub trajectory: LineTrajectory,
}

/// Wraps the MPC to keep its solve record per sample.
struct MpcLogged {
    ctrl: DeviationController<Mpc>,
    log: Vec<MpcSolveInfo>,
}

impl Controller for MpcLogged {
    fn n_measurements(&self) -> usize {
        self.ctrl.n_measurements()
    }
    fn n_controls(&self) -> usize {
        self.ctrl.n_controls()
    }
    fn sample_time(&self) -> f64 {
        self.ctrl.sample_time()
    }
    fn reset(&mut self) {
        self.ctrl.reset();
        self.log.clear();
    }
    fn update(&mut self, t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        self.ctrl.update(t, r, y, u);
        self.log.push(*self.ctrl.inner().last_solve());
    }
    fn applied(&mut self, u: &[f64]) {
        self.ctrl.applied(u);
    }
    fn name(&self) -> String {
        self.ctrl.name()
    }
}

/// The decentralized PID's two PI loops `[pressure, temperature]` (back-calculation anti-windup, sample time
/// `ts_s`), the one design of both the `pid` controller and the `rl` controller's temperature loop.
fn pid_loops(cfg: &LineControlConfig) -> Result<Vec<DiscretePidParams>> {
    let p = &cfg.pid;
    [(p.pressure_kp, p.pressure_ti_s), (p.temperature_kp, p.temperature_ti_s)]
        .into_iter()
        .map(|(kp, ti)| {
            Ok(DiscretePidParams::new(PidGains::new(kp, kp / ti, 0.0, 0.0)?, cfg.ts_s)
                .anti_windup(AntiWindup::BackCalculation { tt: None }))
        })
        .collect()
}

/// The decentralized PID's temperature PI loop alone (gap temperature in K to heating), about the nominal
/// point: the `rl` controller's temperature loop and the one closed inside [`PressureLoopLine`].
pub fn temperature_loop(cfg: &LineControlConfig, m: &LineDesignModel) -> Result<DeviationController<DiscretePid>> {
    let pi = DiscretePid::new(pid_loops(cfg)?.swap_remove(1))?;
    Ok(DeviationController::new(
        pi,
        vec![m.u_nominal[2]],
        vec![m.y_nominal[1]],
    )?)
}

fn pid_controller(cfg: &LineControlConfig, m: &LineDesignModel) -> Result<DeviationController<DecentralizedPid>> {
    let p = &cfg.pid;
    let loops = pid_loops(cfg)?;
    let dec = if p.decoupler {
        Decoupler::Static(static_decoupler(&m.dc_gain, StaticDecoupler::Normalized)?)
    } else {
        Decoupler::None
    };
    let pid = DecentralizedPid::new(loops, None, dec)?;
    Ok(DeviationController::new(
        pid,
        vec![m.u_nominal[0], m.u_nominal[2]],
        m.y_nominal.to_vec(),
    )?)
}

fn norms(cfg: &LineControlConfig, m: &LineDesignModel) -> (f64, f64) {
    (cfg.scenario.pressure_step_fraction * m.y_nominal[0], 5.0)
}

fn lqg_controller(cfg: &LineControlConfig, m: &LineDesignModel) -> Result<MimoLqiController> {
    let (dp, dt) = norms(cfg, m);
    let q = &cfg.lqg;
    let n = [1.0 / (dp * dp), 1.0 / (dt * dt)];
    let w = MimoLqiWeights {
        q_y: vec![q.q_y[0] * n[0], q.q_y[1] * n[1]],
        q_x: q.q_x,
        q_i: vec![q.q_i[0] * n[0], q.q_i[1] * n[1]],
        r: q.r.to_vec(),
        qn: q.qn.to_vec(),
        rn: vec![q.rn[0] * dp * dp, q.rn[1]],
    };
    Ok(MimoLqiController::design(
        &m.ss,
        cfg.ts_s,
        &w,
        &[m.u_nominal[0], m.u_nominal[2]],
        &m.y_nominal,
    )?)
}

/// The registry name of the plant the `rl` controller's policy is trained on ([`PressureLoopLine`]).
pub const PRESSURE_PLANT: &str = "dynamic_line_pressure";

/// The dynamic line as a plant with one input and one controlled output, for the thesis environment
/// (`cefas_rl::ThesisEnv` needs one input): the actuator voltage in; out the mean roll pressure (MPa), the gap
/// temperature (K) and the heating applied (W, or A). The roll-speed reference is held at its nominal value and
/// the gap temperature at its nominal value by the decentralized PID's temperature PI loop
/// ([`temperature_loop`], sampled every `ts_s` of the [`LineControlConfig`], heating limited to the
/// [`LineLimits`], back-calculation from the limited heating): what the `rl` controller's pressure policy sees
/// in the line loop. It starts (and resets to) the line's nominal steady state.
pub struct PressureLoopLine {
    line: DynamicLine,
    temp: DeviationController<DiscretePid>,
    ts: f64,
    speed: f64,
    t_ref: f64,
    heating_limits: [f64; 2],
    y_line: Vec<f64>,
    h0: f64,
    heating: f64,
}

impl std::fmt::Debug for PressureLoopLine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PressureLoopLine")
            .field("ts", &self.ts)
            .field("speed", &self.speed)
            .field("t_ref", &self.t_ref)
            .field("heating_limits", &self.heating_limits)
            .finish_non_exhaustive()
    }
}

/// [`PressureLoopLine`] on the line of `params`, with the temperature loop and limits of `cfg`.
pub fn pressure_loop_plant(params: DynamicLineParams, cfg: &LineControlConfig) -> Result<PressureLoopLine> {
    cfg.validate()?;
    let (line, _) = super::experiments::nominal_line(params)?;
    let m = design_model(&line).context("the design model")?;
    let lim = resolve_limits(cfg, &line, &m)?;
    let temp = temperature_loop(cfg, &m).context("the temperature PI loop")?;
    let mut p = PressureLoopLine {
        y_line: vec![0.0; line.n_outputs()],
        line,
        temp,
        ts: cfg.ts_s,
        speed: m.u_nominal[1],
        t_ref: m.y_nominal[1],
        heating_limits: lim.heating,
        h0: m.u_nominal[2],
        heating: m.u_nominal[2],
    };
    p.reset(None)?;
    Ok(p)
}

impl PressureLoopLine {
    fn refresh(&mut self) {
        self.line.outputs(&mut self.y_line);
    }
}

impl Plant for PressureLoopLine {
    fn n_inputs(&self) -> usize {
        1
    }
    fn n_outputs(&self) -> usize {
        3
    }
    fn n_states(&self) -> usize {
        self.line.n_states()
    }
    fn state(&self) -> &[f64] {
        self.line.state()
    }
    fn time(&self) -> f64 {
        self.line.time()
    }
    /// Resets the line (`x0` as [`DynamicLine`]'s) and the temperature loop.
    fn reset(&mut self, x0: Option<&[f64]>) -> cefas_lti::Result<()> {
        self.line.reset(x0)?;
        self.temp.reset();
        self.heating = self.h0;
        self.refresh();
        Ok(())
    }
    /// `dt` must be a whole number of the temperature loop's samples.
    fn step(&mut self, u: &[f64], dt: f64) -> cefas_lti::Result<()> {
        if u.len() != 1 {
            return Err(LtiError::dim("u", 1, u.len()));
        }
        let n = (dt / self.ts).round();
        if !(n >= 1.0 && (n * self.ts - dt).abs() <= 1e-9 * dt) {
            return Err(LtiError::invalid(
                "dt",
                format!(
                    "{dt} s: must be a whole number of the temperature loop's samples of {} s",
                    self.ts
                ),
            ));
        }
        for _ in 0..n as usize {
            let mut h = [0.0];
            let t = self.line.time();
            self.temp.update(t, &[self.t_ref], &[self.y_line[out::T_GAP]], &mut h);
            h[0] = h[0].clamp(self.heating_limits[0], self.heating_limits[1]);
            self.temp.applied(&h);
            self.heating = h[0];
            self.line.step(&[u[0], self.speed, h[0]], self.ts)?;
            self.refresh();
        }
        Ok(())
    }
    fn output(&self, y: &mut [f64]) {
        y[0] = self.y_line[out::PRESSURE] * 1e-6;
        y[1] = self.y_line[out::T_GAP];
        y[2] = self.heating;
    }
    fn output_names(&self) -> Vec<String> {
        vec!["mean_pressure_mpa".into(), "gap_temperature".into(), "heating".into()]
    }
}

/// Where a [`LineAgent`]'s policy came from (`rl` in the JSON of `cefas control line`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineRlSummary {
    /// The path it was loaded from (`[rl] policy`); `None` when trained in place.
    pub policy: Option<String>,
    /// Episodes trained in place; `None` when loaded.
    pub episodes: Option<usize>,
    /// Seed of the training in place (`None` when loaded).
    pub seed: Option<u64>,
    /// The plant it was trained on (the run's `config.json` when loaded).
    pub trained_on: String,
    /// Checksum of the actor's weights (hex, `cefas_rl::Policy::checksum`).
    pub policy_checksum: String,
    /// The agent's sample time (s); the policy acts every this many seconds, holding its voltage between.
    pub sample_time_s: f64,
}

/// A trained pressure policy with the environment (scaling, limits, sample time) it was trained in.
#[derive(Debug, Clone)]
pub struct LineAgent {
    /// The actor.
    pub policy: cefas_rl::Policy,
    /// Its environment's parameters (`cefas_rl::PolicyRuntime` builds the observation from them).
    pub env: cefas_rl::EnvParams,
    /// Where it came from.
    pub summary: LineRlSummary,
}

impl LineAgent {
    fn new(policy: cefas_rl::Policy, env: cefas_rl::EnvParams, summary: LineRlSummary) -> Self {
        let summary = LineRlSummary {
            policy_checksum: format!("{:016x}", policy.checksum()),
            sample_time_s: env.sample_time,
            ..summary
        };
        LineAgent { policy, env, summary }
    }
}

/// Trains a DDPG agent for `episodes` episodes with `seed` on [`PressureLoopLine`] (the line of `params`, the
/// temperature loop of `cfg`) with [`PRESSURE_PLANT`]'s defaults of `cefas train`, without the evaluation
/// callback; the agent is the last actor. `progress` hears each episode's number and reward.
pub fn train_line_agent(
    params: DynamicLineParams,
    cfg: &LineControlConfig,
    episodes: usize,
    seed: u64,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<LineAgent> {
    if episodes == 0 || episodes > cefas_rl::limits::MAX_EPISODES {
        return Err(input_error(format!(
            "rl.episodes = {episodes}: must be in 1..={}",
            cefas_rl::limits::MAX_EPISODES
        )));
    }
    let mut config = super::plants::plant_defaults(PRESSURE_PLANT);
    config.seed = seed;
    config.train.max_episodes = episodes;
    config.train.eval_every = 0;
    let env = cefas_rl::ThesisEnv::new(pressure_loop_plant(params, cfg)?, config.env.clone())?;
    let mut trainer = cefas_rl::Trainer::new(env, config.agent.clone(), config.train.clone(), seed)?;
    for ep in 1..=episodes {
        let rec = trainer.run_episode()?;
        progress(ep, rec.reward);
    }
    Ok(LineAgent::new(
        trainer.policy(),
        config.env,
        LineRlSummary {
            policy: None,
            episodes: Some(episodes),
            seed: Some(seed),
            trained_on: PRESSURE_PLANT.into(),
            policy_checksum: String::new(),
            sample_time_s: 0.0,
        },
    ))
}

fn read_json<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("rl.policy: cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| input_error(format!("rl.policy: {}: {e}", path.display())))
}

/// Loads what `cefas train` wrote (`[rl] policy`, [`LineRlSettings::policy`]): a run directory (its
/// `policy.json`, the selected policy), a `policy.json`-like file, or a `checkpoint.bin` (its current actor),
/// each with the run's `config.json` from the same directory. A missing or unreadable file is an
/// [`InputError`] naming `rl.policy` and the path.
pub fn load_line_agent(path: &std::path::Path) -> Result<LineAgent> {
    if !path.exists() {
        return Err(input_error(format!(
            "rl.policy = {}: no such file or directory",
            path.display()
        )));
    }
    let (dir, file) = if path.is_dir() {
        (path.to_path_buf(), path.join("policy.json"))
    } else {
        let dir = path
            .parent()
            .map_or_else(|| std::path::PathBuf::from("."), |p| p.to_path_buf());
        (dir, path.to_path_buf())
    };
    let cfg_path = dir.join("config.json");
    let config: super::plants::TrainConfig = read_json(&cfg_path)?;
    let bad = |e: String| input_error(format!("rl.policy: {}: {e}", cfg_path.display()));
    config.env.validate().map_err(|e| bad(e.to_string()))?;
    let policy = if file.extension().is_some_and(|x| x == "bin") {
        let plant = super::plants::study_plant(&config.plant)?.build()?;
        let env = cefas_rl::ThesisEnv::new(plant, config.env.clone()).map_err(|e| bad(e.to_string()))?;
        cefas_rl::Trainer::resume(env, &file, None)
            .map_err(|e| input_error(format!("rl.policy = {}: {e}", file.display())))?
            .policy()
    } else {
        let p: cefas_rl::Policy = read_json(&file)?;
        p.validate()
            .map_err(|e| input_error(format!("rl.policy = {}: {e}", file.display())))?;
        p
    };
    Ok(LineAgent::new(
        policy,
        config.env,
        LineRlSummary {
            policy: Some(path.display().to_string()),
            episodes: None,
            seed: None,
            trained_on: config.plant,
            policy_checksum: String::new(),
            sample_time_s: 0.0,
        },
    ))
}

/// The agent `[rl]` asks for: the policy loaded from `rl.policy`, or trained in place for `rl.episodes`
/// (default [`LINE_RL_DEFAULT_EPISODES`]) with `rl.seed` on the line of `params`.
pub fn resolve_line_agent(params: DynamicLineParams, cfg: &LineControlConfig) -> Result<LineAgent> {
    cfg.validate()?;
    match &cfg.rl.policy {
        Some(p) => load_line_agent(p),
        None => train_line_agent(
            params,
            cfg,
            cfg.rl.episodes.unwrap_or(LINE_RL_DEFAULT_EPISODES),
            cfg.rl.seed,
            &mut |_, _| {},
        ),
    }
}

/// The `rl` controller: the policy ([`cefas_rl::PolicyRuntime`], ThesisEnv's observation and action scaling)
/// sets the voltage from the pressure reference and measurement (MPa) every `every` samples, holding it between;
/// the temperature PI loop ([`temperature_loop`]) sets the heating every sample.
struct RlLineController {
    policy: cefas_rl::PolicyRuntime,
    temp: DeviationController<DiscretePid>,
    ts: f64,
    every: usize,
    k: usize,
    voltage: f64,
}

impl RlLineController {
    fn new(agent: &LineAgent, cfg: &LineControlConfig, m: &LineDesignModel) -> Result<Self> {
        let policy = cefas_rl::PolicyRuntime::new(agent.policy.clone(), agent.env.clone())
            .map_err(|e| input_error(format!("rl.policy: {e}")))?;
        let sp = agent.env.sample_time;
        let every = (sp / cfg.ts_s).round();
        if !(every >= 1.0 && (every * cfg.ts_s - sp).abs() <= 1e-9 * sp) {
            return Err(input_error(format!(
                "rl.policy: the agent's sample time {sp} s is not a whole multiple of ts_s = {} s",
                cfg.ts_s
            )));
        }
        Ok(RlLineController {
            policy,
            temp: temperature_loop(cfg, m)?,
            ts: cfg.ts_s,
            every: every as usize,
            k: 0,
            voltage: m.u_nominal[0],
        })
    }
}

impl Controller for RlLineController {
    fn n_measurements(&self) -> usize {
        2
    }
    fn n_controls(&self) -> usize {
        2
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self) {
        self.policy.reset();
        self.temp.reset();
        self.k = 0;
    }
    fn update(&mut self, t: f64, r: &[f64], y: &[f64], u: &mut [f64]) {
        if self.k % self.every == 0 {
            self.voltage = self.policy.voltage(r[0], y[0]);
        }
        self.k += 1;
        u[0] = self.voltage;
        self.temp.update(t, &r[1..2], &y[1..2], &mut u[1..2]);
    }
    fn applied(&mut self, u: &[f64]) {
        self.temp.applied(&u[1..2]);
    }
    fn name(&self) -> String {
        "DDPG pressure policy + temperature PI".into()
    }
}

/// The MPC sees the heating in thousands of the line's unit (kW or kA): its estimator's disturbance
/// variance is one number for every channel ([`MpcParams::estimator_disturbance_variance`]), and in W the
/// heating's input disturbance moved by about 1 W per sample (the temperature then crept to its reference over
/// hours: measured 2 % off 300 s after the temperature step).
pub const MPC_HEATING_SCALE: f64 = 1e3;

/// The MPC's prediction model (heating input in units of [`MPC_HEATING_SCALE`]): the balanced realization of
/// the 2x2 linearization (the line's states mix metres, kelvin and densities; in balanced coordinates the
/// prediction and target matrices are well conditioned, where the raw model's target matrix had a reciprocal
/// condition of 4e-23), truncated to [`LineMpcSettings::model_order`] states when given.
pub fn mpc_model(cfg: &LineControlConfig, m: &LineDesignModel) -> Result<Ss> {
    let (b, d) = (m.ss.b(), m.ss.d());
    let g = [1.0, MPC_HEATING_SCALE];
    let sys = Ss::new(
        m.ss.a().clone(),
        Mat::from_fn(b.nrows(), 2, |i, j| g[j] * b[(i, j)]),
        m.ss.c().clone(),
        Mat::from_fn(2, 2, |i, j| g[j] * d[(i, j)]),
    )?;
    let bal = cefas_lti::analysis::balreal(&sys).context("balanced realization of the MPC's model")?;
    match cfg.mpc.model_order {
        Some(k) if k < bal.sys.n_states() => Ok(cefas_lti::analysis::balred(&sys, k)
            .context("balanced truncation of the MPC's model")?
            .sys),
        _ => Ok(bal.sys),
    }
}

/// The MPC's parameters for the line (deviation variables; limits shifted by the operating point).
pub fn line_mpc_params(cfg: &LineControlConfig, m: &LineDesignModel, lim: &ResolvedLimits) -> MpcParams {
    let (dp, dt) = norms(cfg, m);
    let c = &cfg.mpc;
    let (v0, h0) = (m.u_nominal[0], m.u_nominal[2]);
    let (hs, hs2) = (MPC_HEATING_SCALE, MPC_HEATING_SCALE * MPC_HEATING_SCALE);
    MpcParams {
        ts: Some(cfg.ts_s),
        prediction_horizon: c.prediction_horizon,
        control_horizon: c.control_horizon,
        output_weight: vec![c.output_weight[0] / (dp * dp), c.output_weight[1] / (dt * dt)],
        input_weight: vec![c.input_weight[0], c.input_weight[1] * hs2],
        input_rate_weight: vec![c.input_rate_weight[0], c.input_rate_weight[1] * hs2],
        u_min: vec![lim.voltage[0] - v0, (lim.heating[0] - h0) / hs],
        u_max: vec![lim.voltage[1] - v0, (lim.heating[1] - h0) / hs],
        du_min: vec![-lim.rate_per_s[0] * cfg.ts_s, -lim.rate_per_s[1] * cfg.ts_s / hs],
        du_max: vec![lim.rate_per_s[0] * cfg.ts_s, lim.rate_per_s[1] * cfg.ts_s / hs],
        y_max: vec![f64::INFINITY, lim.t_gap_max_k - m.y_nominal[1]],
        disturbance_model: c.disturbance_model.clone(),
        estimator_disturbance_variance: c.estimator_disturbance_variance,
        estimator_measurement_variance: c.estimator_measurement_variance,
        tolerance: c.tolerance,
        ..MpcParams::default()
    }
}

/// Runs `controller` on `scenario` on the dynamic line with parameters `params` (module documentation); `rl`
/// takes its agent from `[rl]` ([`resolve_line_agent`]: loaded, or trained in place first).
pub fn run_line_control(
    params: DynamicLineParams,
    cfg: &LineControlConfig,
    controller: LineController,
    scenario: LineScenario,
) -> Result<LineControlRun> {
    let agent = match controller {
        LineController::Rl => Some(resolve_line_agent(params.clone(), cfg)?),
        _ => None,
    };
    run_line_control_with(params, cfg, controller, scenario, agent.as_ref())
}

/// [`run_line_control`] with the `rl` controller's agent given (one agent for several runs, as the report
/// does); `agent` is needed for `rl` only and ignored by the others.
pub fn run_line_control_with(
    params: DynamicLineParams,
    cfg: &LineControlConfig,
    controller: LineController,
    scenario: LineScenario,
    agent: Option<&LineAgent>,
) -> Result<LineControlRun> {
    cfg.validate()?;
    let (line, _) = super::experiments::nominal_line(params)?;
    let m = design_model(&line).context("the design model")?;
    let lim = resolve_limits(cfg, &line, &m)?;
    let sc = &cfg.scenario;
    let te = sc.step_time_s;
    let (p0, t0) = (m.y_nominal[0], m.y_nominal[1]);
    let (dp, dtk) = (sc.pressure_step_fraction * p0, sc.temperature_step_k);
    // references (pressure in MPa)
    let refs = match scenario {
        LineScenario::PressureStep => vec![
            Reference::Step {
                t0: te,
                from: p0,
                to: p0 + dp,
            },
            Reference::Constant { value: t0 },
        ],
        LineScenario::TemperatureStep => vec![
            Reference::Constant { value: p0 },
            Reference::Step {
                t0: te,
                from: t0,
                to: t0 + dtk,
            },
        ],
        _ => vec![Reference::Constant { value: p0 }, Reference::Constant { value: t0 }],
    };
    let w0 = m.u_nominal[1];
    let speed = match scenario {
        LineScenario::SpeedRamp => Reference::Ramp {
            t0: te,
            start: w0,
            slope: (sc.speed_ramp_factor - 1.0) * w0 / sc.speed_ramp_s,
            end: Some(sc.speed_ramp_factor * w0),
        },
        _ => Reference::Constant { value: w0 },
    };
    let d0 = *line.disturbances();
    let event = |label: &str, d: DynamicDisturbances| PlantEvent {
        t: te,
        label: label.to_string(),
        apply: Box::new(move |l: &mut DynamicLine| l.set_disturbances(d).map_err(LtiError::from)),
    };
    let events = match scenario {
        LineScenario::ThicknessStep => vec![event(
            "entry thickness step",
            DynamicDisturbances {
                entry_thickness_m: d0.entry_thickness_m * (1.0 + sc.thickness_step_fraction),
                ..d0
            },
        )],
        LineScenario::FrictionStep => vec![event(
            "friction step",
            DynamicDisturbances {
                friction: d0.friction * (1.0 + sc.friction_step_fraction),
                ..d0
            },
        )],
        _ => vec![],
    };
    let mut plant = ScheduledPlant::new(line, vec![0, 2], vec![(1, speed.clone())], events)?;
    let mut opts = SimOptions::new(cfg.duration(scenario));
    opts.measured_outputs = vec![out::PRESSURE, out::T_GAP];
    opts.output_gain = vec![1e-6, 1.0];
    opts.u_min = vec![lim.voltage[0], lim.heating[0]];
    opts.u_max = vec![lim.voltage[1], lim.heating[1]];
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let wall = Instant::now();
    let (res, log) = match controller {
        LineController::Pid => {
            let mut c = pid_controller(cfg, &m).context("designing the decentralized PID")?;
            (simulate(&mut plant, &mut c, &refs, &opts, &mut rng)?, vec![])
        }
        LineController::Lqg => {
            let mut c = lqg_controller(cfg, &m).context("designing the MIMO LQG")?;
            (simulate(&mut plant, &mut c, &refs, &opts, &mut rng)?, vec![])
        }
        LineController::Mpc => {
            let model = mpc_model(cfg, &m)?;
            let mpc = Mpc::new(&model, &line_mpc_params(cfg, &m, &lim)).context("designing the MPC")?;
            let ctrl = DeviationController::new(mpc, vec![m.u_nominal[0], m.u_nominal[2]], m.y_nominal.to_vec())?
                .with_input_gain(vec![1.0, MPC_HEATING_SCALE])?;
            let mut c = MpcLogged { ctrl, log: vec![] };
            let r = simulate(&mut plant, &mut c, &refs, &opts, &mut rng)?;
            (r, c.log)
        }
        LineController::Rl => {
            let agent = agent.ok_or_else(|| input_error("--controller rl: no agent given".into()))?;
            let mut c = RlLineController::new(agent, cfg, &m)?;
            (simulate(&mut plant, &mut c, &refs, &opts, &mut rng)?, vec![])
        }
    };
    let wall_time_s = wall.elapsed().as_secs_f64();
    let stepped = match scenario {
        LineScenario::PressureStep => Some(0),
        LineScenario::TemperatureStep => Some(1),
        _ => None,
    };
    let scale = [1e6, 1.0];
    let nominal_step = [dp, dtk];
    let fig = |i: usize| output_figures(&res, i, te, stepped == Some(i), nominal_step[i], scale[i]);
    let outputs = LineOutputs {
        pressure_pa: fig(0)?,
        t_gap_k: fig(1)?,
    };
    let constraints = count_constraints(&res, &lim, cfg.ts_s);
    let (max_solve, mean_solve, solver) = solver_summary(&log);
    let names = m.input_names;
    let speed_values: Vec<f64> = res.t.iter().map(|&t| speed.value(t)).collect();
    let sig = |k: usize, values: Vec<f64>, lo: Option<f64>, hi: Option<f64>| LineSignal {
        name: names[k].0.to_string(),
        unit: names[k].1.to_string(),
        values,
        reference: None,
        min: lo,
        max: hi,
    };
    let trajectory = LineTrajectory {
        t: res.t.clone(),
        inputs: vec![
            sig(0, res.u[0].clone(), Some(lim.voltage[0]), Some(lim.voltage[1])),
            sig(1, speed_values, None, None),
            sig(2, res.u[1].clone(), Some(lim.heating[0]), Some(lim.heating[1])),
        ],
        outputs: vec![
            LineSignal {
                name: "mean_pressure".into(),
                unit: "Pa".into(),
                values: res.y[0].iter().map(|v| v * 1e6).collect(),
                reference: Some(res.r[0].iter().map(|v| v * 1e6).collect()),
                min: None,
                max: None,
            },
            LineSignal {
                name: "gap_temperature".into(),
                unit: "K".into(),
                values: res.y[1].clone(),
                reference: Some(res.r[1].clone()),
                min: None,
                max: Some(lim.t_gap_max_k),
            },
        ],
        solve_time_s: log.iter().map(|i| i.solve_time_s).collect(),
    };
    let rl = match controller {
        LineController::Rl => agent.map(|a| a.summary.clone()),
        _ => None,
    };
    Ok(LineControlRun {
        rl,
        controller: controller.name().into(),
        scenario: scenario.name().into(),
        outputs,
        constraint_violations: constraints.input_range + constraints.input_rate,
        constraints,
        max_solve_time_s: max_solve,
        mean_solve_time_s: mean_solve,
        solver,
        saturation_fraction: res.saturation_fraction(),
        terminated: res.terminated,
        step_time_s: te,
        ts_s: cfg.ts_s,
        limits: lim,
        wall_time_s,
        trajectory,
    })
}

/// The figures of output `i` of a run (module documentation); `scale` converts to the reported unit.
fn output_figures(
    res: &SimResult,
    i: usize,
    te: f64,
    stepped: bool,
    nominal_step: f64,
    scale: f64,
) -> Result<LineOutputFigures> {
    let n = res.t.len();
    let y: Vec<f64> = res.y[i].iter().map(|v| v * scale).collect();
    let r: Vec<f64> = res.r[i].iter().map(|v| v * scale).collect();
    let e: Vec<f64> = r.iter().zip(&y).map(|(a, b)| a - b).collect();
    let iae = iae(&res.t, &e)?;
    let ke = res
        .t
        .iter()
        .position(|&t| t >= te - 1e-9)
        .unwrap_or(n.saturating_sub(1));
    let max_deviation = e[ke..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rf = r[n - 1];
    let final_error_pct = 100.0 * e[n - 1].abs() / rf.abs();
    let tw: Vec<f64> = res.t[ke..].iter().map(|t| t - res.t[ke]).collect();
    let (y_init, band) = if stepped {
        (y[ke], 0.02 * (rf - y[ke]).abs())
    } else {
        // a fictitious start one nominal step away sets stepinfo's band to 2 % of that step
        (rf - nominal_step * scale, 0.02 * nominal_step * scale)
    };
    let (settling, overshoot) = if tw.len() >= 2 && !res.terminated {
        let si = stepinfo_data(&tw, &y[ke..], rf, y_init, &StepInfoOptions::default())?;
        let settled = (y[n - 1] - rf).abs() <= band && si.settling_time.is_finite();
        (settled.then_some(si.settling_time), stepped.then_some(si.overshoot))
    } else {
        (None, None)
    };
    Ok(LineOutputFigures {
        settling_time_s: settling,
        overshoot_pct: overshoot.filter(|v| v.is_finite()),
        iae,
        max_deviation,
        final_error_pct,
    })
}

fn count_constraints(res: &SimResult, lim: &ResolvedLimits, ts: f64) -> ConstraintCounts {
    let mut c = ConstraintCounts::default();
    let ranges = [lim.voltage, lim.heating];
    let n = res.t.len();
    for k in 0..n {
        let mut range = false;
        let mut rate = false;
        for j in 0..2 {
            let [lo, hi] = ranges[j];
            let u = res.u[j][k];
            let tol = 1e-9 * lo.abs().max(hi.abs()).max(1.0);
            if u < lo - tol || u > hi + tol {
                range = true;
            }
            if k > 0 {
                let du = (u - res.u[j][k - 1]).abs();
                let r = lim.rate_per_s[j] * ts;
                if du > r * (1.0 + 1e-9) + 1e-12 {
                    rate = true;
                }
            }
        }
        c.input_range += range as usize;
        c.input_rate += rate as usize;
        c.t_gap_soft_limit += (res.y[1][k] > lim.t_gap_max_k) as usize;
    }
    c
}

fn solver_summary(log: &[MpcSolveInfo]) -> (Option<f64>, Option<f64>, Option<LineSolverSummary>) {
    if log.is_empty() {
        return (None, None, None);
    }
    let n = log.len();
    let mut times: Vec<f64> = log.iter().map(|i| i.solve_time_s).collect();
    let max = times.iter().fold(0.0f64, |m, &v| m.max(v));
    let mean = times.iter().sum::<f64>() / n as f64;
    times.sort_by(f64::total_cmp);
    let p99 = times[((n as f64 * 0.99).ceil() as usize).clamp(1, n) - 1];
    let s = LineSolverSummary {
        solved: log.iter().filter(|i| i.status.is_solved()).count(),
        held: log
            .iter()
            .filter(|i| i.input_held && i.status != MpcStatus::NotSolved)
            .count(),
        output_limits_relaxed: log.iter().filter(|i| i.output_limits_relaxed).count(),
        mean_iterations: log.iter().map(|i| i.iterations as f64).sum::<f64>() / n as f64,
        max_iterations: log.iter().map(|i| i.iterations).max().unwrap_or(0),
        p99_solve_time_s: p99,
    };
    (Some(max), Some(mean), Some(s))
}

impl LineControlRun {
    /// A few lines for the terminal.
    pub fn text(&self) -> String {
        let f = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |x| format!("{x:.3} {unit}"));
        let o = |name: &str, x: &LineOutputFigures, unit: &str| {
            format!(
                "  {name}: settling {}, overshoot {}, IAE {:.4e}, max deviation {:.4e} {unit}, final error {:.4} %\n",
                f(x.settling_time_s, "s"),
                f(x.overshoot_pct, "%"),
                x.iae,
                x.max_deviation,
                x.final_error_pct
            )
        };
        let mut s = format!(
            "{} on {} (Ts {} s, {} samples, wall {:.2} s{})\n",
            self.controller,
            self.scenario,
            self.ts_s,
            self.trajectory.t.len(),
            self.wall_time_s,
            if self.terminated { ", TERMINATED" } else { "" }
        );
        if let Some(rl) = &self.rl {
            s += &match (&rl.policy, rl.episodes) {
                (Some(p), _) => format!(
                    "  policy {} from {p} (trained on {})\n",
                    rl.policy_checksum, rl.trained_on
                ),
                (None, n) => format!(
                    "  policy {} trained in place: {} episodes, seed {}, on {}\n",
                    rl.policy_checksum,
                    n.unwrap_or(0),
                    rl.seed.unwrap_or(0),
                    rl.trained_on
                ),
            };
        }
        s += &o("pressure", &self.outputs.pressure_pa, "Pa");
        s += &o("gap temperature", &self.outputs.t_gap_k, "K");
        s += &format!(
            "  hard-limit violations {} (range {}, rate {}), gap temperature above its soft limit: {} samples, \
             saturated {:.1} %\n",
            self.constraint_violations,
            self.constraints.input_range,
            self.constraints.input_rate,
            self.constraints.t_gap_soft_limit,
            100.0 * self.saturation_fraction
        );
        if let (Some(mx), Some(mn)) = (self.max_solve_time_s, self.mean_solve_time_s) {
            s += &format!(
                "  QP time per sample: mean {:.3} ms, max {:.3} ms\n",
                mn * 1e3,
                mx * 1e3
            );
        }
        s
    }
}

/// The nominal line, its design model and the hard limits the closed loops use, for bounds computed
/// outside a closed-loop run (the fastest-pressure-rise linear program of docs/validation.md, issue 15).
///
/// The same three steps as [`run_line_control`]: the configuration is validated, the line is built at its
/// nominal point (`experiments::nominal_line`), [`design_model`] linearizes it there (continuous time,
/// deviations `δu = u - u*`, `δy = y - y*`, pressure in MPa), and the limits are resolved as the loops
/// resolve them ([`ResolvedLimits`]: `V_a ∈ [V_min, V_max]`, `P_h ∈ [P_min, P_max]`, `|u(k) - u(k-1)| ≤
/// r_j T_s` with `r_j` = [`ResolvedLimits::rate_per_s`], the gap temperature's soft upper limit). The line is
/// returned as built: it starts (and `Plant::reset(None)` returns it) at the nominal steady state every run
/// starts from, so a caller can drive it open loop from there.
pub fn nominal_design_and_limits(
    params: DynamicLineParams,
    cfg: &LineControlConfig,
) -> Result<(DynamicLine, LineDesignModel, ResolvedLimits)> {
    cfg.validate()?;
    let (line, _) = super::experiments::nominal_line(params)?;
    let m = design_model(&line).context("the design model")?;
    let lim = resolve_limits(cfg, &line, &m)?;
    Ok((line, m, lim))
}
