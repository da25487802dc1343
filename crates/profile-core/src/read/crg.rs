//! ASAM OpenCRG (`.crg`): road surfaces on a curved regular grid, read for the four data
//! variants of the specification (ASAM OpenCRG 1.2, section "OpenCRG data format").
//!
//! A file is a plain-text header of sections, then the road data:
//!
//! - a section starts with a line `$KEYWORD` (keywords case-insensitive) and ends with a line
//!   whose first character is a single `$` (`$` alone or `$!` and a comment); the header ends
//!   with a line starting with `$$` (this reader also accepts the `$$$$...` line that the
//!   reference tools need);
//! - `*` in the first column makes a line a comment, `!` starts an inline comment;
//! - `$CT`: free text; `$ROAD_CRG`: `KEY = value` road parameters, of which
//!   `REFERENCE_LINE_INCREMENT` (the spacing `du` of the cross sections) is mandatory, and
//!   `REFERENCE_LINE_START_U`, `REFERENCE_LINE_END_U`, `LONG_SECTION_V_RIGHT`,
//!   `LONG_SECTION_V_LEFT`, `LONG_SECTION_V_INCREMENT` are used;
//! - `$KD_DEFINITION`: the data format `#:KRBI` (the default when absent), `#:KDBI`, `#:LRFI`
//!   or `#:LDFI`, and one `D:` line a channel (a column of the road data) in column order:
//!   `D:long section N,m` (the N-th longitudinal cut, at `v = V_RIGHT + (N - 1) V_INCREMENT`)
//!   or `D:long section at v = X,m`, and `D:reference line u|x|y|phi|banking|slope,...`.
//!   `U:` lines (virtual channels) are ignored.
//!
//! Road data: one row per cross section (`u = START_U + k du`), one value per channel.
//!
//! - `LRFI` / `LDFI` (text): numbers in fixed fields of 10 / 20 characters, 8 / 4 a record
//!   (line); each row starts on a new record and wraps to the next when it has more
//!   channels; a field starting with `*` is NaN.
//! - `KRBI` / `KDBI` (binary): IEEE big-endian f32 / f64, rows one after another with no
//!   break, in records of 80 bytes; the last record is padded with NaN.
//!
//! The rows are `REFERENCE_LINE_END_U` and `START_U` apart when `END_U` is given (a text file
//! with another count is an error, a binary file is read to that count); otherwise every
//! complete row, and trailing rows of NaN in a binary file are padding.
//!
//! The grid is read in the reference-line coordinates `u` (along, [`Surface`] `x`) and `v`
//! (across, `y`, increasing from the right border to the left): long section `l` (in order
//! of `v`) is surface row `l`. **Not supported**, stated where they occur: the x/y layout of
//! a curved reference line (a heading channel or heading parameters are reported and the grid
//! read in `u/v`); banking and slope (a non-zero banking or slope channel or parameter, or
//! `START_Z != END_Z`, is refused: the heights would lack `b v` or the integral of the
//! slope); the reference line elevation `START_Z` and `OFFSET_Z` (heights stay relative to
//! the reference line, reported); `$ROAD_CRG_MODS` modifiers and `$ROAD_CRG_FILE` references
//! (refused); `$ROAD_CRG_OPTS` and `$ROAD_CRG_MPRO` (ignored, reported).
//!
//! NaN (missing values, allowed by the specification at the borders of a cross section):
//! long sections that are NaN over their whole length at a border are dropped; the rest are
//! filled along `u` under [`ReadOptions::dropouts`]. A cross section with no valid value
//! breaks the specification's rule and is an error naming it. A file of one long section,
//! or of long sections that are all identical (how this project writes a profile), is read
//! as a profile.

use std::path::Path;

use ndarray::Array2;
use serde::{Deserialize, Serialize};

use super::report::ReadReport;
use super::{MeasuredProfile, ReadOptions, SurfaceData, parse_error};
use crate::clean::fill_dropouts;
use crate::{Profile, ProfileError, Result, Surface};

/// The four data variants of OpenCRG.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CrgVariant {
    /// Binary, f32 ("kernel, real, binary, interchangeable").
    Krbi,
    /// Binary, f64.
    Kdbi,
    /// Text, 10-character fields, 8 a record ("long, real, formatted, interchangeable").
    Lrfi,
    /// Text, 20-character fields, 4 a record.
    Ldfi,
}

