//! Reading a long text profile piece by piece, in bounded memory.
//!
//! [`ProfileStream`] reads the same column files as [`super::csv_text`] (a `z` column at
//! [`ReadOptions::dx`], or `x,z` columns binned to [`ReadOptions::dx`]) and hands out the
//! uniform, dropout-filled heights in pieces, identical to the profile the in-memory reader
//! returns. The head of the file (its first 256 KiB) goes through the in-memory table reader,
//! which finds the separator, decimal mark, header, units and columns; the rest is read in
//! blocks of [`BLOCK`] bytes cut at a line end, whose lines are parsed with those settings
//! (each field once, nothing allocated a line), the pieces of a block in parallel (rayon),
//! then handed out in order. Dropout gaps are filled as they close, with the
//! same interpolation; the limit on the dropout fraction, a property of the whole file, is
//! checked by [`ProfileStream::finish`].
//!
//! Not streamed ([`ProfileStream::open`] returns `None`, and the caller reads the file in
//! memory): gzip and UTF-16 files, surfaces, `x,z` columns without [`ReadOptions::dx`] (their
//! spacing is a property of the whole file) and [`ReadOptions::resample_dx`]. Differences
//! from the in-memory reader, on files it would refuse or reorder: `x,z` rows must come in
//! order of `x` (the in-memory reader sorts them), and a line that is not numbers ends the
//! data (a trailer, which may hold no line of numbers).

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use super::csv_text::{Layout, layout, scale};
use super::report::ReadReport;
use rayon::prelude::*;

use super::table::{Separator, parse_number, parse_table, strip_comment};
use super::units::split_name_unit;
use super::{ReadOptions, check_spacing};
use crate::{ProfileError, Result};

/// Bytes of the head read by the in-memory table reader.
const HEAD: usize = 256 * 1024;

/// Bytes of text parsed at a time after the head (more when a line is longer).
pub const BLOCK: usize = 4 << 20;

/// Bytes of a block parsed by one task.
const PIECE_BYTES: usize = 256 * 1024;

/// One line of the body, parsed.
#[derive(Debug, Clone, Copy)]
enum Line {
    /// Blank or a comment.
    Skip,
    /// All numbers, with the table's field count: `x` (0 without an `x` column) and `z`,
    /// in the file's units.
    Row(f64, f64),
    /// Not a line of numbers.
    Text,
}

/// How the lines of the body are parsed: the head's separator, decimal mark and columns.
#[derive(Debug, Clone, Copy)]
struct LineFormat {
    separator: Separator,
    decimal_comma: bool,
    ncols: usize,
    x_col: Option<usize>,
    z_col: usize,
}

impl LineFormat {
    /// One line, as the in-memory table reader reads a data line: `ncols` fields that are
    /// all numbers (or one more that is empty, a trailing separator).
    fn parse(&self, line: &str) -> Line {
        if let Some(parsed) = self.parse_plain(line) {
            return parsed;
        }
        let text = strip_comment(line);
        if text.is_empty() {
            return Line::Skip;
        }
        let (mut x, mut z) = (0.0, f64::NAN);
        let mut all_numbers = true;
        let mut extra_empty = true;
        let mut k = 0;
        let count = self.separator.each_field(text, |f| {
            if k < self.ncols {
                match parse_number(f, self.decimal_comma) {
                    Some(v) => {
                        if k == self.z_col {
                            z = v;
                        }
                        if Some(k) == self.x_col {
                            x = v;
                        }
                    }
                    None => all_numbers = false,
                }
            } else if k == self.ncols {
                extra_empty = f.is_empty();
            }
            k += 1;
        });
        let count_ok = count == self.ncols || (count == self.ncols + 1 && extra_empty);
        if count_ok && all_numbers {
            Line::Row(x, z)
        } else {
            Line::Text
        }
    }

