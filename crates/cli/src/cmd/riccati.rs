//! `cefas riccati` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas riccati`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas riccati`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas riccati` is not available in this build yet")
}
