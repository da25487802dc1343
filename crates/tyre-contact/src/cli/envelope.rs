//! `tyre-contact envelope` (being built).

/// Options of `tyre-contact envelope`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("tyre-contact envelope is not built yet")
}
