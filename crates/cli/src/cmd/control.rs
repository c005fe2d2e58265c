//! `cefas control line --controller pid|lqg|mpc|rl --scenario NAME [--config FILE] [--params FILE] [--json]`: a
//! closed loop on the dynamic line (`cefas_thesis::study::line_control`, its parameters from `--params`);
//! `--config` is a TOML file over the study's settings
//! (`[rl] policy = DIR` loads what `cefas train --plant dynamic_line_pressure` wrote, `[rl] episodes = N` trains
//! in place; neither: a few episodes in place; the JSON's `rl` says which).

use anyhow::Result;
use cefas_thesis::study::experiments::dynamic_params;
use cefas_thesis::study::line_control::{run_line_control, LineControlConfig, LineController, LineScenario};

use crate::common::{out_str, print_json, CommonArgs};

/// Arguments of `cefas control`.
#[derive(Debug, clap::Args)]
pub struct ControlArgs {
    #[command(subcommand)]
    what: ControlWhat,
}

#[derive(Debug, clap::Subcommand)]
enum ControlWhat {
    /// Pressure and gap temperature together on the dynamic line: PID + decoupler, MIMO LQG, MPC or RL.
    Line(ControlLineArgs),
}

/// Arguments of `cefas control line`.
#[derive(Debug, clap::Args)]
pub struct ControlLineArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// pid, lqg, mpc or rl (a DDPG pressure policy, `[rl]` of --config, with the PID's temperature loop).
    #[arg(long)]
    controller: String,
    /// pressure-step, temperature-step, thickness-step, friction-step or speed-ramp.
    #[arg(long)]
    scenario: String,
    /// The dynamic line's parameters (TOML, as `cefas simulate line --config`); default: the built-in line.
    #[arg(long, value_name = "FILE")]
    params: Option<std::path::PathBuf>,
}

/// Runs `cefas control line`; the JSON is the run without its trajectories.
pub fn run(args: ControlArgs) -> Result<()> {
    let ControlWhat::Line(a) = args.what;
    let (c, s) = (LineController::parse(&a.controller)?, LineScenario::parse(&a.scenario)?);
    let cfg = LineControlConfig::load(a.common.config.as_deref())?;
    let r = run_line_control(dynamic_params(a.params.as_deref())?, &cfg, c, s)?;
    let mut v = serde_json::to_value(&r)?;
    v.as_object_mut().map(|o| o.remove("trajectory"));
    match a.common.json {
        true => print_json(&v),
        false => out_str(&r.text()),
    }
    Ok(())
}
