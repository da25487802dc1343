//! Format detection by content.
//!
//! The first bytes decide, in this order:
//!
//! 1. zip magic `PK\x03\x04` and an entry `main.xml` → [`Format::X3p`] (a zip without
//!    `main.xml` is an error: not an X3P file);
//! 2. first line starting `aISO`, `aBCR`, `bISO` or `bBCR` → [`Format::Sdf`];
//! 3. first line starting `Road Name` and a `*****DATA*****` line among the first 12 →
//!    [`Format::Captif`];
//! 4. text whose data lines (after `#` comments, blank lines and one header line of
//!    non-numbers) hold one or two numeric fields → [`Format::Csv`]; three or more →
//!    [`Format::Grid`] (one surface row a line). A header `x,z` or `z` is CSV whatever
//!    follows.
//!
//! Anything else (binary data, text without numbers) is a [`ProfileError::Format`] naming
//! the file and suggesting `--format`.

use std::io::Read;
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

/// Detects the format of a file from its content (module documentation).
pub fn detect_format(path: &Path) -> Result<Format> {
    let io = |source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut head = Vec::with_capacity(16 << 10);
    std::fs::File::open(path)
        .map_err(io)?
        .take(16 << 10)
        .read_to_end(&mut head)
        .map_err(io)?;
    let unknown = |why: &str| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!(
            "unknown format ({why}); expected X3P, SDF, CAPTIF .dat, CSV or grid text; give --format"
        ),
    };
    if head.starts_with(b"PK\x03\x04") {
        let mut zip = super::x3p::open_archive(path)?;
        return if zip.by_name("main.xml").is_ok() {
            Ok(Format::X3p)
        } else {
            Err(ProfileError::Format {
                path: path.to_path_buf(),
                message: "a zip archive without main.xml: not an X3P file".into(),
            })
        };
    }
    if head.is_empty() {
        return Err(unknown("the file is empty"));
    }
    for magic in [&b"aISO"[..], b"aBCR", b"bISO", b"bBCR"] {
        if head.starts_with(magic) {
            return Ok(Format::Sdf);
        }
    }
    // Text from here on; a NUL byte means binary.
    if head.contains(&0) {
        return Err(unknown("binary content"));
    }
    // The last line may be cut by the 16 KiB window: drop it unless the file is shorter.
    let text = String::from_utf8_lossy(&head);
    let mut lines: Vec<&str> = text.lines().collect();
    if head.len() == 16 << 10 && lines.len() > 1 {
        lines.pop();
    }
    let first = lines
        .first()
        .map(|l| l.trim_start_matches('\u{feff}'))
        .unwrap_or("");
    if first.starts_with("Road Name")
        && lines
            .iter()
            .take(12)
            .any(|l| l.trim().starts_with("*****DATA*****"))
    {
        return Ok(Format::Captif);
    }
    let mut header_seen = false;
    let mut widths = Vec::new();
    for l in &lines {
        let l = match l.find('#') {
            Some(i) => &l[..i],
            None => l,
        }
        .trim();
        if l.is_empty() {
            continue;
        }
        let fields: Vec<&str> = if l.contains([',', ';']) {
            l.split([',', ';']).map(str::trim).collect()
        } else {
            l.split_whitespace().collect()
        };
        let numeric =
            |s: &str| s.is_empty() || s.eq_ignore_ascii_case("nan") || s.parse::<f64>().is_ok();
        if fields.iter().all(|f| numeric(f)) {
            widths.push(fields.len());
            if widths.len() >= 20 {
                break;
            }
        } else if !header_seen && widths.is_empty() {
            header_seen = true;
            let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
            if names == ["x", "z"] || names == ["z"] {
                return Ok(Format::Csv);
            }
        } else {
            return Err(unknown(&format!(
                "a line that is not numbers: `{}`",
                l.chars().take(40).collect::<String>()
            )));
        }
    }
    match widths.iter().copied().max() {
        None => Err(unknown("no numeric data")),
        Some(1 | 2) => Ok(Format::Csv),
        Some(_) => Ok(Format::Grid),
    }
}
