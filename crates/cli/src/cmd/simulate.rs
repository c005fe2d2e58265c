//! `cefas simulate line --step V | --voltage-profile FILE`: the nonlinear line open loop, as CSV or JSON.

use std::path::PathBuf;

use cefas_plant::open_loop::{run_line_open_loop, LineRecord, LINE_RECORD_COLUMNS};
use cefas_plant::Line;
use serde_json::json;

use crate::common::load_params;
use crate::common::{input_error, jf, print_json, CommonArgs};

/// Arguments of `cefas simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Debug, clap::Subcommand)]
enum What {
    /// Voltage -> actuator -> gap -> rolling -> pressure, with the supply and stroke limits.
    Line(LineArgs),
}

/// Arguments of `cefas simulate line`.
#[derive(Debug, clap::Args)]
pub struct LineArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Plant parameter file (TOML); defaults are thesis tables 3.1 and 3.2.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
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
    let text = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("cannot read voltage profile {}: {e}", path.display())))?;
    let mut rows = vec![];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        if f.len() != 2 {
            return Err(input_error(format!(
                "{}:{}: expected `time_s,voltage_v`, got `{line}`",
                path.display(),
                i + 1
            )));
        }
        match (f[0].parse::<f64>(), f[1].parse::<f64>()) {
            (Ok(t), Ok(v)) if t.is_finite() && v.is_finite() => {
                if let Some(&(tp, _)) = rows.last() {
                    if t < tp {
                        return Err(input_error(format!(
                            "{}:{}: time {t} goes backwards (previous {tp})",
                            path.display(),
                            i + 1
                        )));
                    }
                }
                rows.push((t, v));
            }
            _ if rows.is_empty() && i == 0 => continue, // header
            _ => {
                return Err(input_error(format!(
                    "{}:{}: not two finite numbers: `{line}`",
                    path.display(),
                    i + 1
                )));
            }
        }
    }
    if rows.is_empty() {
        return Err(input_error(format!("{}: no samples", path.display())));
    }
    Ok(rows)
}

fn line(a: LineArgs) -> anyhow::Result<()> {
    let mut p = load_params(&a.common, &a.params)?;
    if let Some(x0) = a.initial_position {
        p.line.initial_position_m = x0;
    }
    if !(a.ts.is_finite() && a.ts > 0.0) {
        return Err(input_error(format!("--ts must be positive, got {}", a.ts)));
    }
    let profile = match (&a.step, &a.voltage_profile) {
        (Some(v), None) => vec![(0.0, *v)],
        (None, Some(path)) => read_profile(path)?,
        _ => return Err(input_error("give --step V or --voltage-profile FILE")),
    };
    let duration = a.duration.unwrap_or(if a.step.is_some() {
        5.0
    } else {
        profile.last().unwrap().0 + a.ts
    });
    if !(duration.is_finite() && duration > 0.0) {
        return Err(input_error(format!("--duration must be positive, got {duration}")));
    }
    let samples = duration / a.ts;
    if samples > cefas_control::sim::MAX_SAMPLES as f64 {
        return Err(input_error(format!(
            "--duration / --ts = {samples:.3e} samples: more than the limit {:e}",
            cefas_control::sim::MAX_SAMPLES as f64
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
        print_json(&json!({
            "output": name,
            "output_gain": jf(p.line.output_gain),
            "ts": jf(a.ts),
            "samples": rows.len(),
            "stopped": stopped,
            "trajectory": cols_json,
        }));
        return Ok(());
    }
    println!("{}", cols.join(","));
    for r in &rows {
        println!("{}", r.iter().map(|v| format!("{v:.9e}")).collect::<Vec<_>>().join(","));
    }
    Ok(())
}

/// Runs `cefas simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Line(a) => line(a),
    }
}
