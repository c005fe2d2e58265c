//! `cefas train` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas train`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas train`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas train` is not available in this build yet")
}
