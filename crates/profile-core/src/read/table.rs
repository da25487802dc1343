//! Columns of numbers in a text file, as instruments and spreadsheets write them.
//!
//! The layout found, in this order:
//!
//! 1. **Comments and blank lines.** `#` starts a comment anywhere on a line; a line starting
//!    with `%` or `//` is a comment; blank lines are skipped.
//! 2. **Separator and decimal mark.** Tried in this order: tab, semicolon, comma, whitespace
//!    with a decimal point, then tab, semicolon, whitespace with a decimal comma
//!    (`0,125;1,5`), then a per-line choice (commas or semicolons when the line has one,
//!    else whitespace) for files that mix them. The one under which most of the last 400
//!    lines are all numbers with one field count wins (the first on a tie). A decimal comma
//!    is thus only used when the file says so by its own lines: fields such as `0,5` in a
//!    file whose separator is not a comma.
//! 3. **Data block**: from the last line of numbers back to the nearest line with no number
//!    in it. That line is the **header** when it has as many fields as the data, and
//!    metadata otherwise; every line before it is **metadata** (the key/value block that
//!    stylus profilometers write before their data). Lines after the last data line are a
//!    **trailer** (ignored, counted).
//! 4. **Checks**, each a [`ProfileError::Parse`] naming the line: every data line has the
//!    field count of the first; a line amid the data that is not all numbers names its first
//!    field that is not a number, and so does a line between the header and the first data
//!    line (a bad first row); a line before the header with the data's field count and
//!    only numbers means the header is in fact a bad line amid the data; a trailer line with
//!    the data's field count, or that is all numbers under any separator, is a bad last line,
//!    not a trailer.
//!
//! A field that is empty or `NaN` (any case) is a missing value (NaN); quotes around a field
//! are removed. When every data line ends with an empty field (a trailing separator), that
//! column is dropped.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{ProfileError, Result};

/// Field separator of a text table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Separator {
    /// Tab.
    Tab,
    /// Semicolon.
    Semicolon,
    /// Comma.
    Comma,
    /// Runs of spaces or tabs.
    Whitespace,
    /// Per line: commas and semicolons when the line has one, else whitespace (files that
    /// mix them from line to line).
    Mixed,
}

impl Separator {
    /// The fields of a line, trimmed and unquoted.
    pub fn split(self, line: &str) -> Vec<&str> {
        match self {
            Self::Tab => line.split('\t').map(field).collect(),
            Self::Semicolon => line.split(';').map(field).collect(),
            Self::Comma => line.split(',').map(field).collect(),
            Self::Whitespace => line.split_whitespace().map(field).collect(),
            Self::Mixed if line.contains([',', ';']) => line.split([',', ';']).map(field).collect(),
            Self::Mixed => line.split_whitespace().map(field).collect(),
        }
    }
}

impl std::fmt::Display for Separator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Tab => "tab",
            Self::Semicolon => "semicolon",
            Self::Comma => "comma",
            Self::Whitespace => "whitespace",
            Self::Mixed => "comma, semicolon or whitespace",
        })
    }
}

impl Separator {
    /// Calls `f` on each field of a line, trimmed and unquoted, as [`Self::split`] returns
    /// them, without collecting them; returns the number of fields.
    pub fn each_field<'a>(self, line: &'a str, mut f: impl FnMut(&'a str)) -> usize {
        let mut n = 0;
        let mut visit = |s: &'a str| {
            n += 1;
            f(field(s));
        };
        match self {
            Self::Tab => line.split('\t').for_each(&mut visit),
            Self::Semicolon => line.split(';').for_each(&mut visit),
            Self::Comma => line.split(',').for_each(&mut visit),
            Self::Whitespace => line.split_whitespace().for_each(&mut visit),
            Self::Mixed if line.contains([',', ';']) => line.split([',', ';']).for_each(&mut visit),
            Self::Mixed => line.split_whitespace().for_each(&mut visit),
        }
        n
    }
}

/// A field trimmed and without surrounding quotes.
fn field(f: &str) -> &str {
    let t = f.trim();
    t.strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(t)
        .trim()
}

/// The line without its comment, trimmed (module doc, step 1).
pub fn strip_comment(line: &str) -> &str {
    let l = line.trim_start_matches('\u{feff}');
    let l = match l.find('#') {
        Some(i) => &l[..i],
        None => l,
    }
    .trim();
    if l.starts_with('%') || l.starts_with("//") {
        ""
    } else {
        l
    }
}

