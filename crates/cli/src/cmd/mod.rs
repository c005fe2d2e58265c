//! One module per subcommand; each has `Args` (clap) and `run`.

pub mod bench;
pub mod compare;
pub mod design;
pub mod evaluate;
pub mod identify;
pub mod input;
pub mod lti;
pub mod model;
pub mod pid;
pub mod plot;
pub mod reproduce;
pub mod reproduce_control;
pub mod reproduce_ident;
pub mod riccati;
pub mod simulate;
pub mod train;