impl CrgVariant {
    /// The four letters of the `#:` line.
    pub fn code(self) -> &'static str {
        match self {
            Self::Krbi => "KRBI",
            Self::Kdbi => "KDBI",
            Self::Lrfi => "LRFI",
            Self::Ldfi => "LDFI",
        }
    }

    /// True for the binary variants.
    pub fn binary(self) -> bool {
        matches!(self, Self::Krbi | Self::Kdbi)
    }

    /// True for the double-precision variants.
    pub fn double(self) -> bool {
        matches!(self, Self::Kdbi | Self::Ldfi)
    }

    /// Bytes (binary) or characters (text) of one number.
    pub fn width(self) -> usize {
        match self {
            Self::Krbi => 4,
            Self::Kdbi => 8,
            Self::Lrfi => 10,
            Self::Ldfi => 20,
        }
    }

    /// Numbers per 80-byte record.
    pub fn per_record(self) -> usize {
        80 / self.width()
    }
}

impl std::str::FromStr for CrgVariant {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_uppercase().as_str() {
            "KRBI" => Ok(Self::Krbi),
            "KDBI" => Ok(Self::Kdbi),
            "LRFI" => Ok(Self::Lrfi),
            "LDFI" => Ok(Self::Ldfi),
            _ => Err(format!(
                "unknown OpenCRG data format `{s}`: expected KRBI, KDBI, LRFI or LDFI"
            )),
        }
    }
}

/// A road data channel.
#[derive(Debug, Clone, PartialEq)]
enum Channel {
    /// A long section, by index (`long section N`) or position (`at v = X`).
    Section {
        index: Option<usize>,
        v: Option<f64>,
    },
    /// A reference line channel (`u`, `x`, `y`, `phi`, `banking`, `slope`).
    Reference(&'static str),
}

/// An OpenCRG file's grid as stored, NaN kept.
#[derive(Debug, Clone, PartialEq)]
pub struct CrgGrid {
    /// The data variant.
    pub variant: CrgVariant,
    /// `REFERENCE_LINE_START_U` (m).
    pub u0: f64,
    /// `REFERENCE_LINE_INCREMENT` (m).
    pub du: f64,
    /// `v` of each long section, ascending (m).
    pub v: Vec<f64>,
    /// Heights (m): long sections (rows, in order of `v`) by cross sections (columns).
    pub z: Array2<f64>,
    /// What was ignored or not supported, one sentence each.
    pub notes: Vec<String>,
}

struct Header {
    params: Vec<(String, f64, usize)>,
    channels: Vec<(Channel, usize)>,
    variant: Option<CrgVariant>,
    notes: Vec<String>,
    /// Byte offset of the road data.
    data_start: usize,
    /// One-based line number of the first data line.
    data_line: usize,
}

impl Header {
    fn get(&self, key: &str) -> Option<(f64, usize)> {
        self.params
            .iter()
            .find(|(k, _, _)| k == key)
            .map(|(_, v, l)| (*v, *l))
    }
}

fn parse_channel(text: &str) -> std::result::Result<Channel, String> {
    let Some((name, unit)) = text.rsplit_once(',') else {
        return Err(format!("channel `{text}` has no `,unit`"));
    };
    let name = name.trim().to_ascii_lowercase();
    let unit = unit.trim().to_ascii_lowercase();
    let need = |u: &str, ch: Channel| {
        if unit == u {
            Ok(ch)
        } else {
            Err(format!("channel `{text}`: unit `{unit}`, expected `{u}`"))
        }
    };
    if let Some(rest) = name.strip_prefix("long section") {
        let rest = rest.trim();
        if let Some(at) = rest.strip_prefix("at v") {
            let v = at
                .trim()
                .strip_prefix('=')
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("channel `{text}`: expected `at v = <number>`"))?;
            return need(
                "m",
                Channel::Section {
                    index: None,
                    v: Some(v),
                },
            );
        }
        let n = rest
            .parse::<usize>()
            .ok()
            .filter(|n| *n >= 1)
            .ok_or_else(|| format!("channel `{text}`: expected a long section number from 1"))?;
        return need(
            "m",
            Channel::Section {
                index: Some(n),
                v: None,
            },
        );
    }
    if let Some(rest) = name.strip_prefix("reference line") {
        return match rest.trim() {
            "u" => need("m", Channel::Reference("u")),
            "x" => need("m", Channel::Reference("x")),
            "y" => need("m", Channel::Reference("y")),
            "phi" => need("rad", Channel::Reference("phi")),
            "banking" => need("m/m", Channel::Reference("banking")),
            "slope" => need("m/m", Channel::Reference("slope")),
            other => Err(format!("unknown reference line channel `{other}`")),
        };
    }
    Err(format!("unknown channel `{text}`"))
}

