//! The thesis' identification experiments 1-4 (table 3.3) on the dynamic line (`cefas_plant::dynamic`), and
//! its steady state for `cefas simulate steady`.
//!
//! Table 3.3 plans four experiments: (1) the linear actuator varies at constant roll speed (1 rpm) and Joule
//! heating (600 K/min), (2) the roll speed varies randomly between 0 and 4 rpm with the actuator at its nominal
//! setting, (3) both vary, (4) the Joule heating varies. Each run starts from the line's nominal steady
//! state (`[nominal]` of the plant's parameters) and holds every input that the experiment does not vary at
//! its nominal value; samples of [`ExperimentDesign::ts_s`] (0.1 s, script B.3) are held (zero-order hold).
//! The inputs come from `cefas-sysid`'s generators with explicit seeds ([`ExperimentDesign::seed`]; the
//! voltage uses `seed`, the roll speed `seed + 1`, the heating `seed + 2`, each a `ChaCha8Rng`):
//!
//! - **actuator voltage** (experiments 1, 3): [`cefas_sysid::input::prbs`] between `V_0 - a` and `V_0 + a`
//!   ([`ExperimentDesign::voltage_amplitude_v`], 1 V), clock [`ExperimentDesign::voltage_clock_samples`] (30
//!   samples, 3 s): script B.3's rule, a fifth of the settling time (`B = Ts/(0.2 T_s)`), with the dynamic
//!   line's roll-force settling time `T_s` of about 15 s (a +0.5 V step: 63 % after 3-4 s, 98.8 % after 20 s;
//!   the stalled motor's back-EMF moves the load against the strip), where the thesis' actuator alone
//!   settles in 0.7 s;
//! - **roll speed** (experiments 2, 3): one level per [`ExperimentDesign::speed_hold_s`] (10 s) from
//!   [`cefas_sysid::input::rgs`] (white, mean the middle of [`ExperimentDesign::speed_range_rpm`], standard
//!   deviation a quarter of its width), clipped to the range (0-4 rpm);
//! - **heating** (experiment 4): [`cefas_sysid::input::prbs`] between `(1 - f) P_0` and `(1 + f) P_0`
//!   ([`ExperimentDesign::heating_step_fraction`], 10 %) with a clock of
//!   [`ExperimentDesign::heating_hold_s`] (150 s, 1.5 transits of the heated length): steps up and down.
//!
//! The thesis' experiment 4 also varies the actuator and the roll speed; here it varies the heating alone, so
//! that each experiment isolates what it adds (the design specification's §8, "steps of ±5-10 % in P_h at
//! fixed V_a and speed"). [`run_experiment`] returns the trajectory (`cefas_plant::dynamic::run_open_loop`,
//! every input and output with its unit), the energy balance and the wall time; [`write_csv`] and
//! [`write_xlsx`] write it, the XLSX in script B.4's layout.