    /// The common line, parsed byte by byte: `ncols` fields of digits, signs, points and
    /// exponents, with a decimal point, between single separators (or runs of blanks for a
    /// whitespace table), nothing else but a final `\r`, the numbers parsed by
    /// `lexical-core` (correctly rounded, as `str::parse`). `None` for any other line,
    /// which [`Self::parse`] then reads the general way; on the lines it takes, both give
    /// the same numbers.
    fn parse_plain(&self, line: &str) -> Option<Line> {
        let sep = match self.separator {
            _ if self.decimal_comma => return None,
            Separator::Comma => b',',
            Separator::Semicolon => b';',
            Separator::Tab => b'\t',
            Separator::Whitespace => b' ',
            Separator::Mixed => return None,
        };
        let blanks = self.separator == Separator::Whitespace;
        let bytes = line.as_bytes();
        let end = bytes.len() - usize::from(bytes.last() == Some(&b'\r'));
        let (mut x, mut z) = (0.0, f64::NAN);
        let mut k = 0;
        let mut i = 0;
        while i < end {
            if blanks && matches!(bytes[i], b' ' | b'\t') {
                i += 1;
                continue;
            }
            let start = i;
            while i < end && matches!(bytes[i], b'0'..=b'9' | b'.' | b'-' | b'+' | b'e' | b'E') {
                i += 1;
            }
            if i == start || k == self.ncols {
                return None;
            }
            let v: f64 = lexical_core::parse(&bytes[start..i]).ok()?;
            if k == self.z_col {
                z = v;
            }
            if Some(k) == self.x_col {
                x = v;
            }
            k += 1;
            if i < end {
                match bytes[i] {
                    b' ' | b'\t' if blanks => {}
                    b if b == sep && !blanks => {
                        i += 1;
                        if i == end {
                            return None;
                        }
                    }
                    _ => return None,
                }
            }
        }
        (k == self.ncols).then_some(Line::Row(x, z))
    }

    /// The lines of a block of whole lines, in order; pieces of [`PIECE_BYTES`] cut at line
    /// ends are parsed in parallel.
    fn parse_block(&self, text: &str) -> Vec<Line> {
        let mut pieces = Vec::with_capacity(text.len() / PIECE_BYTES + 1);
        let mut rest = text;
        while rest.len() > PIECE_BYTES {
            let cut = rest.as_bytes()[PIECE_BYTES..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(rest.len(), |i| PIECE_BYTES + i + 1);
            let (a, b) = rest.split_at(cut);
            pieces.push(a);
            rest = b;
        }
        if !rest.is_empty() {
            pieces.push(rest);
        }
        let parsed: Vec<Vec<Line>> = pieces
            .par_iter()
            .map(|piece| piece.lines().map(|l| self.parse(l)).collect())
            .collect();
        parsed.concat()
    }
}

/// What [`ProfileStream::finish`] reports about the whole file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamReport {
    /// Samples of the uniform profile.
    pub samples: usize,
    /// Fraction of the samples that were dropouts (0..1).
    pub dropout_fraction: f64,
    /// Longest filled gap (m).
    pub longest_gap: f64,
}

/// A text profile read piece by piece (module documentation).
#[derive(Debug)]
pub struct ProfileStream {
    path: PathBuf,
    reader: BufReader<File>,
    total_bytes: u64,
    bytes_read: u64,
    /// Line number of the next line to read (one-based).
    line_no: usize,
    format: LineFormat,
    /// Parsed lines of the current block not yet handed out.
    lines: std::vec::IntoIter<Line>,
    /// The start of a line whose end is in the next block.
    carry: Vec<u8>,
    /// Set once the file's last byte was read.
    eof: bool,
    /// Column of `x` (for `x,z`), column of `z`, and their scales to metres.
    x_col: Option<(usize, f64)>,
    z_col: (usize, f64),
    dx: f64,
    opts: ReadOptions,
    /// Head rows not yet handed out: `(x, z)` in metres.
    head_rows: std::vec::IntoIter<(f64, f64)>,
    /// Binning of `x,z` rows: the first position, the open bin and its sum and count.
    x0: Option<f64>,
    last_x: f64,
    bin: usize,
    bin_sum: f64,
    bin_count: u32,
    /// Gap filling: the last valid height, the open run of dropouts (count, first index).
    last_valid: Option<f64>,
    gap: usize,
    gap_start: usize,
    samples: usize,
    missing: usize,
    longest: usize,
    /// Set once a line that is not numbers was met (the trailer).
    trailer: Option<usize>,
}

