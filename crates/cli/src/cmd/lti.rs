//! `cefas lti`: analysis and responses of a model file.
//!
//! - `cefas lti analyze MODEL.json`: JSON with `poles`, `zeros` (`[re, im]` pairs), `dc_gain`, `stable`,
//!   `controllable`, `observable`, `ctrb_rank`, `obsv_rank`, and for SISO models `step_info` (`rise_time`,
//!   `settling_time`, `settling_min`, `settling_max`, `overshoot`, `undershoot`, `peak`, `peak_time`) and
//!   `margins` (`gain_margin` as a ratio, `gm_frequency`, `phase_margin` in degrees, `pm_frequency`).
//!   Non-finite values are `"inf"`, `"-inf"`, `"nan"`; a part that could not be computed is `{"error": ...}`
//!   and `methods` names how each part was computed (`cefas_lti::export::analysis_json`).
//! - `cefas lti step|impulse MODEL.json [--t-final T] [--dt DT] [--csv]`: the response (JSON
//!   `{"t": [...], "y": [[[...]]], "diverged": false}` with `y[output][input][k]`, or CSV with one column per
//!   channel); an unstable response that overflows says where (`diverged`, and a warning on stderr).
//! - `cefas lti bode MODEL.json [--w-min W] [--w-max W] [--points N] [--csv]`: magnitude (absolute and dB)
//!   and unwrapped phase per channel.
//!
//! A malformed model file is an input error naming the field (exit code 2). `--config FILE` (TOML, keys
//! `t_final`, `dt`, `w_min`, `w_max`, `points`) gives defaults that the flags override.

use std::path::PathBuf;

use cefas_lti::analysis::analyze_model;
use cefas_lti::export::{analysis_json, bode_json, log_grid, time_response_json};
use cefas_lti::export::{write_bode_csv, write_time_response_csv};
use cefas_lti::response::freq::{bode, default_frequencies, default_frequencies_tf};
use cefas_lti::response::time::{impulse, step, time_vector, ResponseKind};
use cefas_lti::Model;
use serde::Deserialize;

use crate::common::{input_error, print_json, read_config, read_model, with_stdout, CommonArgs};

/// Arguments of `cefas lti`.
#[derive(Debug, clap::Args)]
pub struct LtiArgs {
    #[command(subcommand)]
    cmd: LtiCmd,
}

#[derive(Debug, clap::Subcommand)]
enum LtiCmd {
    /// Poles, zeros, DC gain, stability, structure, step characteristics and margins as JSON.
    Analyze(AnalyzeArgs),
    /// Step response (JSON or CSV).
    Step(TimeArgs),
    /// Impulse response (JSON or CSV).
    Impulse(TimeArgs),
    /// Bode magnitude and phase (JSON or CSV).
    Bode(BodeArgs),
}

#[derive(Debug, clap::Args)]
struct AnalyzeArgs {
    /// Model file (`{"tf": {...}, "ts": null}` or `{"ss": {...}, "ts": ...}`).
    model: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
}

#[derive(Debug, clap::Args)]
struct TimeArgs {
    /// Model file.
    model: PathBuf,
    /// Final time in seconds (default: automatic, from the poles).
    #[arg(long, value_name = "T")]
    t_final: Option<f64>,
    /// Time step in seconds (default: automatic; a discrete model uses its sample time).
    #[arg(long, value_name = "DT")]
    dt: Option<f64>,
    /// Print CSV instead of JSON.
    #[arg(long)]
    csv: bool,
    #[command(flatten)]
    common: CommonArgs,
}

#[derive(Debug, clap::Args)]
struct BodeArgs {
    /// Model file.
    model: PathBuf,
    /// Lowest frequency in rad/s (default: a decade below the slowest pole or zero).
    #[arg(long, value_name = "W")]
    w_min: Option<f64>,
    /// Highest frequency in rad/s (default: a decade above the fastest pole or zero).
    #[arg(long, value_name = "W")]
    w_max: Option<f64>,
    /// Number of logarithmically spaced frequencies (default 1000).
    #[arg(long, value_name = "N")]
    points: Option<usize>,
    /// Accepted for symmetry with step/impulse; ignored.
    #[arg(long, value_name = "T", hide = true)]
    t_final: Option<f64>,
    /// Accepted for symmetry with step/impulse; ignored.
    #[arg(long, value_name = "DT", hide = true)]
    dt: Option<f64>,
    /// Print CSV instead of JSON.
    #[arg(long)]
    csv: bool,
    #[command(flatten)]
    common: CommonArgs,
}

