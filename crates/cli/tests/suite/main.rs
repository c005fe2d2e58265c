//! The integration tests of `cefas-cli`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod control_line;
mod evaluate_report_agree;
mod hardening;
mod identify_mimo_cli;
mod lti_cli;
mod pid_cli;
mod plant_cli;
mod plot_cli;
mod preset_cli;
mod reproduce;
mod riccati_cli;
mod rl_cli;
mod simulate_dynamic;
mod sysid_cli;

use std::process::Command;

/// The `cefas` binary under test, as a `Command` to add arguments to.
pub fn cefas_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cefas"))
}

/// Runs the `cefas` binary with `args`: (exit code, or -1 when killed by a signal; stdout; stderr).
pub fn run_cefas(args: &[&str]) -> (i32, String, String) {
    let out = cefas_command().args(args).output().expect("run cefas");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
