//! The integration tests of `cefas-thesis`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod document;
mod dynamic_experiments;
mod figure;
mod line_control;
mod line_control_bound;
mod long_training;
mod model_figures;
mod scenario_fuzz;
mod table_5_2;
mod thesis_review;
mod user_data;
