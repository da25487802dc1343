//! Columns of numbers in text: profiles (`z`, `x,z`) and surfaces given as `x,y,z` points.
//!
//! The text is decoded by [`super::decode`] (gzip, UTF-8 with or without BOM, UTF-16 LE/BE,
//! Latin-1) and split into header, metadata, data and trailer by [`super::table`] (comma,
//! semicolon, tab or whitespace separators, decimal comma, comments). The columns then mean:
//!
//! | data columns | header | read as |
//! |---|---|---|
//! | 1 | any or none | heights `z` at the spacing [`ReadOptions::dx`] (required) |
//! | 2 | any or none | positions `x` and heights `z` (`x,z`, `X_(microns),y1`, `x in µm,y in µm`) |
//! | 3 | none, or names `x,y,z` | `x,y,z` points on a regular grid (any order): a surface |
//! | 3 or more | other names | `x` = the first column, `z` = the first height-like name after it (`z`, `height`, `depth`, `raw`, `profile`, `höhe`, `tiefe`, ...), the rest ignored |
//! | 3 without a header, not on a grid; 4 or more without a header | | rows of a surface grid ([`super::grid`]) |
//!
//! A first column named like a point number (`No`, `Index`, `Point`, `Data Point No`, `#`,
//! `n`) without a unit is dropped. Units come from the header (module [`super::units`]:
//! `x (mm)`, `X_(microns)`, `x in µm`, `[nm]`, ...), per column; a column whose header
//! names no unit takes the header's unit when the header names one unit only
//! (`X_(microns),y1`: both in µm), else [`ReadOptions::units`]. A bracketed unit that is not a length is an
//! error naming the header line.
//!
//! Profiles: rows sorted by `x`, data off a uniform grid resampled by bin averaging, NaN
//! heights (empty fields, `NaN`) filled under the dropout policy (the shared cleaning path of [`super`]).
//! An `x` that is missing or a number that is infinite is an error naming the line.
//!
//! `x,y,z` points: the distinct `x` and `y` values must lie on uniform steps (within 0.1 %
//! of the step); each grid node at most once (a repeated node is an error naming its
//! line); nodes without a point are dropouts, filled along `x` under the dropout policy.

use std::path::Path;

use ndarray::Array2;

use super::decode::read_decoded;
use super::report::ReadReport;
use super::table::{Table, parse_table};
use super::units::{ColumnName, split_name_unit};
use super::{MeasuredProfile, ReadOptions, SurfaceData, check_spacing, clean_profile, grid};
use crate::clean::fill_dropouts;
use crate::{ProfileError, Result, Surface};

/// Reads a text profile (module doc); a file that holds a surface is an error.
pub fn read_csv(path: &Path, opts: &ReadOptions) -> Result<MeasuredProfile> {
    match read_columns(path, opts, &mut ReadReport::default())? {
        SurfaceData::Profile(m) => Ok(m),
        SurfaceData::Surface(s) => Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "holds a surface ({} x {} points), not a profile",
                s.nx(),
                s.ny()
            ),
        }),
    }
}

/// Parses one number of a fixed-layout text format; an empty field or `nan` is NaN
/// (accepted only when `nan_ok`); infinities are refused.
pub(crate) fn number(
    path: &Path,
    line: usize,
    field: &str,
    what: &str,
    nan_ok: bool,
) -> Result<f64> {
    let err = |message: String| ProfileError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    match super::table::parse_number(field.trim(), false) {
        Some(v) if v.is_nan() && nan_ok => Ok(v),
        Some(v) if v.is_finite() => Ok(v),
        Some(v) if v.is_infinite() => Err(err(format!(
            "{what} `{}` is not finite",
            crate::limits::excerpt(field, crate::limits::EXCERPT_BYTES)
        ))),
        _ => Err(err(format!(
            "expected a number for {what}, found `{}`",
            crate::limits::excerpt(field, crate::limits::EXCERPT_BYTES)
        ))),
    }
}

/// How the columns of a table are used.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Layout {
    /// Heights only (column).
    Z(usize),
    /// Positions and heights.
    Xz(usize, usize),
    /// Points of a surface.
    Xyz(usize, usize, usize),
    /// Rows of a surface grid.
    Grid,
}

