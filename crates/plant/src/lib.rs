//! # cefas-plant: the CEFAS line's first-principles models and the thesis' identified models
//!
//! - [`params`]: TOML parameters with units in the key names, defaults from thesis tables 3.1 and 3.2;
//! - [`rolling`]: the static hot-rolling (friction hill) model;
//! - [`actuator`]: the 7-state and 5-state linear actuator, simulated exactly with supply and stroke limits;
//! - [`line`]: actuator + gap + rolling coupled as one [`cefas_lti::Plant`];
//! - [`linearize`]: trim and Jacobian linearization of the line;
//! - [`structure`]: naive and scaled rank tests and per-mode PBH tests;
//! - [`catalog`]: tf051, tf71, tf21_sys and tf71_LA;
//! - [`dynamic`]: the dynamic (thermo-electro-mechanical, two-way coupled) CEFAS line as a MIMO plant;
//! - [`registry`]: every built-in plant once (name, builder, linear model, units, time scale).
//!
//! The physics, the equations and every deviation from the thesis are in `docs/model.md`.
#![doc = include_str!("../README.md")]

pub mod actuator;
pub mod catalog;
pub mod dynamic;
pub mod error;
pub mod line;
pub mod linearize;
pub mod open_loop;
pub mod params;
pub mod registry;
pub mod rolling;
pub mod structure;

pub use actuator::{Actuator, ActuatorPlant, StopMode};
pub use dynamic::{DynamicLine, DynamicLineParams};
pub use error::{PlantError, Result};
pub use line::Line;
pub use params::{ActuatorModelKind, ActuatorParams, Coupling, LineOutput, LineParams, PlantParams, RollingParams};
pub use rolling::{RollingModel, RollingState};
