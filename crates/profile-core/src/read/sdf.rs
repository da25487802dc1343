//! ISO 25178-7 / BCR SDF reader (the ASCII variant).
//!
//! Layout: a first line `aISO-1.0` or `aBCR-1.0` (`a` for ASCII), header lines
//! `Key = Value` up to a line `*`, the data (whitespace-separated numbers, `NumPoints` per
//! profile, `NumProfiles` profiles, the points of one profile consecutive) up to the next
//! `*`, then an optional free-text trailer. Header keys used:
//!
//! - `NumPoints` (points per profile: the surface's columns, along `x`), `NumProfiles`
//!   (profiles: the rows, along `y`);
//! - `Xscale`, `Yscale`: the spacings (m); `Zscale`: metres per data unit (heights are
//!   `Zscale * value`);
//! - `Compression` must be 0 when present; `DataType` is informative for ASCII files.
//!
//! A value `BAD` or `NaN` is an unmeasured point: filled row by row along `x` under the
//! crate's default dropout policy, as in [`super::x3p`]. Binary SDF (`bISO`/`bBCR`) is
//! refused with an error that says so. A file whose data end before `NumPoints x
//! NumProfiles` values (truncated) or hold more is an error naming the line.

use std::path::Path;

use ndarray::Array2;

use super::{format_error, parse_error};
use crate::clean::{DropoutPolicy, fill_dropouts};
use crate::{ProfileError, Result, Surface};

/// Reads an SDF (BCR ASCII) file into a surface (module documentation).
pub fn read_sdf(path: &Path) -> Result<Surface> {
    let bytes = std::fs::read(path).map_err(|source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if bytes.starts_with(b"bISO") || bytes.starts_with(b"bBCR") {
        return Err(format_error(
            path,
            "binary SDF (bISO/bBCR) is not supported; export the ASCII variant (aISO-1.0)".into(),
        ));
    }
    let text = String::from_utf8_lossy(&bytes);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let h = read_header(path, &mut lines)?;
    let (nx, ny) = (h.nx, h.ny);
    let total = nx
        .checked_mul(ny)
        .ok_or_else(|| format_error(path, format!("matrix {nx} x {ny} is too large")))?;
    crate::limits::check_budget(
        &format!("SDF matrix of {nx} x {ny} points"),
        total as f64,
        8,
        "the header declares more points than a road measurement holds (corrupt header?)",
    )
    .map_err(|e| super::in_file(path, e))?;
    // Each value takes at least two characters of text: capacity beyond that is never used.
    let capacity = total.min(text.len() / 2 + 1);
    let values = read_values(path, lines, &h, total, capacity)?;
    let mut z = Array2::from_shape_vec((ny, nx), values)
        .map_err(|e| format_error(path, format!("cannot shape the data: {e}")))?;
    let policy = DropoutPolicy::default();
    for (j, mut row) in z.rows_mut().into_iter().enumerate() {
        if row.iter().any(|v| v.is_nan()) {
            let mut r = row.to_vec();
            fill_dropouts(&mut r, h.dx, &policy).map_err(|e| {
                format_error(
                    path,
                    format!("profile {j} has unmeasured points that cannot be filled: {e}"),
                )
            })?;
            row.iter_mut().zip(r).for_each(|(a, b)| *a = b);
        }
    }
    Surface::new(h.dx, h.dy, z)
}

/// The header fields the reader uses: points per profile, profiles, the spacings and the
/// height scale (m).
struct SdfHeader {
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    zs: f64,
}

/// The signature line and the `Key = Value` header up to its closing `*`.
fn read_header<'a>(
    path: &Path,
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
) -> Result<SdfHeader> {
    let fmt = |m: String| format_error(path, m);
    let parse = |line: usize, m: String| parse_error(path, line, m);
    match lines.next() {
        Some((_, l)) if l.starts_with("aISO") || l.starts_with("aBCR") => {}
        Some((_, l)) => {
            return Err(fmt(format!(
                "not an SDF file: first line `{}`, expected `aISO-1.0` or `aBCR-1.0`",
                l.chars().take(40).collect::<String>()
            )));
        }
        None => return Err(fmt("empty file: not an SDF file".into())),
    }
    let mut header: Vec<(String, String, usize)> = Vec::new();
    let mut closed = false;
    for (n, l) in lines.by_ref() {
        if l == "*" {
            closed = true;
            break;
        }
        if l.is_empty() {
            continue;
        }
        let Some((k, v)) = l.split_once('=') else {
            return Err(parse(
                n,
                format!(
                    "expected a header line `Key = Value`, found `{}`",
                    crate::limits::excerpt(l, crate::limits::EXCERPT_BYTES)
                ),
            ));
        };
        header.push((k.trim().to_string(), v.trim().to_string(), n));
    }
    if !closed {
        return Err(fmt(
            "truncated: the header has no closing `*` line and no data".into(),
        ));
    }
    let get = |key: &str| header.iter().find(|(k, _, _)| k.eq_ignore_ascii_case(key));
    let count = |key: &str| -> Result<usize> {
        let (_, v, n) = get(key).ok_or_else(|| fmt(format!("the header has no {key}")))?;
        match v.parse::<usize>() {
            Ok(c) if c > 0 => Ok(c),
            _ => Err(parse(*n, format!("{key} `{v}` is not a positive count"))),
        }
    };
    let scale = |key: &str| -> Result<f64> {
        let (_, v, n) = get(key).ok_or_else(|| fmt(format!("the header has no {key}")))?;
        match v.parse::<f64>() {
            Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
            _ => Err(parse(*n, format!("{key} `{v}` is not a positive number"))),
        }
    };
    let h = SdfHeader {
        nx: count("NumPoints")?,
        ny: count("NumProfiles")?,
        dx: scale("Xscale")?,
        dy: scale("Yscale")?,
        zs: scale("Zscale")?,
    };
    if let Some((_, v, n)) = get("Compression").filter(|(_, v, _)| v != "0") {
        return Err(parse(
            *n,
            format!("Compression `{v}` is not supported (0 only)"),
        ));
    }
    Ok(h)
}

