//! CAPTIF stationary laser profilometer `.dat` files.
//!
//! Layout: 10 lines of `key<TAB>value` metadata, ending with `*****DATA*****`, then the column
//! header `Data Point No:<TAB>Distance (mm)<TAB>Depth (mm)` (line 11), then one sample a line,
//! tab separated, CRLF line ends. Rows are not in order of distance (the point numbers are
//! shuffled locally), so they are sorted by distance. `NaN` depths are dropouts.
//!
//! ## Reference plates
//! Each scan starts and ends on a reference plate about 45 mm high (in
//! `20211011_aylesbury_dec_station_0.dat`: 19.1-60.3 mm and 1872.4-1912.1 mm along a
//! 1914 mm scan, with a little texture outside them). The laser often reads `NaN` on the
//! plate tops. [`detect_plates`] finds them as follows:
//!
//! 1. the reference level is the median of the valid depths (the texture: the plates hold
//!    only a few percent of the valid samples);
//! 2. a sample is *high* when it stands more than [`PlateOptions::threshold`] (default
//!    15 mm) above that level; the texture of this file stays within 7 mm of it, the plates
//!    are 44-46 mm above it;
//! 3. the leading plate starts at the first high sample and extends over high and `NaN`
//!    samples; runs of valid low samples shorter than [`PlateOptions::bridge`] (default
//!    1 mm) do not end it; it ends at its last high sample. The trailing plate is found the
//!    same way from the other end. A plate is only looked for in the outer half of the scan
//!    on its side, so a spike in the middle never trims the texture;
//! 4. the analysed range runs from the leading plate's end plus [`PlateOptions::margin`]
//!    (default 1 mm: the plate edges are one sample wide in the data) to the trailing
//!    plate's start minus the margin, and is then narrowed to its first and last valid
//!    samples, so that no end is extrapolated.
//!
//! Whatever lies outside the plates is not analysed. A file without a plate on a side is
//! not trimmed on that side.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{MeasuredProfile, PlateOptions, ReadOptions, clean_profile, read_text};
use crate::{ProfileError, Result};

/// Number of lines before the first data line.
pub const HEADER_LINES: usize = 11;

/// A CAPTIF scan as stored: metres, sorted by `x`, `NaN` = dropout, nothing trimmed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RawProfile {
    /// Positions along the scan (m), non-decreasing.
    pub x: Vec<f64>,
    /// Heights (m); `NaN` where the laser returned no value.
    pub z: Vec<f64>,
}

/// Reads a CAPTIF `.dat` file: sorted, in metres, with the dropouts as `NaN`.
pub fn read_captif_raw(path: &Path) -> Result<RawProfile> {
    let text = read_text(path)?;
    let perr = |line: usize, message: String| ProfileError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    // Lines 1..=10: metadata, the 10th being the data marker.
    for _ in 0..HEADER_LINES - 1 {
        match lines.next() {
            Some((n, l)) if n == HEADER_LINES - 1 && !l.trim().starts_with("*****DATA*****") => {
                return Err(perr(
                    n,
                    format!(
                        "expected the CAPTIF marker `*****DATA*****`, found `{}`",
                        crate::limits::excerpt(l, crate::limits::EXCERPT_BYTES)
                    ),
                ));
            }
            Some(_) => {}
            None => {
                return Err(ProfileError::Format {
                    path: path.to_path_buf(),
                    message: format!("not a CAPTIF file: fewer than {HEADER_LINES} header lines"),
                });
            }
        }
    }
    let Some((hn, header)) = lines.next() else {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!("not a CAPTIF file: fewer than {HEADER_LINES} header lines"),
        });
    };
    let cols: Vec<&str> = header
        .split('\t')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let expected = ["Data Point No:", "Distance (mm)", "Depth (mm)"];
    if cols.len() < 3
        || cols[1] != expected[1]
        || cols[2] != expected[2]
        || !cols[0].starts_with("Data Point")
    {
        return Err(perr(
            hn,
            format!(
                "expected the CAPTIF columns `{}`, found `{}`",
                expected.join("<TAB>"),
                crate::limits::excerpt(
                    &header.replace('\t', "<TAB>"),
                    2 * crate::limits::EXCERPT_BYTES
                )
            ),
        ));
    }
    let mut rows: Vec<(f64, f64)> = Vec::new();
    for (n, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l
            .split('\t')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        if f.len() != 3 {
            return Err(perr(
                n,
                format!(
                    "expected 3 tab-separated fields (point, distance mm, depth mm), found {}: `{l}`",
                    f.len()
                ),
            ));
        }
        let x = super::csv_text::number(path, n, f[1], "Distance (mm)", false)?;
        let z = super::csv_text::number(path, n, f[2], "Depth (mm)", true)?;
        rows.push((x * 1e-3, z * 1e-3));
    }
    if rows.len() < 2 {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "expected CAPTIF samples after line {HEADER_LINES}, found {}",
                rows.len()
            ),
        });
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x, z) = rows.into_iter().unzip();
    Ok(RawProfile { x, z })
}

