//! `cefas model` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas model`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas model`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas model` is not available in this build yet")
}
