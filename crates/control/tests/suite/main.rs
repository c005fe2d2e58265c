//! The integration tests of `cefas-control`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod kalman;
mod lqg;
mod lqr;
mod metrics;
mod mimo;
mod mimo_alloc;
mod mimo_line;
mod mpc;
mod pid;
mod pidtune;
mod schedule;
mod sim;
