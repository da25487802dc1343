//! `tyre-contact texture` (being built).

/// Options of `tyre-contact texture`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("tyre-contact texture is not built yet")
}
