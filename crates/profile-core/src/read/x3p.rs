//! ISO 5436-2 / X3P reader (being built).

use std::path::Path;

use crate::{ProfileError, Result, Surface};

/// Reads an X3P file (a zip holding `main.xml` and the binary point data) into a surface.
pub fn read_x3p(path: &Path) -> Result<Surface> {
    Err(ProfileError::Format {
        path: path.to_path_buf(),
        message: "X3P reading is not built yet".into(),
    })
}
