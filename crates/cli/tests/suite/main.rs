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