/// Defaults from `--config`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct LtiConfig {
    t_final: Option<f64>,
    dt: Option<f64>,
    w_min: Option<f64>,
    w_max: Option<f64>,
    points: Option<usize>,
}

fn config(common: &CommonArgs) -> anyhow::Result<LtiConfig> {
    match &common.config {
        Some(p) => read_config(p),
        None => Ok(LtiConfig::default()),
    }
}

/// Runs `cefas lti`.
pub fn run(args: LtiArgs) -> anyhow::Result<()> {
    match args.cmd {
        LtiCmd::Analyze(a) => analyze(a),
        LtiCmd::Step(a) => time_response(a, ResponseKind::Step),
        LtiCmd::Impulse(a) => time_response(a, ResponseKind::Impulse),
        LtiCmd::Bode(a) => bode_cmd(a),
    }
}

fn lti_err(what: &str, e: cefas_lti::LtiError) -> anyhow::Error {
    anyhow::anyhow!("{what}: {e}")
}

fn analyze(a: AnalyzeArgs) -> anyhow::Result<()> {
    let _ = config(&a.common)?;
    print_json(&analysis_json(&analyze_model(&read_model(&a.model)?)));
    Ok(())
}

fn positive(name: &str, v: Option<f64>) -> anyhow::Result<Option<f64>> {
    if let Some(x) = v {
        if !(x.is_finite() && x > 0.0) {
            return Err(input_error(format!("--{name} must be a positive number, got {x}")));
        }
    }
    Ok(v)
}

fn time_response(a: TimeArgs, kind: ResponseKind) -> anyhow::Result<()> {
    let cfg = config(&a.common)?;
    let model = read_model(&a.model)?;
    let ss = model.to_ss().map_err(|e| lti_err("realization", e))?;
    let t_final = positive("t-final", a.t_final.or(cfg.t_final))?;
    let dt = positive("dt", a.dt.or(cfg.dt))?;
    let t = time_vector(&ss, t_final, dt, kind).map_err(|e| input_error(format!("time grid: {e}")))?;
    let r = match kind {
        ResponseKind::Step => step(&ss, &t, false),
        ResponseKind::Impulse => impulse(&ss, &t, false),
    }
    .map_err(|e| lti_err("response", e))?;
    if let Some(d) = &r.divergence {
        eprintln!("warning: {d}");
    }
    if a.csv {
        with_stdout(|w| write_time_response_csv(&r, w));
    } else {
        let kind = if kind == ResponseKind::Step { "step" } else { "impulse" };
        print_json(&time_response_json(kind, &r));
    }
    Ok(())
}

fn bode_cmd(a: BodeArgs) -> anyhow::Result<()> {
    let cfg = config(&a.common)?;
    let model = read_model(&a.model)?;
    let ss = model.to_ss().map_err(|e| lti_err("realization", e))?;
    let default_w = match &model {
        Model::Tf(tf) => default_frequencies_tf(tf),
        _ => default_frequencies(&ss),
    }
    .map_err(|e| lti_err("frequency grid", e))?;
    let w_min = positive("w-min", a.w_min.or(cfg.w_min))?.unwrap_or(default_w[0]);
    let w_max = positive("w-max", a.w_max.or(cfg.w_max))?.unwrap_or(default_w[default_w.len() - 1]);
    let n = a.points.or(cfg.points).unwrap_or(1000);
    if w_max <= w_min {
        return Err(input_error(format!("--w-max ({w_max}) must exceed --w-min ({w_min})")));
    }
    if !(2..=1_000_000).contains(&n) {
        return Err(input_error(format!("--points must be in 2..=1000000, got {n}")));
    }
    if let Some(ts) = ss.ts() {
        let nyq = std::f64::consts::PI / ts;
        if w_min >= nyq {
            return Err(input_error(format!(
                "--w-min {w_min} is above the Nyquist frequency {nyq}"
            )));
        }
    }
    let w = log_grid(w_min, w_max, n);
    let b = bode(&ss, &w).map_err(|e| lti_err("bode", e))?;
    if a.csv {
        with_stdout(|out| write_bode_csv(&w, &b, out));
    } else {
        print_json(&bode_json(&w, &b));
    }
    Ok(())
}
