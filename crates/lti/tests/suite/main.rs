//! The integration tests of `cefas-lti`, one module per file, mirroring `src/` (one test binary
//! per crate: each binary links the whole dependency graph, so one binary instead of one per file
//! keeps CI's link time down). Run one module with `cargo test --workspace --test suite MODULE::`.

mod analysis;
mod balance;
mod care;
mod common;
mod connect;
mod convert;
mod dare;
mod discretize;
mod margins;
mod matrix_eq;
mod model_file;
mod poly;
mod proptest_discretize;
mod proptests;
mod response_freq;
mod response_time;
mod rlocus;
mod scale;
mod ss;
mod stepinfo;
mod system;
mod tf;
mod zpk;
