//! Subcommands of the `tyre-contact` binary, one module each.

pub mod dynamics;
pub mod envelope;
pub mod pressure;
pub mod report;
pub mod rolling;
pub mod texture;
