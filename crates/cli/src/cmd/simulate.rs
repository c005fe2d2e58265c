//! `cefas simulate line --step V | --voltage-profile FILE`: the nonlinear line open loop, as CSV or JSON;
//! `cefas simulate steady` and `cefas simulate experiment N`: the dynamic line (`cefas_thesis::study::experiments`).

use std::fmt::Write as _;
use std::path::PathBuf;

use cefas_plant::open_loop::LINE_RECORD_COLUMNS;
use cefas_plant::open_loop::{open_loop_samples, parse_voltage_profile, run_line_open_loop, LineRecord};
use cefas_plant::Line;
use serde_json::json;

use crate::common::{input_error, jf, load_params, out_str, CommonArgs};
use cefas_thesis::study::experiments as ex;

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

fn steady(a: SteadyArgs) -> anyhow::Result<()> {
    let p = ex::dynamic_params(a.common.config.as_deref())?;
    let req = ex::SteadyRequest::new(a.draft_m, a.roll_speed_rpm, a.heating_power_w);
    out_str(&ex::json_text(
        &ex::steady_json(&ex::steady_point(p, &req)?),
        a.common.json,
    ));
    Ok(())
}

fn experiment(a: ExperimentArgs) -> anyhow::Result<()> {
    let p = ex::dynamic_params(a.common.config.as_deref())?;
    let mut d = ex::ExperimentDesign::new(a.n);
    (d.duration_s, d.seed) = (a.duration, a.seed);
    let r = ex::run_experiment(p, &d)?;
    let files = a.out.as_ref().map_or(Ok(vec![]), |dir| ex::write_files(&r, dir))?;
    let s = r.summary();
    if a.common.json {
        let mut v = cefas_lti::export::to_json_value(&s)?;
        v["files"] = json!(files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>());
        out_str(&format!("{v:#}\n"));
    } else if a.out.is_some() {
        out_str(&s.text(&files));
    } else {
        let mut buf = Vec::new();
        ex::write_csv(&r, &mut buf)?;
        out_str(&String::from_utf8(buf)?);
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

fn line(a: SimulateLineArgs) -> anyhow::Result<()> {
    let mut p = load_params(&a.common, &a.params, &a.preset)?;
    if let Some(x0) = a.initial_position {
        p.line.initial_position_m = x0;
    }
    if let Some(v) = a.step.filter(|v| !v.is_finite()) {
        return Err(input_error(format!("--step must be a finite voltage, got {v}")));
    }
    let profile = match (&a.step, &a.voltage_profile) {
        (Some(v), None) => vec![(0.0, *v)],
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| input_error(format!("cannot read voltage profile {}: {e}", path.display())))?;
            parse_voltage_profile(&text, &path.display().to_string()).map_err(input_error)?
        }
        _ => return Err(input_error("give --step V or --voltage-profile FILE")),
    };
    let duration = a
        .duration
        .unwrap_or(a.step.map_or(profile[profile.len() - 1].0 + a.ts, |_| 5.0));
    let n = open_loop_samples(&p, a.ts, duration).map_err(input_error)?;
    let mut l = Line::new(&p).map_err(|e| input_error(e.to_string()))?;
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
        out_str(&format!("{v:#}\n"));
        return Ok(());
    }
    let mut text = format!("{}\n", cols.join(","));
    for r in &rows {
        let _ = writeln!(text, "{}", r.map(|v| format!("{v:.9e}")).join(","));
    }
    out_str(&text);
    Ok(())
}

/// Runs `cefas simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    match args.what {
        SimulateWhat::Line(a) => line(a),
        SimulateWhat::Steady(a) => steady(a),
        SimulateWhat::Experiment(a) => experiment(a),
    }
}