impl ProfileStream {
    /// Opens `path`; `Ok(None)` when the file is not a column profile this reader streams
    /// (module documentation).
    pub fn open(path: &Path, opts: &ReadOptions) -> Result<Option<Self>> {
        let io = |e: std::io::Error| ProfileError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        if opts.resample_dx.is_some() {
            return Ok(None);
        }
        let file = File::open(path).map_err(io)?;
        let total_bytes = file.metadata().map_err(io)?.len();
        let mut reader = BufReader::with_capacity(1 << 20, file);
        let mut head = Vec::with_capacity(HEAD);
        (&mut reader)
            .take(HEAD as u64)
            .read_to_end(&mut head)
            .map_err(io)?;
        if head.starts_with(&[0x1f, 0x8b])
            || head.starts_with(&[0xff, 0xfe])
            || head.starts_with(&[0xfe, 0xff])
        {
            return Ok(None);
        }
        // Whole lines only: the rest of the last one is read with the body.
        let mut bytes_read = head.len() as u64;
        if head.len() == HEAD {
            let cut = head.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let mut rest = head.split_off(cut);
            let mut line = Vec::new();
            reader.read_until(b'\n', &mut line).map_err(io)?;
            rest.extend_from_slice(&line);
            bytes_read += line.len() as u64;
            head.extend_from_slice(&rest);
        }
        let Ok(text) = String::from_utf8(head) else {
            return Ok(None);
        };
        let head_lines = text.lines().count();
        let table = parse_table(path, &text)?;
        let names = match &table.header {
            None => None,
            Some((line, _, fields)) => {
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
                Some(v)
            }
        };
        let names = names.as_deref();
        let mut rep = ReadReport::default();
        let (x_col, z_col) = match layout(&table, names, &mut rep) {
            Layout::Z(cz) => (None, (cz, scale(names, cz, "z", opts, &mut rep))),
            Layout::Xz(cx, cz) => (
                Some((cx, scale(names, cx, "x", opts, &mut rep))),
                (cz, scale(names, cz, "z", opts, &mut rep)),
            ),
            _ => return Ok(None),
        };
        let Some(dx) = opts.dx else {
            if x_col.is_none() {
                return Err(ProfileError::Format {
                    path: path.to_path_buf(),
                    message: "a single column of heights needs the sample spacing: give --dx (m)"
                        .into(),
                });
            }
            return Ok(None);
        };
        let dx = check_spacing("dx", dx)?;
        // The head's rows, checked as the in-memory reader checks its columns.
        let mut rows = Vec::with_capacity(table.nrows());
        for r in 0..table.nrows() {
            let line = table.row_lines[r];
            let z = table.get(r, z_col.0);
            let x = match x_col {
                Some((cx, _)) => table.get(r, cx),
                None => 0.0,
            };
            check_value(path, line, z, z_col.0, "z", true)?;
            if let Some((cx, _)) = x_col {
                check_value(path, line, x, cx, "x", false)?;
            }
            rows.push((x * x_col.map_or(1.0, |c| c.1), z * z_col.1));
        }
        // Lines after the head's last data row: a trailer if the head ended with one.
        let trailer = table.trailer.first().map(|(l, _)| *l);
        Ok(Some(Self {
            path: path.to_path_buf(),
            reader,
            total_bytes,
            bytes_read,
            line_no: head_lines + 1,
            format: LineFormat {
                separator: table.separator,
                decimal_comma: table.decimal_comma,
                ncols: table.ncols,
                x_col: x_col.map(|c| c.0),
                z_col: z_col.0,
            },
            lines: Vec::new().into_iter(),
            carry: Vec::new(),
            eof: false,
            x_col,
            z_col,
            dx,
            opts: opts.clone(),
            head_rows: rows.into_iter(),
            x0: None,
            last_x: f64::NEG_INFINITY,
            bin: 0,
            bin_sum: 0.0,
            bin_count: 0,
            last_valid: None,
            gap: 0,
            gap_start: 0,
            samples: 0,
            missing: 0,
            longest: 0,
            trailer,
        }))
    }

