//! `cefas input` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas input`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas input`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas input` is not available in this build yet")
}
