//! `cefas pid`: automatic PID tuning (`tune`) and evaluation of given gains (`eval`) on a model file.

use std::path::PathBuf;

use anyhow::Context;
use cefas_control::pidtune::{self, TuneResult};
use cefas_control::pidtune_report::{eval_json, loop_step_info, tune_by_method, tune_json};
use cefas_control::{PidGains, PidType, TuneOptions};
use cefas_lti::Tf;
use serde::Deserialize;

use crate::common::{input_error, print_json, read_config, read_model, CommonArgs};

/// Arguments of `cefas pid`.
#[derive(Debug, clap::Args)]
pub struct PidArgs {
    #[command(subcommand)]
    cmd: PidCmd,
}

#[derive(Debug, clap::Subcommand)]
enum PidCmd {
    /// Tune a P/I/PI/PD/PID/PIDF controller for a SISO continuous-time model.
    Tune(TuneArgs),
    /// Evaluate given parallel-form gains: closed-loop stability, step information, margins.
    Eval(EvalArgs),
}

/// `cefas pid tune` arguments.
#[derive(Debug, clap::Args)]
struct TuneArgs {
    /// Model file (JSON, `{"tf": {...}}` or `{"ss": {...}}`).
    model: PathBuf,
    /// Controller type: p, i, pi, pd, pid, pidf.
    #[arg(long = "type", value_name = "TYPE")]
    kind: Option<String>,
    /// Target phase margin in degrees (default 60).
    #[arg(long)]
    phase_margin: Option<f64>,
    /// Fixed crossover frequency in rad/s (default: chosen automatically).
    #[arg(long)]
    crossover: Option<f64>,
    /// Tuning method: pidtune (phase margin at crossover), migo (max Ki s.t. Ms <= --ms-max), simc.
    #[arg(long)]
    method: Option<String>,
    /// Peak-sensitivity bound (pidtune default 2.0, migo default 1.4).
    #[arg(long)]
    ms_max: Option<f64>,
    #[command(flatten)]
    common: CommonArgs,
}

/// `cefas pid eval` arguments.
#[derive(Debug, clap::Args)]
struct EvalArgs {
    /// Model file (JSON).
    model: PathBuf,
    /// Proportional gain.
    #[arg(long, allow_hyphen_values = true)]
    kp: Option<f64>,
    /// Integral gain.
    #[arg(long, allow_hyphen_values = true)]
    ki: Option<f64>,
    /// Derivative gain.
    #[arg(long, allow_hyphen_values = true)]
    kd: Option<f64>,
    /// Derivative filter coefficient N (Tf = 1/N; 0: no filter, allowed only with kd = 0).
    #[arg(long)]
    n: Option<f64>,
    #[command(flatten)]
    common: CommonArgs,
}

/// TOML keys of `cefas pid tune --config`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct TuneConfig {
    #[serde(rename = "type")]
    kind: Option<String>,
    phase_margin: Option<f64>,
    crossover: Option<f64>,
    method: Option<String>,
    ms_max: Option<f64>,
    filter_divisor: Option<f64>,
}

/// TOML keys of `cefas pid eval --config`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PidEvalConfig {
    kp: Option<f64>,
    ki: Option<f64>,
    kd: Option<f64>,
    n: Option<f64>,
}

/// Runs `cefas pid`.
pub fn run(args: PidArgs) -> anyhow::Result<()> {
    match args.cmd {
        PidCmd::Tune(a) => tune(a),
        PidCmd::Eval(a) => eval(a),
    }
}

/// The SISO continuous-time transfer function of a model file (input error otherwise).
fn siso_tf(path: &std::path::Path) -> anyhow::Result<Tf> {
    let m = read_model(path)?;
    if !m.is_siso() {
        return Err(input_error(format!(
            "{}: PID tuning needs a SISO model",
            path.display()
        )));
    }
    if !m.domain().is_continuous() {
        return Err(input_error(format!(
            "{}: PID tuning needs a continuous-time model",
            path.display()
        )));
    }
    m.to_tf().map_err(|e| input_error(format!("{}: {e}", path.display())))
}

