//! `cefas reproduce` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas reproduce`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas reproduce` is not available in this build yet")
}
