//! The integration tests of `cefas-rl`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod adam;
mod common_plants;
mod ddpg;
mod env;
mod evaluate;
mod mlp;
mod noise;
mod replay;
mod train;
