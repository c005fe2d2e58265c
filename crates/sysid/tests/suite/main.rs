//! The integration tests of `cefas-sysid`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod arx;
mod common;
mod compare;
mod data;
mod input;
mod mimo;
mod n4sid;
mod preprocess;
mod sweep;
mod tfest;