/// The `total` heights (m, NaN for `bad` or `nan`) up to the closing `*` or the end of the
/// file; too many or too few are an error.
fn read_values<'a>(
    path: &Path,
    lines: impl Iterator<Item = (usize, &'a str)>,
    h: &SdfHeader,
    total: usize,
    capacity: usize,
) -> Result<Vec<f64>> {
    let parse = |line: usize, m: String| parse_error(path, line, m);
    let mut values = Vec::with_capacity(capacity);
    let mut last_line = 0;
    let mut ended = false;
    for (n, l) in lines {
        last_line = n;
        if l == "*" {
            ended = true;
            break;
        }
        for tok in l.split_whitespace() {
            let v = if tok.eq_ignore_ascii_case("bad") || tok.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                match tok.parse::<f64>() {
                    Ok(v) if v.is_finite() => v * h.zs,
                    _ => {
                        return Err(parse(
                            n,
                            format!(
                                "expected a height, found `{}`",
                                crate::limits::excerpt(tok, crate::limits::EXCERPT_BYTES)
                            ),
                        ));
                    }
                }
            };
            if values.len() == total {
                return Err(parse(
                    n,
                    format!("more than NumPoints x NumProfiles = {total} values"),
                ));
            }
            values.push(v);
        }
    }
    if values.len() < total {
        return Err(format_error(
            path,
            format!(
                "truncated: {} of NumPoints x NumProfiles = {} x {} = {total} values{}",
                values.len(),
                h.nx,
                h.ny,
                if ended {
                    String::new()
                } else {
                    format!(" before the end of the file (line {last_line})")
                }
            ),
        ));
    }
    Ok(values)
}
