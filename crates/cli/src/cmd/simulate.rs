//! `cefas simulate line --step V | --voltage-profile FILE`: the nonlinear line open loop, as CSV or JSON;
//! `cefas simulate steady` and `cefas simulate experiment N`: the dynamic line (`cefas_thesis::study::experiments`).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use cefas_plant::open_loop::{run_line_open_loop, LineRecord, LINE_RECORD_COLUMNS};
use cefas_plant::params::Coupling;
use cefas_plant::Line;
use serde_json::json;

use crate::common::{input_error, jf, load_params, CommonArgs};
use cefas_thesis::study::experiments as ex;

/// Most samples of `simulate line` (`--duration / --ts`): 1e6 rows of 9 columns, 72 MB, about 150 MB of CSV.
const LINE_MAX_SAMPLES: f64 = 1e6;
/// Most actuator sub-steps of one `simulate line` run (`--duration` over the shortest sub-step).
const LINE_MAX_SUBSTEPS: f64 = 1e9;

/// Arguments of `cefas simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    #[command(subcommand)]
    what: SimulateWhat,
}

#[derive(Debug, clap::Subcommand)]
enum SimulateWhat {
    /// Voltage -> actuator -> gap -> rolling -> pressure, with the supply and stroke limits.
    Line(SimulateLineArgs),
    /// The dynamic line's steady state at a draft, roll speed and heating power (defaults: `[nominal]`).
    Steady(SteadyArgs),
    /// Thesis table 3.3's experiment N (1-4) on the dynamic line: CSV (stdout, or with XLSX under --out).
    Experiment(ExperimentArgs),
}

/// Arguments of `cefas simulate steady`.
#[derive(Debug, clap::Args)]
pub struct SteadyArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Draft h_in - h_f (m).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    draft_m: Option<f64>,
    /// Roll speed (rpm).
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    roll_speed_rpm: Option<f64>,
    /// Heating power (W).
    #[arg(long, value_name = "P", allow_negative_numbers = true)]
    heating_power_w: Option<f64>,
}

/// Arguments of `cefas simulate experiment`.
#[derive(Debug, clap::Args)]
pub struct ExperimentArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Experiment number (1-4).
    n: u8,
    /// Simulated duration (s); at most 1048574 samples of 0.1 s.
    #[arg(long, default_value_t = 600.0, allow_negative_numbers = true)]
    duration: f64,
    /// Seed of the inputs (voltage: seed, speed: seed + 1, heating: seed + 2).
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Folder for experimentN.csv and experimentN.xlsx (B.4 layout); without it the CSV goes to stdout.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Writes to stdout; a closed pipe (`| head`) ends the output quietly.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|_| o.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

fn steady(a: SteadyArgs) -> anyhow::Result<()> {
    let p = ex::dynamic_params(a.common.config.as_deref())?;
    let req = ex::SteadyRequest::new(a.draft_m, a.roll_speed_rpm, a.heating_power_w);
    emit(&ex::json_text(
        &ex::steady_json(&ex::steady_point(p, &req)?),
        a.common.json,
    ))
}

fn experiment(a: ExperimentArgs) -> anyhow::Result<()> {
    let p = ex::dynamic_params(a.common.config.as_deref())?;
    let mut d = ex::ExperimentDesign::new(a.n);
    (d.duration_s, d.seed) = (a.duration, a.seed);
    let r = ex::run_experiment(p, &d)?;
    let files = a.out.as_ref().map_or(Ok(vec![]), |dir| ex::write_files(&r, dir))?;
    let s = r.summary();
    if a.common.json {
        let mut v = serde_json::to_value(&s)?;
        v["files"] = json!(files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>());
        emit(&format!("{v:#}\n"))?;
    } else if a.out.is_some() {
        emit(&s.text(&files))?;
    } else {
        let mut buf = Vec::new();
        ex::write_csv(&r, &mut buf)?;
        emit(&String::from_utf8(buf)?)?;
    }
    r.stop_error().map_or(Ok(()), Err)
}

/// Arguments of `cefas simulate line`.
#[derive(Debug, clap::Args)]
pub struct SimulateLineArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Plant parameter file (TOML); defaults are thesis tables 3.1 and 3.2.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// A built-in parameter preset: `default` or `thesis-as-run`.
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Constant voltage (V) from t = 0.
    #[arg(
        long,
        value_name = "V",
        allow_negative_numbers = true,
        conflicts_with = "voltage_profile"
    )]
    step: Option<f64>,
    /// CSV file `time_s,voltage_v` (header optional): the voltage of the last row with time <= t is held.
    #[arg(long, value_name = "FILE")]
    voltage_profile: Option<PathBuf>,
    /// Sample time (s).
    #[arg(long, default_value_t = 0.1)]
    ts: f64,
    /// Duration (s); defaults to 5 s for --step and to the profile's last time plus one sample.
    #[arg(long)]
    duration: Option<f64>,
    /// Initial load position (m), overriding `line.initial_position_m`.
    #[arg(long)]
    initial_position: Option<f64>,
}

