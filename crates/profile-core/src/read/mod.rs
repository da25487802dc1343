//! Readers of measured surface data. Each reader returns a typed error naming the file, the
//! line (for text formats) and what was expected.
//!
//! Module ownership while the crate is built: `csv_text`, `captif`, `grid` and this dispatch
//! (surface-data work); `x3p`, `sdf`, `detect` (formats work).

pub mod captif;
pub mod csv_text;
pub mod detect;
pub mod grid;
pub mod sdf;
pub mod x3p;

pub use detect::{Format, detect_format};
