//! `cefas simulate` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas simulate`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas simulate` is not available in this build yet")
}
