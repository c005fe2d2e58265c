//! `cefas plot` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas plot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas plot`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas plot` is not available in this build yet")
}