/// A field as a number: `None` when it is not one; NaN for an empty field or `nan`.
pub fn parse_number(f: &str, decimal_comma: bool) -> Option<f64> {
    if f.is_empty() {
        return Some(f64::NAN);
    }
    let lower = f.trim_start_matches(['+', '-']);
    if lower.eq_ignore_ascii_case("nan") {
        return Some(f64::NAN);
    }
    // Words that Rust would parse but no instrument means as a number here.
    if lower.eq_ignore_ascii_case("infinity") {
        return Some(f64::INFINITY);
    }
    if decimal_comma && f.contains(',') {
        if f.contains('.') || f.matches(',').count() > 1 {
            return None;
        }
        return f.replace(',', ".").parse().ok();
    }
    f.parse().ok()
}

/// The numeric table of a text file (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The field separator.
    pub separator: Separator,
    /// True when numbers use a decimal comma.
    pub decimal_comma: bool,
    /// Columns of every data line.
    pub ncols: usize,
    /// The header line: its one-based line number, the line and its fields.
    pub header: Option<(usize, String, Vec<String>)>,
    /// Metadata lines before the data: line number and text.
    pub metadata: Vec<(usize, String)>,
    /// Lines after the data that were ignored.
    pub trailer: Vec<(usize, String)>,
    /// One-based line number of each data row.
    pub row_lines: Vec<usize>,
    /// The values, `ncols` a row, row after row (NaN for missing values).
    pub values: Vec<f64>,
}

impl Table {
    /// Number of data rows.
    pub fn nrows(&self) -> usize {
        self.row_lines.len()
    }

    /// Value `c` of row `r`.
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.values[r * self.ncols + c]
    }
}

/// One line of the file after comments are removed.
enum Kind {
    Skip,
    /// All fields are numbers; `last_empty` when the last field was empty.
    Data {
        values: Vec<f64>,
        last_empty: bool,
    },
    /// Some field is not a number; `first_bad` is its index, `numeric` whether any is one.
    Text {
        fields: usize,
        first_bad: usize,
        numeric: bool,
    },
}

fn classify(line: &str, sep: Separator, dc: bool) -> Kind {
    if line.is_empty() {
        return Kind::Skip;
    }
    let fields = sep.split(line);
    let mut values = Vec::with_capacity(fields.len());
    let mut first_bad = None;
    let mut numeric = false;
    for (k, f) in fields.iter().enumerate() {
        match parse_number(f, dc) {
            Some(v) => {
                numeric |= !f.is_empty();
                values.push(v);
            }
            None => {
                first_bad.get_or_insert(k);
            }
        }
    }
    match first_bad {
        None => Kind::Data {
            last_empty: fields.last().is_some_and(|f| f.is_empty()),
            values,
        },
        Some(first_bad) => Kind::Text {
            fields: fields.len(),
            first_bad,
            numeric,
        },
    }
}

/// Number of lines of `lines` that are all numbers with the field count of the last such
/// line.
fn data_lines(lines: &[&str], sep: Separator, dc: bool) -> usize {
    let mut count = None;
    let mut n = 0;
    for l in lines.iter().rev() {
        if let Kind::Data { values, .. } = classify(l, sep, dc) {
            match count {
                None => {
                    count = Some(values.len());
                    n = 1;
                }
                Some(c) if c == values.len() => n += 1,
                Some(_) => {}
            }
        }
    }
    n
}

/// Chooses the separator and decimal mark (module doc, step 2).
fn choose_separator(lines: &[&str]) -> Option<(Separator, bool)> {
    let tail = &lines[lines.len().saturating_sub(400)..];
    let mut best = None;
    let mut best_run = 0;
    for (sep, dc) in [
        (Separator::Tab, false),
        (Separator::Semicolon, false),
        (Separator::Comma, false),
        (Separator::Whitespace, false),
        (Separator::Tab, true),
        (Separator::Semicolon, true),
        (Separator::Whitespace, true),
        (Separator::Mixed, false),
    ] {
        let run = data_lines(tail, sep, dc);
        if run > best_run {
            best_run = run;
            best = Some((sep, dc));
        }
    }
    best
}

