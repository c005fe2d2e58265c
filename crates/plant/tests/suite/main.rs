//! The integration tests of `cefas-plant`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod actuator;
mod catalog;
mod dynamic_densification;
mod dynamic_electrical;
mod dynamic_flow_stress;
mod dynamic_linearize;
mod dynamic_mechanics;
mod dynamic_params;
mod dynamic_run;
mod dynamic_steady;
mod dynamic_thermal;
mod line;
mod linearize;
mod params;
mod preset;
mod rolling;
