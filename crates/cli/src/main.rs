//! `cefas`: model, analyze, identify and control a continuous electric-field-assisted sintering line, and
//! reproduce the thesis it comes from as one HTML report.

#[macro_use]
mod common;
mod cmd;

use clap::{Parser, Subcommand};

/// cefas: modeling, identification and control of a CEFAS line, from physics to a controller you can trust.
#[derive(Debug, Parser)]
#[command(name = "cefas", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once per run; boxing the larger argument structs would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
enum Command {
    /// LTI analysis of a model file: poles, zeros, structure, step/impulse/Bode responses.
    Lti(cmd::lti::LtiArgs),
    /// Solve a continuous (care) or discrete (dare) algebraic Riccati equation from a JSON problem.
    Riccati(cmd::riccati::RiccatiArgs),
    /// Design LQR, Kalman (lqe), LQG or LQI controllers from a JSON problem.
    Design(cmd::design::DesignArgs),
    /// The plant models: actuator, reduced actuator, hot rolling, the coupled line.
    Model(cmd::model::ModelCmdArgs),
    /// Simulate the nonlinear line open loop.
    Simulate(cmd::simulate::SimulateArgs),
    /// Identify a continuous-time transfer function from measured data (and order sweeps).
    Identify(cmd::identify::IdentifyArgs),
    /// Design an identification input signal (PRBS, RBS, RGS, multisine) and write it to CSV.
    Input(cmd::input::InputArgs),
    /// PID tuning and evaluation.
    Pid(cmd::pid::PidArgs),
    /// Run every controller on every thesis plant and print table 5.2's columns side by side.
    Compare(cmd::compare::CompareArgs),
    /// Train the DDPG (or TD3) agent on a plant.
    Train(cmd::train::TrainArgs),
    /// Evaluate a trained policy beside PID and LQG.
    Evaluate(cmd::evaluate::EvaluateArgs),
    /// Built-in benchmarks.
    Bench(cmd::bench::BenchArgs),
    /// Plot a model's step, Bode, Nyquist, root locus or pole-zero map to SVG/PNG.
    Plot(cmd::plot::PlotArgs),
    /// Reproduce the thesis' figures and tables as an HTML report.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Closed loops on the dynamic line: `cefas control line --controller pid|lqg|mpc --scenario NAME`.
    Control(cmd::control::ControlArgs),
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    let result = match cli.command {
        Command::Lti(a) => cmd::lti::run(a),
        Command::Riccati(a) => cmd::riccati::run(a),
        Command::Design(a) => cmd::design::run(a),
        Command::Model(a) => cmd::model::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Identify(a) => cmd::identify::run(a),
        Command::Input(a) => cmd::input::run(a),
        Command::Pid(a) => cmd::pid::run(a),
        Command::Compare(a) => cmd::compare::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Evaluate(a) => cmd::evaluate::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::Reproduce(a) => cmd::reproduce::run(a),
        Command::Control(a) => cmd::control::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        let input = e.chain().any(|c| c.downcast_ref::<common::InputError>().is_some());
        let code = if input { 2 } else { 1 };
        std::process::exit(code);
    }
}