    /// Sample spacing of the profile (m).
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Size of the file (bytes).
    pub fn total_bytes(&self) -> u64 {
        self.total_bytes
    }

    /// Bytes read so far.
    pub fn bytes_read(&self) -> u64 {
        self.bytes_read
    }

    /// Appends about `want` heights (m) to `out`, fewer at the end of the file; returns how
    /// many were appended, 0 once the file is exhausted (a trailing run of dropouts is
    /// handed out by [`Self::finish`]).
    pub fn read(&mut self, out: &mut Vec<f64>, want: usize) -> Result<usize> {
        let before = out.len();
        while out.len() - before < want {
            let Some((x, z)) = self.next_row()? else {
                break;
            };
            self.row(x, z, out)?;
        }
        Ok(out.len() - before)
    }

    /// The next data row `(x, z)` in metres, `None` at the end.
    fn next_row(&mut self) -> Result<Option<(f64, f64)>> {
        if let Some(r) = self.head_rows.next() {
            return Ok(Some(r));
        }
        loop {
            let Some(line) = self.lines.next() else {
                if !self.next_block()? {
                    return Ok(None);
                }
                continue;
            };
            let line_no = self.line_no;
            self.line_no += 1;
            match (self.trailer, line) {
                (_, Line::Skip) => {}
                (None, Line::Row(x, z)) => {
                    check_value(&self.path, line_no, z, self.z_col.0, "z", true)?;
                    if let Some((cx, _)) = self.x_col {
                        check_value(&self.path, line_no, x, cx, "x", false)?;
                    }
                    return Ok(Some((
                        x * self.x_col.map_or(1.0, |c| c.1),
                        z * self.z_col.1,
                    )));
                }
                (Some(trailer), Line::Row(..)) => {
                    return Err(ProfileError::Parse {
                        path: self.path.clone(),
                        line: trailer,
                        message: "a line that is not numbers amid the data".into(),
                    });
                }
                (None, Line::Text) => self.trailer = Some(line_no),
                (Some(_), Line::Text) => {}
            }
        }
    }

