//! # profile-core: road surface data
//!
//! The lowest layer of tyre-contact. It holds the two data types every other crate works on,
//! and everything needed to get real measurements into them:
//!
//! - [`Profile`]: heights `z_r` (metres) at a uniform spacing `dx`, `r = 0..R-1`.
//! - [`Surface`]: a grid `z[j][i]` (row `j` across the travel direction at spacing `dy`,
//!   column `i` along it at spacing `dx`).
//!
//! Assumptions (`docs/method.md`, section 1): heights are in metres, positive up; a profile is
//! uniformly sampled once it leaves this crate (readers resample non-uniform data); dropouts
//! are never kept as numbers.
//!
//! This crate knows nothing about envelopes or tyres.

pub mod clean;
mod error;
pub mod limits;
mod parallel;
mod profile;
pub mod read;
pub mod spectrum;
pub mod strip;
pub mod synth;
pub mod texture;
pub mod write;

pub use error::{ProfileError, Result};
pub use parallel::Parallelism;
pub use profile::{Profile, Surface};
