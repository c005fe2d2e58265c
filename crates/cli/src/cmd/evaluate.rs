//! `cefas evaluate` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas evaluate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas evaluate` is not available in this build yet")
}
