//! `cefas lti`: analysis and responses of a model file.
//!
//! - `cefas lti analyze MODEL.json`: JSON with `poles`, `zeros` (`[re, im]` pairs), `dc_gain`, `stable`,
//!   `controllable`, `observable`, `ctrb_rank`, `obsv_rank`, and for SISO models `step_info` (`rise_time`,
//!   `settling_time`, `settling_min`, `settling_max`, `overshoot`, `undershoot`, `peak`, `peak_time`) and
//!   `margins` (`gain_margin` as a ratio, `gm_frequency`, `phase_margin` in degrees, `pm_frequency`).
//!   Non-finite values are `null`.
//! - `cefas lti step|impulse MODEL.json [--t-final T] [--dt DT] [--csv]`: the response (JSON
//!   `{"t": [...], "y": [[[...]]]}` with `y[output][input][k]`, or CSV with one column per channel).
//! - `cefas lti bode MODEL.json [--w-min W] [--w-max W] [--points N] [--csv]`: magnitude (absolute and dB)
//!   and unwrapped phase per channel.
//!
//! A malformed model file is an input error naming the field (exit code 2). `--config FILE` (TOML, keys
//! `t_final`, `dt`, `w_min`, `w_max`, `points`) gives defaults that the flags override.

use std::path::PathBuf;

use cefas_lti::analysis;
use cefas_lti::response::freq::{bode, default_frequencies, default_frequencies_tf};
use cefas_lti::response::margins::{margins, margins_tf, Margins};
use cefas_lti::response::stepinfo::{stepinfo, stepinfo_tf, StepInfo, StepInfoOptions};
use cefas_lti::response::time::{impulse, step, time_vector, ResponseKind};
use cefas_lti::{Model, Ss};
use serde::Deserialize;
use serde_json::{json, Value};

use crate::common::{input_error, jc, jf, print_json, read_config, read_model, CommonArgs};