fn tune(a: TuneArgs) -> anyhow::Result<()> {
    let cfg: TuneConfig = match &a.common.config {
        Some(p) => read_config(p)?,
        None => TuneConfig::default(),
    };
    let plant = siso_tf(&a.model)?;
    let kind_s = a.kind.or(cfg.kind).unwrap_or_else(|| "pidf".into());
    let kind = PidType::parse(&kind_s).map_err(|e| input_error(format!("--type: {e}")))?;
    let method = a.method.or(cfg.method).unwrap_or_else(|| "pidtune".into());
    let mut opts = TuneOptions::default();
    if let Some(pm) = a.phase_margin.or(cfg.phase_margin) {
        opts.phase_margin = pm;
    }
    opts.crossover = a.crossover.or(cfg.crossover);
    if let Some(n) = cfg.filter_divisor {
        opts.filter_divisor = n;
    }
    let ms_max = a.ms_max.or(cfg.ms_max);
    if let Some(m) = ms_max {
        opts.ms_max = m;
    }
    let result: TuneResult = tune_by_method(&plant, kind, &method, &opts, ms_max)
        .map_err(|e| match e {
            cefas_control::ControlError::InvalidParameter { .. } => input_error(e.to_string()),
            other => anyhow::Error::new(other),
        })
        .context("tuning failed")?;
    let (g, r) = (result.gains, &result.report);
    if a.common.json {
        print_json(&tune_json(&plant, &method, &result));
    } else {
        outln!("{} controller ({method}) for {}", kind.name(), a.model.display());
        outln!("kp            {:.6e}", g.kp);
        outln!("ki            {:.6e}", g.ki);
        outln!("kd            {:.6e}", g.kd);
        outln!("tf            {:.6e}", g.tf);
        outln!("crossover     {:.6e} rad/s", r.crossover);
        outln!("phase_margin  {:.3} deg", r.phase_margin);
        outln!(
            "gain_margin   {:.4e} ({:.2} dB)",
            r.gain_margin,
            20.0 * r.gain_margin.log10()
        );
        outln!("ms            {:.4}", r.ms);
        outln!("stable        {}", r.stable);
        if let Some(s) = loop_step_info(&plant, &g) {
            outln!(
                "step          rise {:.4e} s, settling {:.4e} s, overshoot {:.2} %",
                s.rise_time,
                s.settling_time,
                s.overshoot
            );
        }
        for n in &result.notes {
            outln!("note: {n}");
        }
    }
    Ok(())
}

fn eval(a: EvalArgs) -> anyhow::Result<()> {
    let cfg: PidEvalConfig = match &a.common.config {
        Some(p) => read_config(p)?,
        None => PidEvalConfig::default(),
    };
    let plant = siso_tf(&a.model)?;
    let kp = a.kp.or(cfg.kp).unwrap_or(0.0);
    let ki = a.ki.or(cfg.ki).unwrap_or(0.0);
    let kd = a.kd.or(cfg.kd).unwrap_or(0.0);
    let n = a.n.or(cfg.n).unwrap_or(if kd == 0.0 { 0.0 } else { 100.0 });
    if let Some((k, v)) = [("--kp", kp), ("--ki", ki), ("--kd", kd)]
        .into_iter()
        .find(|(_, v)| v.abs() > 1e100)
    {
        return Err(input_error(format!(
            "{k} {v:e}: at most 1e100 in magnitude (the loop's coefficients overflow)"
        )));
    }
    let g = PidGains::with_n(kp, ki, kd, n).map_err(|e| input_error(e.to_string()))?;
    let rep = pidtune::analyze_loop(&plant, &g).map_err(|e| input_error(e.to_string()))?;
    let si = loop_step_info(&plant, &g);
    if a.common.json {
        print_json(&eval_json(&plant, &g, &rep));
    } else {
        outln!("stable        {}", rep.stable);
        match si {
            Some(s) => outln!(
                "step_info     rise {:.4e} s, settling {:.4e} s, overshoot {:.2} %, peak {:.4} at {:.4e} s",
                s.rise_time,
                s.settling_time,
                s.overshoot,
                s.peak,
                s.peak_time
            ),
            None => outln!(
                "step_info     none (closed loop unstable: {} RHP poles)",
                rep.closed_loop_rhp_poles
            ),
        }
        outln!(
            "margins       gm {:.4e} ({:.2} dB) at {:.4e} rad/s, pm {:.3} deg at {:.4e} rad/s, Ms {:.4}",
            rep.gain_margin,
            20.0 * rep.gain_margin.log10(),
            rep.gain_margin_freq,
            rep.phase_margin,
            rep.crossover,
            rep.ms
        );
    }
    Ok(())
}
