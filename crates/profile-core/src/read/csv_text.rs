//! CSV / whitespace text profiles.
//!
//! Layout: optional comment lines (`#` to the end of a line is a comment, blank lines are
//! skipped), then a header naming the columns, then one sample a line. Fields are separated
//! by commas, semicolons, tabs or spaces.
//!
//! - Header `x,z` (or `x z`, any case): positions and heights. Rows are sorted by `x`; data
//!   off a uniform grid are resampled by bin averaging (see [`crate::read`]).
//! - Header `z`: heights only, at the spacing [`ReadOptions::dx`], which is then required.
//!
//! Numbers are in [`ReadOptions::units`] (m or mm). A height `NaN` (or `nan`, or an empty
//! field) is a dropout, filled under the dropout policy; infinite numbers and NaN positions
//! are errors naming the line.

use std::path::Path;

use super::{MeasuredProfile, ReadOptions, check_spacing, clean_profile, read_text};
use crate::{ProfileError, Result};

/// Splits a data line into fields (commas, semicolons, tabs, spaces).
pub(crate) fn fields(line: &str) -> Vec<&str> {
    if line.contains([',', ';']) {
        line.split([',', ';']).map(str::trim).collect()
    } else {
        line.split_whitespace().collect()
    }
}

/// The line without its `#` comment, trimmed.
pub(crate) fn strip_comment(line: &str) -> &str {
    match line.find('#') {
        Some(i) => line[..i].trim(),
        None => line.trim(),
    }
}

/// Parses one number; an empty field or `nan` is NaN; infinities are refused.
pub(crate) fn number(
    path: &Path,
    line: usize,
    field: &str,
    what: &str,
    nan_ok: bool,
) -> Result<f64> {
    let err = |msg: String| ProfileError::Parse {
        path: path.to_path_buf(),
        line,
        message: msg,
    };
    if field.is_empty() || field.eq_ignore_ascii_case("nan") {
        return if nan_ok {
            Ok(f64::NAN)
        } else {
            Err(err(format!(
                "expected a number for {what}, found `{field}`"
            )))
        };
    }
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(err(format!("{what} `{field}` is not finite"))),
        Err(_) => Err(err(format!(
            "expected a number for {what}, found `{field}`"
        ))),
    }
}

/// Reads a CSV / whitespace text profile (module doc).
pub fn read_csv(path: &Path, opts: &ReadOptions) -> Result<MeasuredProfile> {
    let text = read_text(path)?;
    let scale = opts.units.scale();
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, strip_comment(l)))
        .filter(|(_, l)| !l.is_empty());
    let Some((hline, header)) = lines.next() else {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "empty file: expected a header `x,z` or `z` and data".into(),
        });
    };
    let names: Vec<String> = fields(header)
        .iter()
        .map(|s| s.to_ascii_lowercase())
        .collect();
    let with_x = match names
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["x", "z"] => true,
        ["z"] => false,
        _ => {
            return Err(ProfileError::Parse {
                path: path.to_path_buf(),
                line: hline,
                message: format!(
                    "expected a header `x,z` (or `x z`) or a single `z`, found {header:?}"
                ),
            });
        }
    };
    let ncol = if with_x { 2 } else { 1 };
    let mut xs = Vec::new();
    let mut zs = Vec::new();
    for (line, l) in lines {
        let f = fields(l);
        if f.len() != ncol {
            return Err(ProfileError::Parse {
                path: path.to_path_buf(),
                line,
                message: format!(
                    "expected {ncol} field(s) ({}), found {}: `{l}`",
                    names.join(","),
                    f.len()
                ),
            });
        }
        if with_x {
            xs.push(number(path, line, f[0], "x", false)? * scale);
            zs.push(number(path, line, f[1], "z", true)? * scale);
        } else {
            zs.push(number(path, line, f[0], "z", true)? * scale);
        }
    }
    if zs.len() < 2 {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!("expected at least 2 samples, found {}", zs.len()),
        });
    }
    if with_x {
        // Sort by position (stable: equal positions keep file order, then average in a bin).
        let mut idx: Vec<usize> = (0..xs.len()).collect();
        idx.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
        let x: Vec<f64> = idx.iter().map(|&i| xs[i]).collect();
        let z: Vec<f64> = idx.iter().map(|&i| zs[i]).collect();
        clean_profile(path, &x, &z, opts, None)
    } else {
        let Some(dx) = opts.dx else {
            return Err(ProfileError::Format {
                path: path.to_path_buf(),
                message: "a single `z` column needs the sample spacing: give --dx (m)".into(),
            });
        };
        let dx = check_spacing("dx", dx)?;
        let x: Vec<f64> = (0..zs.len()).map(|r| r as f64 * dx).collect();
        let o = ReadOptions {
            dx: None,
            ..opts.clone()
        };
        clean_profile(path, &x, &zs, &o, None)
    }
}
