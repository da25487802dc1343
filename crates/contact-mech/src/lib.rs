//! # contact-mech: contact stiffness and pressure against displacement
//!
//! (Crate documentation with the equations is being written.) This crate does no I/O.

mod error;
mod params;

pub use error::ContactError;
pub use params::TyreParams;