/// Reads the numeric table of `text` (module doc). `path` names the file in errors.
pub fn parse_table(path: &Path, text: &str) -> Result<Table> {
    let raw: Vec<&str> = text.lines().collect();
    let lines: Vec<&str> = raw.iter().map(|l| strip_comment(l)).collect();
    let Some((sep, dc)) = choose_separator(&lines) else {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: "no lines of numbers found: expected columns of numbers (x,z or z) or rows of heights".into(),
        });
    };
    let kinds: Vec<Kind> = lines.iter().map(|l| classify(l, sep, dc)).collect();
    let t = Classified {
        path,
        lines: &lines,
        kinds: &kinds,
        sep,
    };
    let b = t.block();
    let Kind::Data { values, .. } = &kinds[b.first] else {
        unreachable!()
    };
    let mut ncols = values.len();
    let trailing_empty = ncols > 1
        && kinds[b.first..=b.last].iter().all(|k| match k {
            Kind::Data { last_empty, .. } => *last_empty,
            _ => true,
        });
    let Body {
        mut metadata,
        row_lines,
        values: mut out,
    } = t.body(&b, ncols)?;
    if trailing_empty {
        out = out
            .chunks_exact(ncols)
            .flat_map(|r| r[..ncols - 1].iter().copied())
            .collect();
        ncols -= 1;
    }
    let header = t.header(b.start, ncols, trailing_empty, &mut metadata)?;
    let trailer = t.trailer(b.last, ncols)?;
    Ok(Table {
        separator: sep,
        decimal_comma: dc,
        ncols,
        header,
        metadata,
        trailer,
        row_lines,
        values: out,
    })
}

/// The lines of a file, comments stripped, each classified under the chosen separator.
struct Classified<'a> {
    path: &'a Path,
    lines: &'a [&'a str],
    kinds: &'a [Kind],
    sep: Separator,
}

/// What the block holds: metadata lines before its first data line, the one-based line of
/// each data row, the values row after row.
struct Body {
    metadata: Vec<(usize, String)>,
    row_lines: Vec<usize>,
    values: Vec<f64>,
}

/// The data block: lines `start..=last`, the first data line `first`.
struct Block {
    start: usize,
    first: usize,
    last: usize,
}