pub mod xlsx;

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use cefas_plant::dynamic::params::{DynamicLineParams, HeatingInput};
use cefas_plant::dynamic::{run_open_loop, DynamicInputSeries, DynamicRun, DynamicSteadyState, SteadyTarget};
use cefas_plant::DynamicLine;
use cefas_sysid::input::{prbs, rgs, InputOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::InputError;

/// Most samples of one experiment: the XLSX sheet's row limit less the header and the `t = 0` row, so every
/// run fits one sheet (about 29 simulated hours at 0.1 s, 150 MB of trajectory).
pub const MAX_EXPERIMENT_SAMPLES: usize = xlsx::MAX_ROWS - 2;

fn input_error(msg: String) -> anyhow::Error {
    anyhow::Error::new(InputError(msg))
}

/// Titles of experiments 1-4 (table 3.3).
pub const TITLES: [&str; 4] = [
    "actuator voltage PRBS, roll speed and heating held",
    "random roll speed, actuator and heating held",
    "actuator voltage PRBS and random roll speed, heating held",
    "heating steps, actuator and roll speed held",
];

/// What an experiment varies and how (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentDesign {
    /// Experiment number, 1-4 (table 3.3).
    pub number: u8,
    /// Simulated duration (s). Default 600 s.
    pub duration_s: f64,
    /// Sample time (s). Default 0.1 s (script B.3).
    pub ts_s: f64,
    /// Seed of the inputs (the voltage uses it, the speed `seed + 1`, the heating `seed + 2`). Default 2024.
    pub seed: u64,
    /// Half the voltage PRBS's swing about the nominal voltage (V). Default 1 V.
    pub voltage_amplitude_v: f64,
    /// Samples per bit of the voltage PRBS. Default 30 (3 s).
    pub voltage_clock_samples: usize,
    /// Range of the random roll speed (rpm). Default [0, 4] (table 3.3).
    pub speed_range_rpm: [f64; 2],
    /// Hold of each random roll-speed level (s). Default 10 s.
    pub speed_hold_s: f64,
    /// Heating steps as a fraction of the nominal heating. Default 0.1.
    pub heating_step_fraction: f64,
    /// Shortest hold of a heating level (s). Default 150 s.
    pub heating_hold_s: f64,
}

impl ExperimentDesign {
    /// Experiment `number` with the defaults.
    pub fn new(number: u8) -> Self {
        ExperimentDesign {
            number,
            duration_s: 600.0,
            ts_s: 0.1,
            seed: 2024,
            voltage_amplitude_v: 1.0,
            voltage_clock_samples: 30,
            speed_range_rpm: [0.0, 4.0],
            speed_hold_s: 10.0,
            heating_step_fraction: 0.1,
            heating_hold_s: 150.0,
        }
    }

    /// Number of samples, `round(duration / ts)`.
    pub fn samples(&self) -> usize {
        (self.duration_s / self.ts_s).round() as usize
    }

    /// Checks every value; the error ([`InputError`], exit code 2) names the field and the limit.
    pub fn validate(&self) -> Result<()> {
        if !(1..=4).contains(&self.number) {
            return Err(input_error(format!(
                "experiment number {}: table 3.3 has experiments 1-4",
                self.number
            )));
        }
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(input_error(format!("{name} must be a positive finite number, got {v}")))
            }
        };
        pos("duration_s (--duration)", self.duration_s)?;
        pos("ts_s", self.ts_s)?;
        let n = self.duration_s / self.ts_s;
        if !(n >= 1.0 - 1e-9 && n <= MAX_EXPERIMENT_SAMPLES as f64) {
            return Err(input_error(format!(
                "duration_s (--duration) / ts_s = {:.0} / {} = {n:.3e} samples: must lie within 1 and \
                 {MAX_EXPERIMENT_SAMPLES} (one XLSX sheet; {:.0} s at this sample time)",
                self.duration_s,
                self.ts_s,
                MAX_EXPERIMENT_SAMPLES as f64 * self.ts_s
            )));
        }
        pos("voltage_amplitude_v", self.voltage_amplitude_v)?;
        if self.voltage_clock_samples == 0 {
            return Err(input_error("voltage_clock_samples must be at least 1".into()));
        }
        let [lo, hi] = self.speed_range_rpm;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err(input_error(format!(
                "speed_range_rpm [{lo}, {hi}]: need finite 0 <= low < high"
            )));
        }
        pos("speed_hold_s", self.speed_hold_s)?;
        pos("heating_hold_s", self.heating_hold_s)?;
        if !(self.heating_step_fraction > 0.0 && self.heating_step_fraction < 1.0) {
            return Err(input_error(format!(
                "heating_step_fraction must lie in (0, 1), got {}",
                self.heating_step_fraction
            )));
        }
        Ok(())
    }

    /// Whether the experiment varies the actuator voltage, the roll speed, the heating.
    pub fn varies(&self) -> [bool; 3] {
        match self.number {
            1 => [true, false, false],
            2 => [false, true, false],
            3 => [true, true, false],
            _ => [false, false, true],
        }
    }
}

