//! Plain grid text of a surface.
//!
//! One line a row of heights: row `j` (line order) is the profile at `y = j dy` across the
//! travel direction, column `i` the sample at `x = i dx` along it. Fields are separated by
//! whitespace, commas or semicolons; `#` starts a comment; blank lines are skipped. Every
//! row must hold the same number of heights. Numbers are in [`ReadOptions::units`]; the
//! spacings [`ReadOptions::dx`] and [`ReadOptions::dy`] (m) are required, the file does not
//! carry them.
//!
//! Dropouts: a `NaN` cell is filled along its row with the same rule and limits as a
//! profile ([`crate::clean::fill_dropouts`] under [`ReadOptions::dropouts`]); a row whose gap
//! or dropout fraction exceeds the limits is refused with an error naming the row and its
//! line.

use std::path::Path;

use ndarray::Array2;

use super::csv_text::{fields, number, strip_comment};
use super::{ReadOptions, check_spacing, read_text};
use crate::clean::fill_dropouts;
use crate::{ProfileError, Result, Surface};

/// Reads a grid text file into a surface (module doc).
pub fn read_grid(path: &Path, opts: &ReadOptions) -> Result<Surface> {
    let (Some(dx), Some(dy)) = (opts.dx, opts.dy) else {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "a grid file needs both spacings: give --dx and --dy (m)".into(),
        });
    };
    let dx = check_spacing("dx", dx)?;
    let dy = check_spacing("dy", dy)?;
    let text = read_text(path)?;
    let scale = opts.units.scale();
    let mut data = Vec::new();
    let mut row_lines = Vec::new();
    let mut ncols = 0usize;
    for (i, l) in text.lines().enumerate() {
        let line = i + 1;
        let l = strip_comment(l);
        if l.is_empty() {
            continue;
        }
        let f = fields(l);
        if row_lines.is_empty() {
            ncols = f.len();
            if ncols < 2 {
                return Err(ProfileError::Parse {
                    path: path.to_path_buf(),
                    line,
                    message: format!("expected a row of at least 2 heights, found {}", f.len()),
                });
            }
        } else if f.len() != ncols {
            return Err(ProfileError::Parse {
                path: path.to_path_buf(),
                line,
                message: format!(
                    "expected {ncols} heights as in the first row, found {}",
                    f.len()
                ),
            });
        }
        for s in f {
            data.push(number(path, line, s, "height", true)? * scale);
        }
        row_lines.push(line);
    }
    if row_lines.is_empty() {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "empty file: expected rows of heights".into(),
        });
    }
    for (j, row) in data.chunks_mut(ncols).enumerate() {
        fill_dropouts(row, dx, &opts.dropouts).map_err(|e| ProfileError::Parse {
            path: path.to_path_buf(),
            line: row_lines[j],
            message: format!("row {j}: {e}"),
        })?;
    }
    let z = Array2::from_shape_vec((row_lines.len(), ncols), data)
        .map_err(|e| ProfileError::Invalid(format!("{}: {e}", path.display())))?;
    Surface::new(dx, dy, z)
}
