//! Format detection by content (being built).

use std::path::Path;

use crate::{ProfileError, Result};

/// The file formats read by this crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// CSV or whitespace text, header `x,z` or a single `z` column.
    Csv,
    /// CAPTIF stationary laser profilometer `.dat`.
    Captif,
    /// Plain grid text of a surface (rows of heights).
    Grid,
    /// ISO 5436-2 X3P.
    X3p,
    /// ISO 25178-7 / BCR SDF.
    Sdf,
}

/// Detects the format of a file from its content.
pub fn detect_format(path: &Path) -> Result<Format> {
    Err(ProfileError::Format {
        path: path.to_path_buf(),
        message: "format detection is not built yet; give --format".into(),
    })
}