fn is_index_name(n: &str) -> bool {
    let n = n.trim_end_matches(['.', ':']).trim();
    matches!(
        n,
        "#" | "n"
            | "i"
            | "no"
            | "nr"
            | "index"
            | "idx"
            | "point"
            | "points"
            | "pt"
            | "sample"
            | "data point no"
            | "data point"
            | "point no"
            | "point number"
            | "nummer"
    )
}

fn is_height_name(n: &str) -> bool {
    [
        "z",
        "height",
        "depth",
        "raw",
        "profile",
        "elevation",
        "value",
        "total",
        "amplitude",
        "höhe",
        "hoehe",
        "tiefe",
        "wert",
        "primary",
        "roughness",
        "texture",
    ]
    .iter()
    .any(|k| n == *k || n.starts_with(k))
}

/// Distinct values of `v` on a uniform step: `(first, step, index of each value)`.
fn lattice(v: &[f64]) -> Option<(f64, f64, Vec<usize>)> {
    let mut s: Vec<f64> = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.dedup();
    if s.len() < 2 || !s.iter().all(|a| a.is_finite()) {
        return None;
    }
    let mut d: Vec<f64> = s.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    let step = d[0];
    if step.is_nan() || step <= 0.0 {
        return None;
    }
    let mut idx = Vec::with_capacity(v.len());
    for a in v {
        let k = ((a - s[0]) / step).round();
        if (a - s[0] - k * step).abs() > 1e-3 * step || k > 4.0 * v.len() as f64 {
            return None;
        }
        idx.push(k as usize);
    }
    Some((s[0], step, idx))
}

/// True when columns `cx`, `cy` of the table place every row on its own node of a grid with
/// at most 25 % empty nodes.
fn is_point_grid(t: &Table, cx: usize, cy: usize) -> bool {
    let col = |c: usize| (0..t.nrows()).map(|r| t.get(r, c)).collect::<Vec<_>>();
    let (Some((_, _, ix)), Some((_, _, iy))) = (lattice(&col(cx)), lattice(&col(cy))) else {
        return false;
    };
    let nx = ix.iter().max().map_or(0, |m| m + 1);
    let ny = iy.iter().max().map_or(0, |m| m + 1);
    let mut seen = std::collections::HashSet::with_capacity(ix.len());
    nx >= 2
        && ny >= 2
        && (nx * ny) as f64 <= 1.25 * t.nrows() as f64
        && ix.iter().zip(&iy).all(|p| seen.insert(p))
}

pub(crate) fn layout(t: &Table, names: Option<&[ColumnName]>, rep: &mut ReadReport) -> Layout {
    let mut first = 0;
    if let Some(n) = names {
        if t.ncols >= 2 && n[0].unit.is_none() && is_index_name(&n[0].name) {
            first = 1;
            rep.columns
                .push(format!("1 {:?}: point number, ignored", n[0].raw));
        }
    }
    let m = t.ncols - first;
    let c = |k: usize| first + k;
    match (m, names) {
        (1, _) => Layout::Z(c(0)),
        (2, _) => Layout::Xz(c(0), c(1)),
        (3, None) if is_point_grid(t, 0, 1) => Layout::Xyz(0, 1, 2),
        (_, None) => Layout::Grid,
        (_, Some(n)) => {
            if m == 3 && n[c(0)].name == "x" && n[c(1)].name == "y" {
                return Layout::Xyz(c(0), c(1), c(2));
            }
            let z = (c(1)..t.ncols)
                .find(|&k| is_height_name(&n[k].name))
                .unwrap_or(c(1));
            for k in c(1)..t.ncols {
                if k != z {
                    rep.columns
                        .push(format!("{} {:?}: ignored", k + 1, n[k].raw));
                }
            }
            Layout::Xz(c(0), z)
        }
    }
}