impl Classified<'_> {
    fn err(&self, i: usize, message: String) -> ProfileError {
        ProfileError::Parse {
            path: self.path.to_path_buf(),
            line: i + 1,
            message,
        }
    }

    /// The block ending at the last data line, back to the nearest line with no number in it
    /// (step 3).
    fn block(&self) -> Block {
        let is_data = |k: &Kind| matches!(k, Kind::Data { .. });
        let last = self
            .kinds
            .iter()
            .rposition(is_data)
            .expect("a run was found");
        let mut start = last;
        while start > 0 {
            match &self.kinds[start - 1] {
                Kind::Text { numeric: false, .. } => break,
                _ => start -= 1,
            }
        }
        let first = (start..=last)
            .find(|&i| is_data(&self.kinds[i]))
            .expect("the last data line is in the block");
        Block { start, first, last }
    }

    /// The block's lines before its first data line (metadata), the one-based line of each
    /// data row and their values, every row checked to have `ncols` numbers.
    fn body(&self, b: &Block, ncols: usize) -> Result<Body> {
        let lines = self.lines;
        let mut metadata: Vec<(usize, String)> = Vec::new();
        let mut row_lines = Vec::new();
        let mut out = Vec::new();
        for i in b.start..=b.last {
            match &self.kinds[i] {
                Kind::Skip => {}
                Kind::Text { .. } if i < b.first => metadata.push((i + 1, lines[i].to_string())),
                Kind::Text { first_bad, .. } => {
                    let f = self.sep.split(lines[i]);
                    return Err(self.err(
                        i,
                        format!(
                            "expected a number in field {} of {}, found `{}`",
                            first_bad + 1,
                            f.len(),
                            crate::limits::excerpt(f[*first_bad], crate::limits::EXCERPT_BYTES)
                        ),
                    ));
                }
                Kind::Data { values, .. } => {
                    if values.len() != ncols {
                        return Err(self.err(
                            i,
                            format!(
                                "expected {} fields as on line {}, found {}: `{}`",
                                ncols,
                                b.first + 1,
                                values.len(),
                                lines[i]
                            ),
                        ));
                    }
                    row_lines.push(i + 1);
                    out.extend_from_slice(values);
                }
            }
        }
        Ok(Body {
            metadata,
            row_lines,
            values: out,
        })
    }

    /// The header on the line before the block when its fields match the columns, else
    /// one more metadata line; the lines above it are metadata. A header that is really a
    /// bad line amid the data is an error (step 4).
    fn header(
        &self,
        start: usize,
        ncols: usize,
        trailing_empty: bool,
        metadata: &mut Vec<(usize, String)>,
    ) -> Result<Option<(usize, String, Vec<String>)>> {
        if start == 0 {
            return Ok(None);
        }
        let lines = self.lines;
        let h = start - 1;
        let fields: Vec<String> = self
            .sep
            .split(lines[h])
            .iter()
            .map(|s| s.to_string())
            .collect();
        let nf = fields.len()
            - usize::from(trailing_empty && fields.last().is_some_and(|f| f.is_empty()));
        let data_before = self.kinds[..h].iter().any(|k| match k {
            Kind::Data { values, .. } => values.len() == ncols + usize::from(trailing_empty),
            _ => false,
        });
        if data_before {
            return Err(self.err(
                h,
                format!(
                    "expected a number, found `{}` amid the data (lines of numbers before and after it)",
                    crate::limits::excerpt(lines[h], crate::limits::EXCERPT_BYTES)
                ),
            ));
        }
        let mut header = None;
        if nf == ncols {
            // With a header, a line between it and the first data line is a bad first row.
            if let Some((line, text)) = metadata.first() {
                return Err(self.err(
                    line - 1,
                    format!(
                        "expected a number between the header and the data, found `{}`",
                        crate::limits::excerpt(text, crate::limits::EXCERPT_BYTES)
                    ),
                ));
            }
            header = Some((h + 1, lines[h].to_string(), fields[..nf].to_vec()));
        } else {
            metadata.insert(0, (h + 1, lines[h].to_string()));
        }
        for i in (0..h).rev() {
            if !lines[i].is_empty() {
                metadata.insert(0, (i + 1, lines[i].to_string()));
            }
        }
        Ok(header)
    }

    /// The text lines after the block, ignored; a line of numbers or a line of `ncols`
    /// fields there is an error.
    fn trailer(&self, last: usize, ncols: usize) -> Result<Vec<(usize, String)>> {
        let (lines, sep) = (self.lines, self.sep);
        let mut trailer = Vec::new();
        for i in last + 1..lines.len() {
            if let Kind::Text {
                fields, first_bad, ..
            } = &self.kinds[i]
            {
                let numeric_line = Separator::Mixed.split(lines[i]).iter().all(|f| {
                    !f.is_empty()
                        && (parse_number(f, false).is_some() || parse_number(f, true).is_some())
                });
                if numeric_line {
                    return Err(self.err(
                        i,
                        format!(
                            "a line of numbers after the data that does not fit its layout ({ncols} fields, {sep} separated): `{}`",
                            lines[i]
                        ),
                    ));
                }
                if *fields == ncols {
                    let f = sep.split(lines[i]);
                    return Err(self.err(
                        i,
                        format!(
                            "expected a number, found `{}` after the data",
                            crate::limits::excerpt(f[*first_bad], crate::limits::EXCERPT_BYTES)
                        ),
                    ));
                }
                trailer.push((i + 1, lines[i].to_string()));
            }
        }
        Ok(trailer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(text: &str) -> Result<Table> {
        parse_table(Path::new("t.csv"), text)
    }

    #[test]
    fn separators_and_decimal_marks() {
        let cases = [
            ("x,z\n0,1.5\n1,2.5\n", Separator::Comma, false),
            ("x;z\n0;1,5\n1;2,5\n", Separator::Semicolon, true),
            ("x\tz\n0\t1,5\n1\t2,5\n", Separator::Tab, true),
            ("x z\n0 1.5\n1  2.5\n", Separator::Whitespace, false),
            ("0 1,5\n1 2,5\n", Separator::Whitespace, true),
        ];
        for (text, sep, dc) in cases {
            let tb = t(text).unwrap();
            assert_eq!(
                (tb.separator, tb.decimal_comma, tb.ncols),
                (sep, dc, 2),
                "{text}"
            );
            assert_eq!(tb.values, vec![0.0, 1.5, 1.0, 2.5], "{text}");
        }
    }

    #[test]
    fn header_metadata_trailer() {
        let text =
            "Title,scan 1\nScan Length,2000,um\n\nLateral(um),Raw(A)\n0,1\n1,2\nEnd of data\n";
        let tb = t(text).unwrap();
        assert_eq!(tb.header.as_ref().unwrap().0, 4);
        assert_eq!(tb.metadata.len(), 2);
        assert_eq!(tb.trailer.len(), 1);
        assert_eq!(tb.row_lines, vec![5, 6]);
        // Trailing separators are dropped.
        let tb = t("x,z,\n0,1,\n1,2,\n").unwrap();
        assert_eq!((tb.ncols, tb.values.len()), (2, 4));
        // A bad number amid one column names its line.
        match t("z\n1\nabc\n2\n") {
            Err(ProfileError::Parse { line: 3, .. }) => {}
            other => panic!("{other:?}"),
        }
        match t("x,z\n0,1\n1,2\n2,abc\n") {
            Err(ProfileError::Parse { line: 4, .. }) => {}
            other => panic!("{other:?}"),
        }
    }
}