/// The plates found in a scan: sample index ranges (inclusive) of the leading and trailing
/// plate, from the first to the last high sample of each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plates {
    /// The leading plate, if any.
    pub leading: Option<(usize, usize)>,
    /// The trailing plate, if any.
    pub trailing: Option<(usize, usize)>,
}

/// Finds the reference plates of a raw scan (module doc, steps 1-3).
pub fn detect_plates(raw: &RawProfile, opts: &PlateOptions) -> Plates {
    let mut valid: Vec<f64> = raw.z.iter().copied().filter(|v| !v.is_nan()).collect();
    if valid.is_empty() {
        return Plates {
            leading: None,
            trailing: None,
        };
    }
    valid.sort_by(f64::total_cmp);
    let level = valid[valid.len() / 2] + opts.threshold;
    let high = |i: usize| raw.z[i] > level; // NaN compares false
    let n = raw.z.len();
    let half = (raw.x[0] + raw.x[n - 1]) / 2.0;
    // Walks from the first high sample `s` in direction `step`, returns the last high one.
    let extend = |s: usize, forward: bool| -> usize {
        let mut last = s;
        let mut low_from: Option<usize> = None;
        let mut i = s;
        loop {
            let next = if forward {
                if i + 1 >= n { break } else { i + 1 }
            } else if i == 0 {
                break;
            } else {
                i - 1
            };
            i = next;
            if high(i) {
                last = i;
                low_from = None;
            } else if !raw.z[i].is_nan() {
                let f = *low_from.get_or_insert(i);
                if (raw.x[i] - raw.x[f]).abs() >= opts.bridge {
                    break;
                }
            }
        }
        last
    };
    let leading = (0..n)
        .take_while(|&i| raw.x[i] <= half)
        .find(|&i| high(i))
        .map(|s| (s, extend(s, true)));
    let trailing = (0..n)
        .rev()
        .take_while(|&i| raw.x[i] > half)
        .find(|&i| high(i))
        .map(|s| (extend(s, false), s));
    Plates { leading, trailing }
}

/// Reads a CAPTIF file and returns the texture between the plates: plates detected and
/// trimmed (module doc), resampled to a uniform spacing (the scan's own 0.0375 mm unless
/// asked otherwise), dropouts filled under [`ReadOptions::dropouts`]. The dropout numbers
/// refer to the samples between the plates. [`ReadOptions::units`] is ignored: CAPTIF files
/// are millimetres.
pub fn read_captif(path: &Path, opts: &ReadOptions) -> Result<MeasuredProfile> {
    let raw = read_captif_raw(path)?;
    let plates = detect_plates(&raw, &opts.plates);
    let n = raw.x.len();
    let mut lo = raw.x[0];
    let mut hi = raw.x[n - 1];
    if let Some((_, e)) = plates.leading {
        lo = raw.x[e] + opts.plates.margin;
    }
    if let Some((s, _)) = plates.trailing {
        hi = raw.x[s] - opts.plates.margin;
    }
    // 1 nm tolerance: positions are decimal millimetres converted to metres.
    let inside =
        |i: &usize| raw.x[*i] >= lo - 1e-9 && raw.x[*i] <= hi + 1e-9 && !raw.z[*i].is_nan();
    let first = (0..n).find(inside);
    let last = (0..n).rev().find(inside);
    let (Some(a), Some(b)) = (first, last) else {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "no valid texture sample between the reference plates ({:.3} mm to {:.3} mm)",
                lo * 1e3,
                hi * 1e3
            ),
        });
    };
    if b <= a {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "fewer than two texture samples between the reference plates".into(),
        });
    }
    let trimmed =
        (plates.leading.is_some() || plates.trailing.is_some()).then_some((raw.x[a], raw.x[b]));
    clean_profile(path, &raw.x[a..=b], &raw.z[a..=b], opts, trimmed)
}