/// Builds the validated plant parameters: the defaults, or a TOML file (`[thermal]`, `[nominal]`, ...);
/// any problem is an [`InputError`] naming the field.
pub fn dynamic_params(config: Option<&Path>) -> Result<DynamicLineParams> {
    match config {
        None => Ok(DynamicLineParams::default()),
        Some(p) => DynamicLineParams::from_file(p).map_err(|e| input_error(format!("{}: {e}", p.display()))),
    }
}

/// The line at its nominal steady state, or an [`InputError`] saying why it cannot start there.
pub fn nominal_line(params: DynamicLineParams) -> Result<(DynamicLine, DynamicSteadyState)> {
    let line = DynamicLine::new(params).map_err(|e| input_error(e.to_string()))?;
    let budget = line.force_budget();
    let ss = match line.nominal_steady_state() {
        Some(ss) if budget.passed && ss.within_limits => ss.clone(),
        Some(ss) if !budget.passed => {
            return Err(input_error(format!(
                "the line cannot start at its nominal point ([nominal], force {:.4e} N): force budget: {}",
                ss.force_n, budget.reason
            )))
        }
        Some(ss) => {
            return Err(input_error(format!(
                "the nominal point ([nominal]) is outside a limit: {}",
                ss.notes.join("; ")
            )))
        }
        None => {
            return Err(input_error(format!(
                "the nominal point ([nominal]) could not be solved: {}",
                budget.reason
            )))
        }
    };
    Ok((line, ss))
}

/// The input series of an experiment about the nominal inputs `u0` (module documentation).
pub fn experiment_inputs(params: &DynamicLineParams, u0: [f64; 3], d: &ExperimentDesign) -> Result<DynamicInputSeries> {
    d.validate()?;
    let n = d.samples().max(1);
    let mut s = DynamicInputSeries::constant(d.ts_s, n, u0);
    let [vary_v, vary_w, vary_h] = d.varies();
    if vary_v {
        let opts = InputOptions {
            period: n,
            n_periods: 1,
            band: [0.0, 1.0 / d.voltage_clock_samples as f64],
            range: [u0[0] - d.voltage_amplitude_v, u0[0] + d.voltage_amplitude_v],
        };
        s.columns[0] = prbs(&opts, &mut ChaCha8Rng::seed_from_u64(d.seed))?;
    }
    if vary_w {
        let hold = ((d.speed_hold_s / d.ts_s).round() as usize).max(1);
        let levels = n.div_ceil(hold).max(2);
        let [lo, hi] = d.speed_range_rpm;
        let (mid, sd) = (0.5 * (lo + hi), 0.25 * (hi - lo));
        let opts = InputOptions {
            period: levels,
            n_periods: 1,
            band: [0.0, 1.0],
            range: [mid - sd, mid + sd],
        };
        let g = rgs(&opts, &mut ChaCha8Rng::seed_from_u64(d.seed.wrapping_add(1)))?;
        s.columns[1] = (0..n)
            .map(|i| {
                let rpm = g[i / hold].clamp(lo, hi);
                params.speed_rad_per_s_to_input(rpm * std::f64::consts::PI / 30.0)
            })
            .collect();
    }
    if vary_h {
        let hold = ((d.heating_hold_s / d.ts_s).round() as usize).max(1);
        let f = d.heating_step_fraction;
        let opts = InputOptions {
            period: n,
            n_periods: 1,
            band: [0.0, 1.0 / hold as f64],
            range: [(1.0 - f) * u0[2], (1.0 + f) * u0[2]],
        };
        if !(u0[2] > 0.0) {
            return Err(input_error(format!(
                "experiment 4 steps the nominal heating ([nominal] heating = {}), which must be positive",
                u0[2]
            )));
        }
        s.columns[2] = prbs(&opts, &mut ChaCha8Rng::seed_from_u64(d.seed.wrapping_add(2)))?;
    }
    Ok(s)
}

