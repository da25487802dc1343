//! # tyre-fd: the rolling tyre (being built)
//!
//! Module ownership while the crate is built: `dynamics` (belt dynamics, eq. 23-24);
//! `penetration` (shared, eq. 22); the rest (static patch, eq. 16-19; long and short
//! wavelength forces, eq. 20-22, 24b).

pub mod closed_form;
pub mod dynamics;
pub mod error;
pub mod forces;
pub mod penetration;
pub mod road_law;
pub mod rolling;
pub mod static_patch;
pub mod tracks;

pub use error::{FdError, Result};
