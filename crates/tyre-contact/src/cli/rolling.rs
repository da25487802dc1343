//! `tyre-contact rolling` (being built).

/// Options of `tyre-contact rolling`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("tyre-contact rolling is not built yet")
}
