//! `cefas identify` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas identify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas identify`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas identify` is not available in this build yet")
}
