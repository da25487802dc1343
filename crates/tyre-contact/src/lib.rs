//! # tyre-contact
//! Facade over the layers of the workspace.
pub use contact_mech;
pub use envelope;
pub use profile_core;
pub use tyre_fd;

pub mod chain;
pub mod cli;
pub mod input;
pub mod report;