fn read_profile(path: &PathBuf) -> anyhow::Result<Vec<(f64, f64)>> {
    let at = |i: usize, why: String| input_error(format!("{}:{}: {why}", path.display(), i + 1));
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("cannot read voltage profile {}: {e}", path.display())))?;
    let mut rows: Vec<(f64, f64)> = vec![];
    for (i, line) in text.lines().map(str::trim).enumerate() {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 2 {
            return Err(at(i, format!("expected `time_s,voltage_v`, got `{line}`")));
        }
        match (f[0].parse::<f64>(), f[1].parse::<f64>()) {
            (Ok(t), Ok(v)) if t.is_finite() && v.is_finite() => match rows.last() {
                Some(&(tp, _)) if t < tp => return Err(at(i, format!("time {t} goes backwards (previous {tp})"))),
                _ => rows.push((t, v)),
            },
            _ if rows.is_empty() && i == 0 => continue, // header
            _ => return Err(at(i, format!("not two finite numbers: `{line}`"))),
        }
    }
    if rows.is_empty() {
        return Err(input_error(format!("{}: no samples", path.display())));
    }
    Ok(rows)
}

fn line(a: SimulateLineArgs) -> anyhow::Result<()> {
    let mut p = load_params(&a.common, &a.params, &a.preset)?;
    if let Some(x0) = a.initial_position {
        p.line.initial_position_m = x0;
    }
    if !(a.ts.is_finite() && a.ts > 0.0) {
        return Err(input_error(format!("--ts must be positive, got {}", a.ts)));
    }
    if let Some(v) = a.step.filter(|v| !v.is_finite()) {
        return Err(input_error(format!("--step must be a finite voltage, got {v}")));
    }
    let profile = match (&a.step, &a.voltage_profile) {
        (Some(v), None) => vec![(0.0, *v)],
        (None, Some(path)) => read_profile(path)?,
        _ => return Err(input_error("give --step V or --voltage-profile FILE")),
    };
    let duration = a
        .duration
        .unwrap_or(a.step.map_or(profile[profile.len() - 1].0 + a.ts, |_| 5.0));
    if !(duration.is_finite() && duration > 0.0) {
        return Err(input_error(format!("--duration must be positive, got {duration}")));
    }
    let samples = duration / a.ts;
    if samples > LINE_MAX_SAMPLES {
        return Err(input_error(format!(
            "--duration / --ts = {samples:.3e} samples: more than the limit {LINE_MAX_SAMPLES:e}"
        )));
    }
    let sub = match p.line.coupling {
        Coupling::TwoWay => p.line.coupling_substep_s.min(p.actuator.max_substep_s),
        Coupling::OneWay => p.actuator.max_substep_s,
    };
    if duration / sub.min(a.ts) > LINE_MAX_SUBSTEPS {
        return Err(input_error(format!(
            "--duration / min(--ts, actuator.max_substep_s, line.coupling_substep_s if two-way) = {:.3e} sub-steps: \
             more than the limit {LINE_MAX_SUBSTEPS:e}",
            duration / sub.min(a.ts)
        )));
    }
    let mut l = Line::new(&p).map_err(|e| input_error(e.to_string()))?;
    let n = samples.round() as usize;
    let name = p.line.output.name();
    let LineRecord { rows, stopped } = run_line_open_loop(&mut l, &profile, a.ts, n);
    let mut cols = LINE_RECORD_COLUMNS;
    cols[5] = name;
    if let Some(msg) = &stopped {
        eprintln!("warning: {msg}");
    }
    if a.common.json {
        let mut cols_json = serde_json::Map::new();
        for (j, c) in cols.iter().enumerate() {
            cols_json.insert(c.to_string(), json!(rows.iter().map(|r| jf(r[j])).collect::<Vec<_>>()));
        }
        let v = json!({
            "output": name,
            "output_gain": jf(p.line.output_gain),
            "ts": jf(a.ts),
            "samples": rows.len(),
            "stopped": stopped,
            "trajectory": cols_json,
        });
        return emit(&format!("{v:#}\n"));
    }
    let mut text = format!("{}\n", cols.join(","));
    for r in &rows {
        let _ = writeln!(text, "{}", r.map(|v| format!("{v:.9e}")).join(","));
    }
    emit(&text)
}

/// Runs `cefas simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    match args.what {
        SimulateWhat::Line(a) => line(a),
        SimulateWhat::Steady(a) => steady(a),
        SimulateWhat::Experiment(a) => experiment(a),
    }
}