/// Metres per number of column `c`, recorded in the report for `axis`.
pub(crate) fn scale(
    names: Option<&[ColumnName]>,
    c: usize,
    axis: &str,
    opts: &ReadOptions,
    rep: &mut ReadReport,
) -> f64 {
    let col = names.map(|n| &n[c]);
    match col.and_then(|n| n.unit.as_ref()) {
        Some(u) => {
            let raw = col.map_or("", |n| n.raw.as_str());
            rep.unit(axis, &u.symbol, u.metres, format!("header {raw:?}"));
            u.metres
        }
        None => {
            // A header that names one unit for some columns names it for all.
            let named: Vec<&ColumnName> = names
                .map(|n| n.iter().filter(|c| c.unit.is_some()).collect())
                .unwrap_or_default();
            if let Some(first) = named.first() {
                let u = first.unit.as_ref().expect("filtered");
                if named.iter().all(|c| c.unit.as_ref() == Some(u)) {
                    rep.unit(
                        axis,
                        &u.symbol,
                        u.metres,
                        format!(
                            "no unit in its header; the header's one unit, from {:?}",
                            first.raw
                        ),
                    );
                    return u.metres;
                }
            }
            let (sym, why) = match opts.units {
                super::Units::M => ("m", "no unit in the file; --units m"),
                super::Units::Mm => ("mm", "no unit in the file; --units mm"),
            };
            rep.unit(axis, sym, opts.units.scale(), why);
            opts.units.scale()
        }
    }
}

/// The names and length units of the header's columns, if the table has a header.
pub(crate) fn column_names(path: &Path, table: &Table) -> Result<Option<Vec<ColumnName>>> {
    let Some((line, _, fields)) = &table.header else {
        return Ok(None);
    };
    let mut v = Vec::with_capacity(fields.len());
    for (k, f) in fields.iter().enumerate() {
        v.push(split_name_unit(f).map_err(|u| ProfileError::Parse {
            path: path.to_path_buf(),
            line: *line,
            message: format!(
                "column {} {f:?}: unit `{u}` is not a length unit (m, cm, mm, µm, nm, Å)",
                k + 1
            ),
        })?);
    }
    Ok(Some(v))
}

/// Reads a text table of columns (module doc), filling `rep`.
pub fn read_columns(path: &Path, opts: &ReadOptions, rep: &mut ReadReport) -> Result<SurfaceData> {
    let d = read_decoded(path)?;
    rep.encoding = Some(d.encoding);
    rep.gzip = d.gzip;
    let t = parse_table(path, &d.text)?;
    describe_table(&t, rep);
    let names = column_names(path, &t)?;
    let names = names.as_deref();
    rep.values = t.nrows();
    match layout(&t, names, rep) {
        Layout::Grid => grid::grid_from_table(path, &t, opts, rep).map(SurfaceData::Surface),
        Layout::Z(cz) => {
            let sz = scale(names, cz, "z", opts, rep);
            column_note(rep, names, cz, "z");
            let Some(dx) = opts.dx else {
                return Err(ProfileError::Format {
                    path: path.to_path_buf(),
                    message: "a single column of heights needs the sample spacing: give --dx (m)"
                        .into(),
                });
            };
            let dx = check_spacing("dx", dx)?;
            let z = column(path, &t, cz, sz, "z", true)?;
            rep.missing = z.iter().filter(|v| v.is_nan()).count();
            // Positions r dx binned at dx itself: one height a bin, and the spacing is the
            // one given (not the mean step of the positions, which can differ in its last
            // bit), as the streaming reader gives it.
            let x: Vec<f64> = (0..z.len()).map(|r| r as f64 * dx).collect();
            profile(path, x, z, opts)
        }
        Layout::Xz(cx, cz) => {
            let sx = scale(names, cx, "x", opts, rep);
            let sz = scale(names, cz, "z", opts, rep);
            column_note(rep, names, cx, "x");
            column_note(rep, names, cz, "z");
            let x = column(path, &t, cx, sx, "x", false)?;
            let z = column(path, &t, cz, sz, "z", true)?;
            rep.missing = z.iter().filter(|v| v.is_nan()).count();
            // Sort by position (stable: equal positions keep file order, then average in a
            // bin).
            let mut idx: Vec<usize> = (0..x.len()).collect();
            idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
            let xs = idx.iter().map(|&i| x[i]).collect();
            let zs = idx.iter().map(|&i| z[i]).collect();
            profile(path, xs, zs, opts)
        }
        Layout::Xyz(cx, cy, cz) => {
            let s = [
                scale(names, cx, "x", opts, rep),
                scale(names, cy, "y", opts, rep),
                scale(names, cz, "z", opts, rep),
            ];
            for (c, a) in [(cx, "x"), (cy, "y"), (cz, "z")] {
                column_note(rep, names, c, a);
            }
            points_to_surface(path, &t, [cx, cy, cz], s, opts, rep).map(SurfaceData::Surface)
        }
    }
}