/// A finished (or stopped) experiment.
#[derive(Debug, Clone)]
pub struct ExperimentRun {
    /// The design.
    pub design: ExperimentDesign,
    /// The nominal steady state it started from.
    pub nominal: DynamicSteadyState,
    /// The inputs applied.
    pub inputs: DynamicInputSeries,
    /// The run: trajectory (inputs, outputs, peak pressure), energy, warnings, wall time, stop.
    pub run: DynamicRun,
}

/// Runs experiment `design.number` on the line of `params` from its nominal steady state.
///
/// Bad parameters or designs are [`InputError`]s; a run that leaves the physical range (melting, a closed
/// gap) is not an error here: it ends early with `run.stopped` set (see [`ExperimentRun::stop_error`]).
pub fn run_experiment(params: DynamicLineParams, design: &ExperimentDesign) -> Result<ExperimentRun> {
    design.validate()?;
    let (mut line, nominal) = nominal_line(params)?;
    let inputs = experiment_inputs(line.params(), nominal.inputs, design)?;
    let run = run_open_loop(&mut line, &inputs).map_err(|e| input_error(e.to_string()))?;
    Ok(ExperimentRun {
        design: design.clone(),
        nominal,
        inputs,
        run,
    })
}

/// The JSON summary of an experiment (`cefas simulate experiment --json`).
#[derive(Debug, Clone, Serialize)]
pub struct ExperimentSummary {
    /// Experiment number.
    pub experiment: u8,
    /// What it varies.
    pub title: &'static str,
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Input samples applied.
    pub samples: usize,
    /// Sample time (s).
    pub ts_s: f64,
    /// Wall time of the simulation loop (s).
    pub wall_s: f64,
    /// Simulated over wall time.
    pub realtime_factor: f64,
    /// Energy balance over the run (J) and its relative residual.
    pub energy: cefas_plant::dynamic::EnergyBalance,
    /// The nominal inputs `[V_a (V), roll speed, heating]`.
    pub nominal_inputs: [f64; 3],
    /// The seed of the inputs.
    pub seed: u64,
    /// Property laws and limits left during the run.
    pub warnings: Vec<cefas_plant::dynamic::RangeWarning>,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

impl ExperimentSummary {
    /// One line for a terminal, naming the files written.
    pub fn text(&self, files: &[std::path::PathBuf]) -> String {
        format!(
            "experiment {}: {} samples, {:.1} s simulated in {:.3} s ({:.0}x real time), energy residual {:.2e}{}; \
             wrote {}\n",
            self.experiment,
            self.samples,
            self.duration_s,
            self.wall_s,
            self.realtime_factor,
            self.energy.relative_residual,
            self.stopped
                .as_ref()
                .map_or(String::new(), |m| format!("; stopped: {m}")),
            files
                .iter()
                .map(|f| f.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

impl ExperimentRun {
    /// The summary.
    pub fn summary(&self) -> ExperimentSummary {
        let r = &self.run;
        ExperimentSummary {
            experiment: self.design.number,
            title: TITLES[(self.design.number as usize).clamp(1, 4) - 1],
            duration_s: r.simulated_s,
            samples: r.trajectory.time_s.len().saturating_sub(1),
            ts_s: self.design.ts_s,
            wall_s: r.wall_time_s,
            realtime_factor: r.simulated_s / r.wall_time_s.max(1e-12),
            energy: r.energy,
            nominal_inputs: self.nominal.inputs,
            seed: self.design.seed,
            warnings: r.warnings.clone(),
            stopped: r.stop_reason.clone(),
        }
    }

    /// The error that stopped the run, with the experiment and the time it reached, if it stopped.
    pub fn stop_error(&self) -> Option<anyhow::Error> {
        self.run.stop_reason.as_ref().map(|m| {
            anyhow::anyhow!(
                "experiment {} stopped after {:.1} of {:.1} simulated s: {m}",
                self.design.number,
                self.run.simulated_s,
                self.design.duration_s
            )
        })
    }

    /// Column headers `name (unit)`, time first.
    pub fn headers(&self) -> Vec<String> {
        std::iter::once("time (s)".to_string())
            .chain(
                self.run
                    .trajectory
                    .columns
                    .iter()
                    .map(|c| format!("{} ({})", c.name, c.unit)),
            )
            .collect()
    }

    /// The values of the column named `name` (`time` for the time).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        if name == "time" {
            return Some(&self.run.trajectory.time_s);
        }
        self.run.trajectory.column(name).map(|c| c.values.as_slice())
    }
}

/// Writes the trajectory as CSV: `time (s)` and one column per input and output, `name (unit)`.
pub fn write_csv(run: &ExperimentRun, w: impl Write) -> Result<()> {
    let mut c = csv::Writer::from_writer(w);
    c.write_record(run.headers())?;
    let tr = &run.run.trajectory;
    let mut row: Vec<String> = Vec::with_capacity(tr.columns.len() + 1);
    for i in 0..tr.time_s.len() {
        row.clear();
        row.push(format!("{}", tr.time_s[i]));
        row.extend(tr.columns.iter().map(|col| format!("{:e}", col.values[i])));
        c.write_record(&row)?;
    }
    c.flush()?;
    Ok(())
}

/// Script B.4's first four columns: time, the pressure at (-1.25,0) (the mean roll pressure), at (0,0) (the
/// peak pressure of the friction hill, at the neutral point), the actuator movement (the load position).
pub const B4_COLUMNS: [(&str, &str); 4] = [
    ("time", "time (s)"),
    ("mean_pressure", "pressure at (-1.25,0): mean roll pressure (Pa)"),
    ("peak_pressure", "pressure at (0,0): peak roll pressure (Pa)"),
    ("load_position", "LA movement: load position (m)"),
];

/// Writes the trajectory as an XLSX workbook in script B.4's layout (`act_data01.xlsx`: column A time, B the
/// pressure at (-1.25,0), C the pressure at (0,0), D the actuator movement; [`B4_COLUMNS`]), then every other
/// input and output, `name (unit)`, one sheet named `experiment N`.
pub fn write_xlsx(run: &ExperimentRun, w: &mut impl Write) -> Result<()> {
    let mut header: Vec<String> = B4_COLUMNS.iter().map(|(_, h)| h.to_string()).collect();
    let mut cols: Vec<&[f64]> = Vec::new();
    for (name, _) in B4_COLUMNS {
        cols.push(run.column(name).with_context(|| format!("no column {name}"))?);
    }
    for c in &run.run.trajectory.columns {
        if B4_COLUMNS.iter().any(|(n, _)| *n == c.name) {
            continue;
        }
        header.push(format!("{} ({})", c.name, c.unit));
        cols.push(&c.values);
    }
    xlsx::write_xlsx(w, &format!("experiment {}", run.design.number), &header, &cols)
}

/// Writes `experimentN.csv` and `experimentN.xlsx` under `dir` (created); returns their paths.
pub fn write_files(run: &ExperimentRun, dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| input_error(format!("cannot create {}: {e}", dir.display())))?;
    let n = run.design.number;
    let csv_path = dir.join(format!("experiment{n}.csv"));
    let xlsx_path = dir.join(format!("experiment{n}.xlsx"));
    let f = std::fs::File::create(&csv_path).with_context(|| format!("cannot write {}", csv_path.display()))?;
    write_csv(run, std::io::BufWriter::new(f))?;
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(&xlsx_path).with_context(|| format!("cannot write {}", xlsx_path.display()))?,
    );
    write_xlsx(run, &mut f)?;
    f.flush()?;
    Ok(vec![csv_path, xlsx_path])
}

/// What `cefas simulate steady` holds: each `None` takes the `[nominal]` value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SteadyRequest {
    /// Draft `h_in - h_f` (m).
    pub draft_m: Option<f64>,
    /// Roll speed (rpm).
    pub roll_speed_rpm: Option<f64>,
    /// Heating power (W; needs `electrical.input = "power"`).
    pub heating_power_w: Option<f64>,
}

