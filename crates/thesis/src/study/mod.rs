//! The thesis' study: which plants, which controllers with which weights, which references, the thesis' printed
//! numbers, and table 5.2 side by side. Library crates below know no thesis names; they live here.
//!
//! - [`plants`]: the study's plants (from `cefas_plant::registry`), their loop settings and `cefas train`'s
//!   configuration;
//! - [`presets`]: per-plant RL environment, agent and training defaults;
//! - [`controllers`]: the PID, the tracking LQG (with per-plant weights) and the policy compared on each plant;
//! - [`evaluate`]: the comparison behind `cefas evaluate` and the report;
//! - [`table_5_2`]: table 5.2's gains beside `pidtune` on every plant (`cefas compare`);
//! - [`experiments`]: table 3.3's experiments 1-4 on the dynamic line, and its steady state;
//! - [`thesis_values`]: the printed numbers.

pub mod controllers;
pub mod evaluate;
pub mod experiments;
pub mod line_control;
pub mod plants;
pub mod presets;
pub mod table_5_2;
pub mod thesis_values;
