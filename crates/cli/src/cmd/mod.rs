//! One module per subcommand; each has `Args` (clap) and `run`, which calls into a library crate. No module here
//! imports another; what two subcommands share is in `crate::common`.

pub mod bench;
pub mod compare;
pub mod control;
pub mod design;
pub mod evaluate;
pub mod identify;
pub mod input;
pub mod lti;
pub mod model;
pub mod pid;
pub mod plot;
pub mod reproduce;
pub mod riccati;
pub mod simulate;
pub mod train;
