//! The report's sections, one file per group of thesis chapters; each section is a function
//! `fn(&Ctx) -> Result<Outcome>` callable without the binary.

pub mod control;
pub mod dynamic_line;
pub mod identification;
pub mod line_control;
pub mod models;
pub mod rl_plants;
pub mod thesis_review;
