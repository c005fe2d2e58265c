//! `cefas pid` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas pid`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas pid`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas pid` is not available in this build yet")
}