impl Header {
    /// A `KEY = value` line of `$ROAD_CRG`: a finite number, each key once.
    fn add_param(&mut self, path: &Path, content: &str, line_no: usize) -> Result<()> {
        let perr = |message: String| parse_error(path, line_no, message);
        let Some((k, v)) = content.split_once('=') else {
            return Err(perr(format!(
                "expected `KEY = value`, found `{}`",
                crate::limits::excerpt(content, crate::limits::EXCERPT_BYTES)
            )));
        };
        let key = k.trim().to_ascii_uppercase();
        let value: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| perr(format!("{key} `{}` is not a finite number", v.trim())))?;
        if let Some((_, _, first)) = self.params.iter().find(|(k2, _, _)| *k2 == key) {
            return Err(perr(format!(
                "{key} is given twice (first on line {first}); parameters must be unique"
            )));
        }
        self.params.push((key, value, line_no));
        Ok(())
    }

    /// A line of `$KD_DEFINITION`: the format (`#:`), a channel (`D:`) or a unit (`U:`).
    fn add_definition(&mut self, path: &Path, content: &str, line_no: usize) -> Result<()> {
        let perr = |message: String| parse_error(path, line_no, message);
        if let Some(f) = content.strip_prefix("#:") {
            let code: String = f.trim().chars().take(4).collect();
            self.variant = Some(code.parse().map_err(perr)?);
        } else if let Some(d) = content.strip_prefix("D:") {
            self.channels
                .push((parse_channel(d).map_err(perr)?, line_no));
        } else if !content.starts_with("U:") {
            return Err(perr(format!(
                "expected `#:`, `D:` or `U:` in $KD_DEFINITION, found `{}`",
                crate::limits::excerpt(content, crate::limits::EXCERPT_BYTES)
            )));
        }
        Ok(())
    }
}

/// Parses the text header up to the `$$` line.
fn parse_header(path: &Path, bytes: &[u8]) -> Result<Header> {
    let perr = |line: usize, message: String| parse_error(path, line, message);
    let mut h = Header {
        params: Vec::new(),
        channels: Vec::new(),
        variant: None,
        notes: Vec::new(),
        data_start: 0,
        data_line: 0,
    };
    let mut section: Option<String> = None;
    let mut pos = 0;
    let mut line_no = 0;
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i + 1);
        line_no += 1;
        let raw: String = bytes[pos..end].iter().map(|&b| b as char).collect();
        pos = end;
        let line = raw.trim_end_matches(['\r', '\n']);
        if line.starts_with("$$") {
            h.data_start = pos;
            h.data_line = line_no + 1;
            return Ok(h);
        }
        if let Some(rest) = line.strip_prefix('$') {
            let kw: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            section = (!kw.is_empty()).then(|| kw.to_ascii_uppercase());
            continue;
        }
        let Some(sec) = section.as_deref() else {
            continue;
        };
        if sec == "CT" || line.starts_with('*') {
            continue;
        }
        let content = line.split('!').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        match sec {
            "ROAD_CRG" => h.add_param(path, content, line_no)?,
            "KD_DEFINITION" => h.add_definition(path, content, line_no)?,
            "ROAD_CRG_MODS" => {
                return Err(perr(
                    line_no,
                    "$ROAD_CRG_MODS modifiers are not supported (the heights would be modified); refused".into(),
                ));
            }
            "ROAD_CRG_FILE" => {
                return Err(perr(
                    line_no,
                    "$ROAD_CRG_FILE references to other files are not supported".into(),
                ));
            }
            other => {
                let note = format!("section ${other} ignored");
                if !h.notes.contains(&note) {
                    h.notes.push(note);
                }
            }
        }
    }
    Err(ProfileError::Format {
        path: path.to_path_buf(),
        message: "no `$$$$` line ending the header: not an OpenCRG file, or truncated".into(),
    })
}

