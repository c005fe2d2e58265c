//! `cefas lti` (being written).

use crate::common::CommonArgs;

/// Arguments of `cefas lti`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    common: CommonArgs,
}

/// Runs `cefas lti`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`cefas lti` is not available in this build yet")
}
