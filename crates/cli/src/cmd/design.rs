//! `cefas design` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas design`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas design`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas design` is not available in this build yet")
}
