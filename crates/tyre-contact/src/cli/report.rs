//! `tyre-contact report` (being built).

/// Options of `tyre-contact report`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("tyre-contact report is not built yet")
}
