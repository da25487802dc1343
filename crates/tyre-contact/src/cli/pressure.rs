//! `tyre-contact pressure` (being built).

/// Options of `tyre-contact pressure`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("tyre-contact pressure is not built yet")
}