/// `v` of every long section channel, as `(v, column)` sorted by `v`, and the spacing.
fn sections(path: &Path, h: &Header) -> Result<(Vec<(f64, usize)>, f64)> {
    let fmt = |m: String| ProfileError::Format {
        path: path.to_path_buf(),
        message: m,
    };
    let secs: Vec<(usize, &Channel, usize)> = h
        .channels
        .iter()
        .enumerate()
        .filter(|(_, (c, _))| matches!(c, Channel::Section { .. }))
        .map(|(col, (c, l))| (col, c, *l))
        .collect();
    if secs.is_empty() {
        return Err(fmt(
            "$KD_DEFINITION defines no `D:long section` channel: no road heights".into(),
        ));
    }
    let by_index = secs
        .iter()
        .filter(|(_, c, _)| matches!(c, Channel::Section { index: Some(_), .. }))
        .count();
    if by_index != 0 && by_index != secs.len() {
        return Err(fmt(
            "long sections are defined both by number and by `at v =`; use one".into(),
        ));
    }
    let n = secs.len();
    let mut out: Vec<(f64, usize)>;
    let dv;
    if by_index == n {
        let mut idx: Vec<(usize, usize, usize)> = secs
            .iter()
            .map(|(col, c, l)| match c {
                Channel::Section { index: Some(i), .. } => (*i, *col, *l),
                _ => unreachable!(),
            })
            .collect();
        idx.sort();
        for (k, (i, _, l)) in idx.iter().enumerate() {
            if *i != k + 1 {
                return Err(ProfileError::Parse {
                    path: path.to_path_buf(),
                    line: *l,
                    message: format!(
                        "long section {i}: the {n} long sections must be numbered 1 to {n}"
                    ),
                });
            }
        }
        let right = h.get("LONG_SECTION_V_RIGHT").map(|p| p.0);
        let left = h.get("LONG_SECTION_V_LEFT").map(|p| p.0);
        let inc = h.get("LONG_SECTION_V_INCREMENT").map(|p| p.0);
        let (r, d) = match (right, left, inc) {
            (Some(r), _, Some(d)) => (r, d),
            (Some(r), Some(l), None) if n > 1 => (r, (l - r) / (n - 1) as f64),
            (None, Some(l), Some(d)) => (l - (n - 1) as f64 * d, d),
            _ if n == 1 => (right.or(left).unwrap_or(0.0), f64::NAN),
            _ => {
                return Err(fmt(
                    "long sections by number need LONG_SECTION_V_RIGHT and LONG_SECTION_V_INCREMENT (or V_LEFT) in $ROAD_CRG".into(),
                ));
            }
        };
        if n > 1 && !(d.is_finite() && d > 0.0) {
            return Err(fmt(format!(
                "LONG_SECTION_V_INCREMENT = {d}: must be positive"
            )));
        }
        if let (Some(l), Some(r), true) = (left, right, n > 1) {
            let want = r + (n - 1) as f64 * d;
            if (l - want).abs() > 1e-6 * (l - r).abs().max(d) {
                return Err(fmt(format!(
                    "LONG_SECTION_V_LEFT = {l} but {n} long sections from V_RIGHT = {r} by V_INCREMENT = {d} end at {want}"
                )));
            }
        }
        out = idx
            .iter()
            .map(|(i, col, _)| (r + (*i - 1) as f64 * d, *col))
            .collect();
        dv = d;
    } else {
        out = secs
            .iter()
            .map(|(col, c, _)| match c {
                Channel::Section { v: Some(v), .. } => (*v, *col),
                _ => unreachable!(),
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        dv = if n > 1 {
            let d = (out[n - 1].0 - out[0].0) / (n - 1) as f64;
            for w in out.windows(2) {
                let step = w[1].0 - w[0].0;
                if d.is_nan() || d <= 0.0 || (step - d).abs() > 1e-3 * d {
                    return Err(fmt(format!(
                        "long sections at v = {} and {} are {step} m apart, the mean spacing is {d} m: only uniformly spaced long sections are supported",
                        w[0].0, w[1].0
                    )));
                }
            }
            d
        } else {
            f64::NAN
        };
    }
    Ok((out, dv))
}

/// The values of the road data, `nch` a row, NaN kept.
fn road_data(
    path: &Path,
    bytes: &[u8],
    h: &Header,
    variant: CrgVariant,
    rows: Option<usize>,
) -> Result<Vec<f64>> {
    let nch = h.channels.len();
    let data = &bytes[h.data_start..];
    if variant.binary() {
        let w = variant.width();
        let vals: Vec<f64> = data
            .chunks_exact(w)
            .map(|c| match w {
                4 => f32::from_be_bytes(c.try_into().expect("4 bytes")) as f64,
                _ => f64::from_be_bytes(c.try_into().expect("8 bytes")),
            })
            .collect();
        let n = match rows {
            Some(n) => {
                if n.checked_mul(nch).is_none_or(|need| need > vals.len()) {
                    return Err(ProfileError::Format {
                        path: path.to_path_buf(),
                        message: format!(
                            "{} bytes of {} data hold {} values; {n} cross sections of {nch} channels need {}: truncated",
                            data.len(),
                            variant.code(),
                            vals.len(),
                            n * nch
                        ),
                    });
                }
                n
            }
            None => {
                // Trailing rows of NaN are the padding of the last record.
                let mut n = vals.len() / nch;
                while n > 0 && vals[(n - 1) * nch..n * nch].iter().all(|v| v.is_nan()) {
                    n -= 1;
                }
                n
            }
        };
        if let Some(k) = vals[n * nch..].iter().position(|v| !v.is_nan()) {
            return Err(ProfileError::Format {
                path: path.to_path_buf(),
                message: format!(
                    "value {} after the {n} cross sections is a number, not NaN padding: the file holds more rows than REFERENCE_LINE_END_U says",
                    n * nch + k
                ),
            });
        }
        return Ok(vals[..n * nch].to_vec());
    }
    text_data(path, data, h.data_line, nch, variant, rows)
}

fn text_data(
    path: &Path,
    data: &[u8],
    first_line: usize,
    nch: usize,
    variant: CrgVariant,
    rows: Option<usize>,
) -> Result<Vec<f64>> {
    let (w, per) = (variant.width(), variant.per_record());
    let perr = |line: usize, message: String| ProfileError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text: String = data.iter().map(|&b| b as char).collect();
    let records: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (first_line + i, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty())
        .collect();
    let per_row = nch.div_ceil(per);
    if records.len() % per_row != 0 {
        let (line, _) = records[records.len() - records.len() % per_row];
        return Err(perr(
            line,
            format!(
                "incomplete last row: each cross section of {nch} channels takes {per_row} records of {} data",
                variant.code()
            ),
        ));
    }
    let nrows = records.len() / per_row;
    if let Some(n) = rows.filter(|n| *n != nrows) {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "REFERENCE_LINE_END_U gives {n} cross sections, the {} data hold {nrows}",
                variant.code()
            ),
        });
    }
    let mut out = Vec::with_capacity(nrows * nch);
    for (k, (line, rec)) in records.iter().enumerate() {
        let fields = (nch - (k % per_row) * per).min(per);
        if !rec.is_ascii() || rec.len() < fields * w {
            return Err(perr(
                *line,
                format!(
                    "expected {fields} numbers in fields of {w} characters ({} characters), found {} characters",
                    fields * w,
                    rec.chars().count()
                ),
            ));
        }
        for f in 0..fields {
            let s = rec[f * w..(f + 1) * w].trim();
            let v = if s.starts_with('*') {
                f64::NAN
            } else {
                s.replace(['D', 'd'], "e")
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| perr(*line, format!("field {} `{s}` is not a number", f + 1)))?
            };
            out.push(v);
        }
    }
    Ok(out)
}