    /// Reads and parses the next block of whole lines; `false` at the end of the file.
    fn next_block(&mut self) -> Result<bool> {
        if self.eof {
            return Ok(false);
        }
        let io = |path: &Path, e: std::io::Error| ProfileError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let mut buf = std::mem::take(&mut self.carry);
        loop {
            let before = buf.len();
            let n = (&mut self.reader)
                .take(BLOCK as u64)
                .read_to_end(&mut buf)
                .map_err(|e| io(&self.path, e))?;
            self.bytes_read += n as u64;
            if n < BLOCK {
                self.eof = true;
                break;
            }
            // Whole lines only: the start of the last one waits for the next block.
            if let Some(i) = buf[before..].iter().rposition(|&b| b == b'\n') {
                self.carry = buf.split_off(before + i + 1);
                break;
            }
        }
        let text = std::str::from_utf8(&buf).map_err(|e| {
            io(
                &self.path,
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "line {} is not UTF-8 text",
                        self.line_no
                            + buf[..e.valid_up_to()]
                                .iter()
                                .filter(|&&b| b == b'\n')
                                .count()
                    ),
                ),
            )
        })?;
        self.lines = self.format.parse_block(text).into_iter();
        Ok(true)
    }

    /// One row into the uniform profile: binning, then gap filling.
    fn row(&mut self, x: f64, z: f64, out: &mut Vec<f64>) -> Result<()> {
        if self.x_col.is_none() {
            // The in-memory reader bins `r dx` into bins of its own: one value a bin, summed
            // from 0.
            let v = if z.is_nan() { z } else { (0.0 + z) / 1.0 };
            return self.sample(v, out);
        }
        if self.x0.is_some() && x < self.last_x {
            return Err(ProfileError::Format {
                path: self.path.clone(),
                message: format!(
                    "positions decrease at line {}: a streamed profile must be sorted by x",
                    self.line_no - 1
                ),
            });
        }
        let x0 = *self.x0.get_or_insert(x);
        self.last_x = x;
        let m = ((x - x0) / self.dx).round() as usize;
        while self.bin < m {
            self.close_bin(out)?;
        }
        if !z.is_nan() {
            self.bin_sum += z;
            self.bin_count += 1;
        }
        Ok(())
    }

    fn close_bin(&mut self, out: &mut Vec<f64>) -> Result<()> {
        let v = if self.bin_count == 0 {
            f64::NAN
        } else {
            self.bin_sum / self.bin_count as f64
        };
        self.bin += 1;
        self.bin_sum = 0.0;
        self.bin_count = 0;
        self.sample(v, out)
    }

    /// One sample of the uniform profile: a dropout opens or extends a gap, a valid height
    /// closes it (filled as [`crate::clean::fill_dropouts`] fills it).
    fn sample(&mut self, v: f64, out: &mut Vec<f64>) -> Result<()> {
        let r = self.samples;
        self.samples += 1;
        if v.is_nan() {
            if self.gap == 0 {
                self.gap_start = r;
            }
            self.gap += 1;
            self.missing += 1;
            return Ok(());
        }
        if self.gap > 0 {
            self.check_gap()?;
            match self.last_valid {
                Some(za) => {
                    let span = (self.gap + 1) as f64;
                    for k in 1..=self.gap {
                        out.push(za + (v - za) * k as f64 / span);
                    }
                }
                None => out.extend(std::iter::repeat_n(v, self.gap)),
            }
            self.gap = 0;
        }
        self.last_valid = Some(v);
        out.push(v);
        Ok(())
    }

    fn check_gap(&mut self) -> Result<()> {
        self.longest = self.longest.max(self.gap);
        let length = self.gap as f64 * self.dx;
        let limit = self.opts.dropouts.max_gap;
        if length > limit * (1.0 + 1e-9) {
            return Err(ProfileError::Format {
                path: self.path.clone(),
                message: format!(
                    "dropout gap of {:.3} mm at x = {:.3} mm exceeds the limit {:.3} mm (--max-gap)",
                    length * 1e3,
                    (self.gap_start as f64 * self.dx + self.x0.unwrap_or(0.0)) * 1e3,
                    limit * 1e3
                ),
            });
        }
        Ok(())
    }

    /// Ends the file: appends the heights still held (the last bin, a trailing gap) to `out`
    /// and checks the whole file's dropout fraction.
    pub fn finish(mut self, out: &mut Vec<f64>) -> Result<StreamReport> {
        if self.x_col.is_some() && self.x0.is_some() {
            self.close_bin(out)?;
        }
        if self.samples < 2 {
            return Err(ProfileError::Format {
                path: self.path.clone(),
                message: format!("expected at least 2 samples, found {}", self.samples),
            });
        }
        let fraction = self.missing as f64 / self.samples as f64;
        if self.gap > 0 {
            self.check_gap()?;
            match self.last_valid {
                Some(za) => out.extend(std::iter::repeat_n(za, self.gap)),
                None => {
                    return Err(ProfileError::Format {
                        path: self.path.clone(),
                        message: format!(
                            "dropout fraction {:.1} % exceeds the limit {:.1} %",
                            100.0,
                            self.opts.dropouts.max_fraction * 100.0
                        ),
                    });
                }
            }
        }
        if fraction > self.opts.dropouts.max_fraction {
            return Err(ProfileError::Format {
                path: self.path.clone(),
                message: format!(
                    "dropout fraction {:.1} % exceeds the limit {:.1} %",
                    fraction * 100.0,
                    self.opts.dropouts.max_fraction * 100.0
                ),
            });
        }
        Ok(StreamReport {
            samples: self.samples,
            dropout_fraction: if self.missing == 0 { 0.0 } else { fraction },
            longest_gap: self.longest as f64 * self.dx,
        })
    }
}

/// The in-memory reader's check of one value: NaN only for heights, never infinite.
fn check_value(path: &Path, line: usize, v: f64, c: usize, what: &str, nan_ok: bool) -> Result<()> {
    if v.is_infinite() || (v.is_nan() && !nan_ok) {
        return Err(ProfileError::Parse {
            path: path.to_path_buf(),
            line,
            message: format!(
                "{what} in column {} is {}",
                c + 1,
                if v.is_nan() { "missing" } else { "not finite" }
            ),
        });
    }
    Ok(())
}
