//! `cefas bench` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas bench`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas bench` is not available in this build yet")
}