impl SteadyRequest {
    /// A request from its three optional values.
    pub fn new(draft_m: Option<f64>, roll_speed_rpm: Option<f64>, heating_power_w: Option<f64>) -> Self {
        SteadyRequest {
            draft_m,
            roll_speed_rpm,
            heating_power_w,
        }
    }
}

/// The steady state of the line of `params` at the requested draft, roll speed and heating power; bad values
/// are [`InputError`]s naming the field.
pub fn steady_point(params: DynamicLineParams, req: &SteadyRequest) -> Result<DynamicSteadyState> {
    let h_in = params.strip.entry_thickness_m;
    let draft = req.draft_m.unwrap_or(params.nominal.draft_m);
    if !(draft.is_finite() && draft > 0.0 && draft < h_in) {
        return Err(input_error(format!(
            "draft_m (--draft-m) = {draft}: must lie in (0, strip.entry_thickness_m = {h_in}) m"
        )));
    }
    let rpm = req.roll_speed_rpm.unwrap_or(params.nominal.roll_speed_rpm);
    if !(rpm.is_finite() && rpm > 0.0) {
        return Err(input_error(format!(
            "roll_speed_rpm (--roll-speed-rpm) = {rpm}: must be positive and finite (a speed of zero stops the strip)"
        )));
    }
    let heating = match req.heating_power_w {
        None => params.nominal.heating,
        Some(p) if params.electrical.input != HeatingInput::Power => {
            return Err(input_error(format!(
                "heating_power_w (--heating-power-w) = {p}: electrical.input is \"current\"; give the current as \
                 [nominal] heating (A) instead"
            )))
        }
        Some(p) if !(p.is_finite() && p >= 0.0) => {
            return Err(input_error(format!(
                "heating_power_w (--heating-power-w) = {p}: must be finite and non-negative"
            )))
        }
        Some(p) => p,
    };
    let speed = params.speed_rad_per_s_to_input(rpm * std::f64::consts::PI / 30.0);
    let line = DynamicLine::new(params).map_err(|e| input_error(e.to_string()))?;
    line.steady_state(SteadyTarget::Gap(h_in - draft), speed, heating)
        .map_err(|e| {
            input_error(format!(
                "no steady state at draft {draft} m, {rpm} rpm, heating {heating}: {e}"
            ))
        })
}

/// The steady state as JSON: every scalar of [`DynamicSteadyState`] and the gap quantities, without the
/// heated-line profile (`cp_j_per_kg_k` is `null` unless the properties are constant).
pub fn steady_json(ss: &DynamicSteadyState) -> serde_json::Value {
    let mut v = cefas_lti::export::to_json_value(ss).unwrap_or(serde_json::Value::Null);
    if let Some(o) = v.as_object_mut() {
        for k in ["profile_x_m", "profile_t_k", "actuator_state"] {
            o.remove(k);
        }
    }
    v
}

/// A JSON object as text: pretty JSON when `json`, else one `key: value` line per scalar (objects and arrays
/// left out).
pub fn json_text(v: &serde_json::Value, json: bool) -> String {
    if json {
        return format!("{v:#}\n");
    }
    let mut s = String::new();
    for (k, x) in v.as_object().into_iter().flatten() {
        if !x.is_object() && !x.is_array() {
            s.push_str(&format!("{k}: {x}\n"));
        }
    }
    s
}
