//! `cefas compare`: every controller on every thesis plant, table 5.2's columns side by side
//! (`cefas_thesis::study::table_5_2`).
//!
//! Plants: the line linearized at a trim pressure (LTI closed loop) and the nonlinear line (sampled PID with the
//! ±10 V supply limit and the stroke end stops, a step of `--step-percent` of the trim pressure), and the
//! identified models tf71, tf051, tf21_sys (voltage -> Pa, as printed; the thesis' gains are for these units).
//! Controllers: the thesis' table 5.2 gains (parallel form, `Tf = 1/N`) and cefas' `pidtune` (phase margin 60
//! degrees). The line's output here is in MPa (cefas-plant's default gain 1e-6), so the thesis' line gains,
//! which act on Pa, are multiplied by 1e6.

use cefas_thesis::documents::table_5_2_json;
use cefas_thesis::study::table_5_2::{rows, table, TABLE_KEYS};
use serde::Deserialize;

use crate::common::{input_error, print_json, read_config, CommonArgs};

/// Smallest controller sample time on the nonlinear line: its 3 s step run takes at most 3e5 samples.
pub const MIN_TS: f64 = 1e-5;

/// Arguments of `cefas compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Output format: markdown, csv or json (`--json` is the same as `--format json`).
    #[arg(long)]
    format: Option<String>,
    /// Trim mean roll pressure of the line in MPa.
    #[arg(long)]
    pressure: Option<f64>,
    /// Reference step on the nonlinear line, percent of the trim pressure.
    #[arg(long)]
    step_percent: Option<f64>,
    /// Controller sample time on the nonlinear line (s).
    #[arg(long)]
    ts: Option<f64>,
    #[command(flatten)]
    common: CommonArgs,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CompareConfig {
    format: Option<String>,
    pressure: Option<f64>,
    step_percent: Option<f64>,
    ts: Option<f64>,
}

/// Runs `cefas compare`.
pub fn run(args: CompareArgs) -> anyhow::Result<()> {
    let cfg: CompareConfig = match &args.common.config {
        Some(p) => read_config(p)?,
        None => CompareConfig::default(),
    };
    let format = if args.common.json {
        "json".to_string()
    } else {
        args.format.or(cfg.format).unwrap_or_else(|| "markdown".into())
    };
    if !["markdown", "csv", "json"].contains(&format.as_str()) {
        return Err(input_error(format!(
            "--format: unknown `{format}` (markdown, csv, json)"
        )));
    }
    let p0 = args.pressure.or(cfg.pressure).unwrap_or(50.0);
    let sp = args.step_percent.or(cfg.step_percent).unwrap_or(10.0);
    let ts = args.ts.or(cfg.ts).unwrap_or(1e-3);
    if !(p0.is_finite() && p0 > 0.0) {
        return Err(input_error(format!("--pressure: must be positive, got {p0}")));
    }
    if !(sp.is_finite() && sp != 0.0 && sp > -100.0 && sp <= 100.0) {
        return Err(input_error(format!(
            "--step-percent: must be nonzero, above -100 and at most 100 (the reference stays a positive pressure), got {sp}"
        )));
    }
    if !(ts.is_finite() && (MIN_TS..=1.0).contains(&ts)) {
        return Err(input_error(format!(
            "--ts: must be within {MIN_TS}..=1 s (the nonlinear line runs 3 s at it), got {ts}"
        )));
    }
    let rows = rows(p0, sp, ts)?;
    match format.as_str() {
        "json" => print_json(&table_5_2_json(&rows)),
        "csv" => crate::common::out_str(&table(&rows).to_csv(Some(&TABLE_KEYS))?),
        _ => {
            let mut t = table(&rows);
            t.header = [
                "Model",
                "Controller",
                "Kp",
                "Ki",
                "Kd",
                "N",
                "Rise time (s)",
                "Settling time (s)",
                "Overshoot (%)",
                "PM (deg)",
                "Closed-loop stability",
                "Note",
            ]
            .map(String::from)
            .to_vec();
            crate::common::out_str(&t.to_markdown());
        }
    }
    Ok(())
}
