//! The `--dynamics` options of `tyre-contact rolling` (being built).

/// Belt-dynamics options flattened into `tyre-contact rolling`.
#[derive(Debug, clap::Args)]
pub struct DynamicsArgs {}