/// Reads an OpenCRG file's grid, NaN kept (module doc).
pub fn read_crg_grid(path: &Path) -> Result<CrgGrid> {
    let bytes = std::fs::read(path).map_err(|source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut h = parse_header(path, &bytes)?;
    let fmt = |m: String| ProfileError::Format {
        path: path.to_path_buf(),
        message: m,
    };
    let (du, _) = h
        .get("REFERENCE_LINE_INCREMENT")
        .ok_or_else(|| fmt("$ROAD_CRG has no REFERENCE_LINE_INCREMENT (mandatory)".into()))?;
    if du.is_nan() || du <= 0.0 {
        return Err(fmt(format!(
            "REFERENCE_LINE_INCREMENT = {du}: must be positive"
        )));
    }
    unsupported(path, &mut h)?;
    let variant = h.variant.unwrap_or_else(|| {
        h.notes
            .push("no `#:` data format: KRBI, the specification's default".into());
        CrgVariant::Krbi
    });
    let (secs, dv) = sections(path, &h)?;
    let u0 = h.get("REFERENCE_LINE_START_U").map_or(0.0, |p| p.0);
    let rows = h
        .get("REFERENCE_LINE_END_U")
        .map(|(e, _)| ((e - u0) / du).round().max(0.0) as usize + 1);
    let vals = road_data(path, &bytes, &h, variant, rows)?;
    let nch = h.channels.len();
    let nrows = vals.len() / nch;
    if nrows < 2 {
        return Err(fmt(format!(
            "{nrows} cross sections: at least 2 are needed"
        )));
    }
    for (col, (c, line)) in h.channels.iter().enumerate() {
        if let Channel::Reference(name @ ("banking" | "slope")) = c {
            if let Some(k) = (0..nrows).find(|k| {
                let v = vals[k * nch + col];
                v.is_finite() && v != 0.0
            }) {
                return Err(ProfileError::Parse {
                    path: path.to_path_buf(),
                    line: *line,
                    message: format!(
                        "reference line {name} is {} at cross section {k}: {name} is not supported (the heights would be wrong)",
                        vals[k * nch + col]
                    ),
                });
            }
        }
        if let Channel::Reference(name) = c {
            // The first heading is ignored by the specification (it has no predecessor).
            let curved = *name == "phi"
                && (1..nrows).any(|k| {
                    let v = vals[k * nch + col];
                    v.is_finite() && v != 0.0
                });
            h.notes.push(if curved {
                "heading channel: a curved reference line; the grid is read in u/v, its x/y layout is not reconstructed".to_string()
            } else {
                format!("reference line {name} channel read and not used")
            });
        }
    }
    let mut z = Array2::from_elem((secs.len(), nrows), f64::NAN);
    for (l, (_, col)) in secs.iter().enumerate() {
        for k in 0..nrows {
            z[[l, k]] = vals[k * nch + col];
        }
    }
    Ok(CrgGrid {
        variant,
        u0,
        du,
        v: secs.iter().map(|(v, _)| *v).collect::<Vec<_>>(),
        z,
        notes: {
            let mut n = h.notes;
            if dv.is_nan() && secs.len() > 1 {
                n.push("long section spacing unknown".into());
            }
            n
        },
    })
}

/// Refuses banking, slope, modifiers; notes the reference line's geometry and elevation.
fn unsupported(path: &Path, h: &mut Header) -> Result<()> {
    for key in [
        "REFERENCE_LINE_START_B",
        "REFERENCE_LINE_END_B",
        "REFERENCE_LINE_START_S",
        "REFERENCE_LINE_END_S",
    ] {
        if let Some((v, line)) = h.get(key).filter(|(v, _)| *v != 0.0) {
            return Err(ProfileError::Parse {
                path: path.to_path_buf(),
                line,
                message: format!(
                    "{key} = {v}: banking and slope are not supported (the heights would be wrong)"
                ),
            });
        }
    }
    let z0 = h.get("REFERENCE_LINE_START_Z").map_or(0.0, |p| p.0);
    if let Some((z1, line)) = h.get("REFERENCE_LINE_END_Z").filter(|(z1, _)| *z1 != z0) {
        return Err(ProfileError::Parse {
            path: path.to_path_buf(),
            line,
            message: format!(
                "REFERENCE_LINE_END_Z = {z1} differs from START_Z = {z0}: a sloped reference line is not supported"
            ),
        });
    }
    let zoff = h.get("REFERENCE_LINE_OFFSET_Z").map_or(0.0, |p| p.0);
    if z0 != 0.0 || zoff != 0.0 {
        h.notes.push(format!(
            "reference line elevation START_Z = {z0} m, OFFSET_Z = {zoff} m not added: heights are relative to the reference line"
        ));
    }
    for key in [
        "REFERENCE_LINE_START_PHI",
        "REFERENCE_LINE_END_PHI",
        "REFERENCE_LINE_OFFSET_PHI",
    ] {
        if let Some((v, _)) = h.get(key).filter(|(v, _)| *v != 0.0) {
            h.notes.push(format!(
                "{key} = {v} rad: the reference line's x/y layout is not reconstructed"
            ));
        }
    }
    Ok(())
}

/// Reads an OpenCRG file (module doc), filling `rep`.
pub fn read_crg(path: &Path, opts: &ReadOptions, rep: &mut ReadReport) -> Result<SurfaceData> {
    let mut g = read_crg_grid(path)?;
    rep.columns.push(format!(
        "#:{}: {} long sections x {} cross sections",
        g.variant.code(),
        g.z.nrows(),
        g.z.ncols()
    ));
    rep.unit("x", "m", 1.0, "OpenCRG is in metres");
    rep.unit("y", "m", 1.0, "OpenCRG is in metres");
    rep.unit("z", "m", 1.0, "OpenCRG is in metres");
    rep.values = g.z.len();
    rep.missing = g.z.iter().filter(|v| v.is_nan()).count();
    // Long sections that are NaN over their whole length at a border.
    let all_nan = |z: &Array2<f64>, l: usize| z.row(l).iter().all(|v| v.is_nan());
    let (mut lo, mut hi) = (0, g.z.nrows());
    while lo < hi && all_nan(&g.z, lo) {
        lo += 1;
    }
    while hi > lo && all_nan(&g.z, hi - 1) {
        hi -= 1;
    }
    if lo == hi {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "every road height is NaN".into(),
        });
    }
    if lo > 0 || hi < g.z.nrows() {
        rep.note(format!(
            "{} border long sections without any value dropped",
            g.z.nrows() - (hi - lo)
        ));
        g.z = g.z.select(ndarray::Axis(0), &(lo..hi).collect::<Vec<_>>());
        g.v = g.v[lo..hi].to_vec();
    }
    if let Some(k) = (0..g.z.ncols()).find(|&k| g.z.column(k).iter().all(|v| v.is_nan())) {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "cross section {k} (u = {} m) has no valid value; the specification requires one",
                g.u0 + k as f64 * g.du
            ),
        });
    }
    for n in g.notes.drain(..) {
        rep.note(n);
    }
    for (l, mut row) in g.z.rows_mut().into_iter().enumerate() {
        if row.iter().any(|v| v.is_nan()) {
            let mut r = row.to_vec();
            fill_dropouts(&mut r, g.du, &opts.dropouts).map_err(|e| ProfileError::Format {
                path: path.to_path_buf(),
                message: format!("long section at v = {} m cannot be filled: {e}", g.v[l]),
            })?;
            row.iter_mut().zip(r).for_each(|(a, b)| *a = b);
        }
    }
    let identical = (1..g.z.nrows()).all(|l| g.z.row(l) == g.z.row(0));
    if identical {
        if g.z.nrows() > 1 {
            rep.note(format!(
                "{} identical long sections: read as one profile",
                g.z.nrows()
            ));
        }
        let z = g.z.row(0).to_vec();
        let n = z.len() as f64;
        return Ok(SurfaceData::Profile(MeasuredProfile {
            profile: Profile::new(g.du, z)?,
            x0: g.u0,
            dropout_fraction: rep.missing as f64 / (n * g.v.len() as f64),
            longest_gap: 0.0,
            trimmed: None,
        }));
    }
    let dv = (g.v[g.v.len() - 1] - g.v[0]) / (g.v.len() - 1) as f64;
    Surface::new(g.du, dv, g.z).map(SurfaceData::Surface)
}