/// Arguments of `cefas lti`.
#[derive(Debug, clap::Args)]
pub struct Args {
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
pub fn run(args: Args) -> anyhow::Result<()> {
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

fn step_info_json(si: &StepInfo) -> Value {
    json!({
        "rise_time": jf(si.rise_time),
        "settling_time": jf(si.settling_time),
        "settling_min": jf(si.settling_min),
        "settling_max": jf(si.settling_max),
        "overshoot": jf(si.overshoot),
        "undershoot": jf(si.undershoot),
        "peak": jf(si.peak),
        "peak_time": jf(si.peak_time),
    })
}

fn margins_json(m: &Margins) -> Value {
    json!({
        "gain_margin": jf(m.gain_margin),
        "gm_frequency": jf(m.gm_frequency),
        "phase_margin": jf(m.phase_margin),
        "pm_frequency": jf(m.pm_frequency),
    })
}

/// The analysis document of a model (what `cefas lti analyze` prints).
pub fn analyze_value(model: &Model) -> anyhow::Result<Value> {
    let ss: Ss = model.to_ss().map_err(|e| lti_err("realization", e))?;
    let (poles, zeros, dc, stable) = match model {
        Model::Tf(tf) => (
            tf.poles().map_err(|e| lti_err("poles", e))?,
            tf.zeros().map_err(|e| lti_err("zeros", e))?,
            json!(jf(tf.dc_gain())),
            tf.is_stable().map_err(|e| lti_err("stability", e))?,
        ),
        _ => {
            let g = analysis::dc_gain(&ss).map_err(|e| lti_err("dc gain", e))?;
            let dc = if ss.is_siso() {
                jf(g[(0, 0)])
            } else {
                Value::Array(
                    (0..g.nrows())
                        .map(|i| Value::Array((0..g.ncols()).map(|j| jf(g[(i, j)])).collect()))
                        .collect(),
                )
            };
            (
                ss.poles().map_err(|e| lti_err("poles", e))?,
                analysis::zeros(&ss).map_err(|e| lti_err("zeros", e))?,
                dc,
                ss.is_stable().map_err(|e| lti_err("stability", e))?,
            )
        }
    };
    let cr = analysis::ctrb_rank(&ss, None).map_err(|e| lti_err("controllability rank", e))?;
    let or = analysis::obsv_rank(&ss, None).map_err(|e| lti_err("observability rank", e))?;
    let controllable = analysis::is_controllable(&ss).map_err(|e| lti_err("PBH controllability", e))?;
    let observable = analysis::is_observable(&ss).map_err(|e| lti_err("PBH observability", e))?;
    let mut out = json!({
        "poles": jc(&poles),
        "zeros": jc(&zeros),
        "dc_gain": dc,
        "stable": stable,
        "controllable": controllable,
        "observable": observable,
        "ctrb_rank": cr.rank,
        "obsv_rank": or.rank,
        "n_states": ss.n_states(),
        "n_inputs": ss.n_inputs(),
        "n_outputs": ss.n_outputs(),
        "ts": model.domain().ts(),
    });
    if ss.is_siso() {
        let opts = StepInfoOptions::default();
        let (si, m) = match model {
            Model::Tf(tf) => (
                stepinfo_tf(tf, &opts).map_err(|e| lti_err("stepinfo", e))?,
                margins_tf(tf).map_err(|e| lti_err("margins", e))?,
            ),
            _ => (
                stepinfo(&ss, &opts).map_err(|e| lti_err("stepinfo", e))?[0][0],
                margins(&ss).map_err(|e| lti_err("margins", e))?,
            ),
        };
        out["step_info"] = step_info_json(&si);
        out["margins"] = margins_json(&m);
    }
    Ok(out)
}

fn analyze(a: AnalyzeArgs) -> anyhow::Result<()> {
    let _ = config(&a.common)?;
    let model = read_model(&a.model)?;
    print_json(&analyze_value(&model)?);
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
    if a.csv {
        let mut header = vec!["t".to_string()];
        for i in 0..ss.n_outputs() {
            for j in 0..ss.n_inputs() {
                header.push(format!("y{i}_u{j}"));
            }
        }
        println!("{}", header.join(","));
        for k in 0..t.len() {
            let mut row = vec![format!("{}", t[k])];
            for i in 0..ss.n_outputs() {
                for j in 0..ss.n_inputs() {
                    row.push(format!("{}", r.y[i][j][k]));
                }
            }
            println!("{}", row.join(","));
        }
    } else {
        let y: Vec<Value> =
            r.y.iter()
                .map(|row| {
                    Value::Array(
                        row.iter()
                            .map(|s| Value::Array(s.iter().map(|v| jf(*v)).collect()))
                            .collect(),
                    )
                })
                .collect();
        print_json(&json!({
            "kind": if kind == ResponseKind::Step { "step" } else { "impulse" },
            "t": t.iter().map(|v| jf(*v)).collect::<Vec<_>>(),
            "y": y,
            "n_outputs": ss.n_outputs(),
            "n_inputs": ss.n_inputs(),
        }));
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
    let (lo, hi) = (w_min.log10(), w_max.log10());
    let w: Vec<f64> = (0..n)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (n - 1) as f64))
        .collect();
    let b = bode(&ss, &w).map_err(|e| lti_err("bode", e))?;
    if a.csv {
        let mut header = vec!["w".to_string()];
        for i in 0..ss.n_outputs() {
            for j in 0..ss.n_inputs() {
                header.push(format!("mag_y{i}_u{j}"));
                header.push(format!("phase_deg_y{i}_u{j}"));
            }
        }
        println!("{}", header.join(","));
        for k in 0..w.len() {
            let mut row = vec![format!("{}", w[k])];
            for bi in &b {
                for bij in bi {
                    row.push(format!("{}", bij.mag[k]));
                    row.push(format!("{}", bij.phase_deg[k]));
                }
            }
            println!("{}", row.join(","));
        }
    } else {
        let mut channels = vec![];
        for (i, bi) in b.iter().enumerate() {
            for (j, bij) in bi.iter().enumerate() {
                channels.push(json!({
                    "output": i,
                    "input": j,
                    "mag": bij.mag.iter().map(|v| jf(*v)).collect::<Vec<_>>(),
                    "mag_db": bij.mag.iter().map(|v| jf(20.0 * v.log10())).collect::<Vec<_>>(),
                    "phase_deg": bij.phase_deg.iter().map(|v| jf(*v)).collect::<Vec<_>>(),
                }));
            }
        }
        print_json(&json!({"w": w, "channels": channels}));
    }
    Ok(())
}
