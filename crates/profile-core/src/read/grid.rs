//! Plain grid text of a surface.
//!
//! One line a row of heights: row `j` (line order) is the profile at `y = j dy` across the
//! travel direction, column `i` the sample at `x = i dx` along it. The text is decoded and
//! split as every text table ([`super::table`]: comma, semicolon, tab or whitespace
//! separators, a decimal comma, `#` comments, gzip, UTF-8/UTF-16); a header or metadata
//! lines before the rows are skipped. Every row must hold the same number of heights (at
//! least 2). Numbers are in [`ReadOptions::units`]; the spacings [`ReadOptions::dx`] and
//! [`ReadOptions::dy`] (m) are required, the file does not carry them.
//!
//! Dropouts: a `NaN` cell is filled along its row with the same rule and limits as a
//! profile ([`crate::clean::fill_dropouts`] under [`ReadOptions::dropouts`]); a row whose gap
//! or dropout fraction exceeds the limits is refused with an error naming the row and its
//! line.

use std::path::Path;

use ndarray::Array2;

use super::decode::read_decoded;
use super::report::ReadReport;
use super::table::{Table, parse_table};
use super::{ReadOptions, check_spacing};
use crate::clean::fill_dropouts;
use crate::{ProfileError, Result, Surface};

/// Reads a grid text file into a surface (module doc).
pub fn read_grid(path: &Path, opts: &ReadOptions) -> Result<Surface> {
    read_grid_report(path, opts, &mut ReadReport::default())
}

/// [`read_grid`], filling `rep`.
pub fn read_grid_report(path: &Path, opts: &ReadOptions, rep: &mut ReadReport) -> Result<Surface> {
    spacings(path, opts)?;
    let d = read_decoded(path)?;
    rep.encoding = Some(d.encoding);
    rep.gzip = d.gzip;
    let t = parse_table(path, &d.text)?;
    rep.separator = Some(t.separator);
    rep.decimal_comma = t.decimal_comma;
    rep.metadata_lines = t.metadata.len() + usize::from(t.header.is_some());
    rep.trailer_lines = t.trailer.len();
    grid_from_table(path, &t, opts, rep)
}

fn spacings(path: &Path, opts: &ReadOptions) -> Result<(f64, f64)> {
    let (Some(dx), Some(dy)) = (opts.dx, opts.dy) else {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "a grid file needs both spacings: give --dx and --dy (m)".into(),
        });
    };
    Ok((
        check_spacing("dx", dx)?,
        crate::limits::check_row_spacing("dy", dy)?,
    ))
}

/// The surface of a parsed table whose rows are rows of heights.
pub(crate) fn grid_from_table(
    path: &Path,
    t: &Table,
    opts: &ReadOptions,
    rep: &mut ReadReport,
) -> Result<Surface> {
    let (dx, dy) = spacings(path, opts)?;
    if t.ncols < 2 {
        return Err(ProfileError::Parse {
            path: path.to_path_buf(),
            line: t.row_lines[0],
            message: format!("expected a row of at least 2 heights, found {}", t.ncols),
        });
    }
    let scale = opts.units.scale();
    let sym = match opts.units {
        super::Units::M => "m",
        super::Units::Mm => "mm",
    };
    rep.unit(
        "z",
        sym,
        scale,
        format!("grid text carries no unit; --units {sym}"),
    );
    rep.note(format!(
        "rows of heights: dx = {dx} m and dy = {dy} m from --dx and --dy"
    ));
    rep.values = t.values.len();
    rep.missing = t.values.iter().filter(|v| v.is_nan()).count();
    let mut data = Vec::with_capacity(t.values.len());
    for (r, row) in t.values.chunks_exact(t.ncols).enumerate() {
        for v in row {
            if v.is_infinite() {
                return Err(ProfileError::Parse {
                    path: path.to_path_buf(),
                    line: t.row_lines[r],
                    message: "a height is not finite".into(),
                });
            }
            data.push(v * scale);
        }
    }
    for (j, row) in data.chunks_mut(t.ncols).enumerate() {
        fill_dropouts(row, dx, &opts.dropouts).map_err(|e| ProfileError::Parse {
            path: path.to_path_buf(),
            line: t.row_lines[j],
            message: format!("row {j}: {e}"),
        })?;
    }
    let z = Array2::from_shape_vec((t.nrows(), t.ncols), data)
        .map_err(|e| ProfileError::Invalid(format!("{}: {e}", path.display())))?;
    Surface::new(dx, dy, z)
}