fn describe_table(t: &Table, rep: &mut ReadReport) {
    rep.separator = Some(t.separator);
    rep.decimal_comma = t.decimal_comma;
    if let Some((line, text, _)) = &t.header {
        rep.header = Some(text.clone());
        rep.header_line = Some(*line);
    }
    rep.metadata_lines = t.metadata.len();
    rep.metadata = t.metadata.iter().take(20).map(|(_, l)| l.clone()).collect();
    rep.trailer_lines = t.trailer.len();
}

fn column_note(rep: &mut ReadReport, names: Option<&[ColumnName]>, c: usize, axis: &str) {
    rep.columns.push(match names {
        Some(n) => format!("{} {:?}: {axis}", c + 1, n[c].raw),
        None => format!("{} (no header): {axis}", c + 1),
    });
}

/// Column `c` times `scale`; NaN allowed only when `nan_ok`; infinities refused.
fn column(
    path: &Path,
    t: &Table,
    c: usize,
    scale: f64,
    what: &str,
    nan_ok: bool,
) -> Result<Vec<f64>> {
    let mut out = Vec::with_capacity(t.nrows());
    for r in 0..t.nrows() {
        let v = t.get(r, c);
        if v.is_infinite() || (v.is_nan() && !nan_ok) {
            return Err(ProfileError::Parse {
                path: path.to_path_buf(),
                line: t.row_lines[r],
                message: format!(
                    "{what} in column {} is {}",
                    c + 1,
                    if v.is_nan() { "missing" } else { "not finite" }
                ),
            });
        }
        out.push(v * scale);
    }
    Ok(out)
}

fn profile(path: &Path, x: Vec<f64>, z: Vec<f64>, opts: &ReadOptions) -> Result<SurfaceData> {
    if z.len() < 2 {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!("expected at least 2 samples, found {}", z.len()),
        });
    }
    clean_profile(path, &x, &z, opts, None).map(SurfaceData::Profile)
}

/// `x,y,z` points to a surface (module doc).
fn points_to_surface(
    path: &Path,
    t: &Table,
    cols: [usize; 3],
    s: [f64; 3],
    opts: &ReadOptions,
    rep: &mut ReadReport,
) -> Result<Surface> {
    let x = column(path, t, cols[0], s[0], "x", false)?;
    let y = column(path, t, cols[1], s[1], "y", false)?;
    let z = column(path, t, cols[2], s[2], "z", true)?;
    let off = |axis: &str| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!(
            "the {axis} values of the x,y,z points are not on a uniform grid (steps differ by more than 0.1 %)"
        ),
    };
    let (_, dx, ix) = lattice(&x).ok_or_else(|| off("x"))?;
    let (_, dy, iy) = lattice(&y).ok_or_else(|| off("y"))?;
    let nx = ix.iter().max().map_or(0, |m| m + 1);
    let ny = iy.iter().max().map_or(0, |m| m + 1);
    let nodes = nx
        .checked_mul(ny)
        .filter(|n| *n <= 4 * z.len())
        .ok_or_else(|| ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "{} points on a {nx} x {ny} grid: too sparse to be a measured surface",
                z.len()
            ),
        })?;
    let mut grid = Array2::from_elem((ny, nx), f64::NAN);
    let mut line_of = vec![0usize; nodes];
    for r in 0..z.len() {
        let k = iy[r] * nx + ix[r];
        if line_of[k] != 0 {
            return Err(ProfileError::Parse {
                path: path.to_path_buf(),
                line: t.row_lines[r],
                message: format!(
                    "the grid node x = {}, y = {} was given already on line {}",
                    x[r], y[r], line_of[k]
                ),
            });
        }
        line_of[k] = t.row_lines[r];
        grid[[iy[r], ix[r]]] = z[r];
    }
    rep.missing = grid.iter().filter(|v| v.is_nan()).count();
    if rep.missing > 0 {
        rep.note(format!(
            "{} grid nodes without a height (no point or NaN), filled along x",
            rep.missing
        ));
    }
    for (j, mut row) in grid.rows_mut().into_iter().enumerate() {
        if row.iter().any(|v| v.is_nan()) {
            let mut r = row.to_vec();
            fill_dropouts(&mut r, dx, &opts.dropouts).map_err(|e| ProfileError::Format {
                path: path.to_path_buf(),
                message: format!("grid row {j} (y index) cannot be filled: {e}"),
            })?;
            row.iter_mut().zip(r).for_each(|(a, b)| *a = b);
        }
    }
    Surface::new(dx, dy, grid)
}
