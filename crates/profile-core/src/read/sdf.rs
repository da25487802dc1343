//! ISO 25178-7 / BCR SDF reader (being built).

use std::path::Path;

use crate::{ProfileError, Result, Surface};

/// Reads an SDF (BCR ASCII) file into a surface.
pub fn read_sdf(path: &Path) -> Result<Surface> {
    Err(ProfileError::Format {
        path: path.to_path_buf(),
        message: "SDF reading is not built yet".into(),
    })
}
