//! `cefas compare` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas compare`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas compare`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas compare` is not available in this build yet")
}
