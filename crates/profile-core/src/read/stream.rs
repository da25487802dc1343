//! Reading a long text profile piece by piece, in bounded memory.
//!
//! [`ProfileStream`] reads the same column files as [`super::csv_text`] (a `z` column at
//! [`ReadOptions::dx`], or `x,z` columns binned to [`ReadOptions::dx`]) and hands out the
//! uniform, dropout-filled heights in pieces, identical to the profile the in-memory reader
//! returns. The head of the file (its first 256 KiB) goes through the in-memory table reader,
//! which finds the separator, decimal mark, header, units and columns; the rest is read in
//! blocks of [`BLOCK`] bytes cut at a line end, by a thread of the stream that works one
//! block ahead of the one handed out. The pieces of [`PIECE_BYTES`] of a block are parsed in
//! parallel (rayon) with the head's settings, each field once, in place. A piece whose lines
//! are all plain rows (numbers between single separators) becomes its rows in metres, and
//! for `x,z` columns one row a bin (each row's bin one more than the row's before, as the
//! in-memory reader's binning computes it, checked as the row is read):
//! such rows are handed out by copying their heights, with only the first rows of the piece
//! (and any row while a gap is open) through the binning and gap filling of every row. Any
//! other piece (comments, blank lines, dropouts, text, two rows in a bin, skipped bins)
//! becomes its lines, checked as UTF-8 and read one by one, with the same result. Dropout
//! gaps are filled as they close, with the same interpolation; the limit on the dropout
//! fraction, a property of the whole file, is checked by [`ProfileStream::finish`].
//!
//! # Numbers
//!
//! A field's number is the one `str::parse` gives, bit for bit. A survey's fields are short
//! decimals (`123456.7000,-0.0281`), and those are read here by Clinger's fast path: the
//! digits, at most 19 of them, into an integer `m`, the `f` digits after the point
//! counted, and, when `m` is at most `2^53` and no exponent follows,
//!
//! $$ v = \pm \frac{m}{10^{f}} , $$
//!
//! one correctly rounded division of two numbers exact in `f64` (`m <= 2^53`, and `10^f`
//! for `f <= 22`), hence the correctly rounded value of the decimal itself. Any other field
//! (an exponent, more digits, `inf`, text) goes to `lexical-core`'s partial parse, which is
//! also correctly rounded. The fast path is written here beside `lexical-core` because
//! `lexical-core` was most of a survey's CPU: `perf record` of `tyre-contact envelope
//! --jsonl` on 10^7 samples put 62 % of the CPU in the row parser, most of it
//! `lexical_core::parse_partial`, about 79 ns a number; the fast path, with the row's
//! separators, line end and bin checked in the same pass, halves the reader's time
//! (`docs/limits.md`, "Long surveys"). Tests compare it with `str::parse` and with
//! `lexical-core` on random decimals, and the rows it reads with those of the line-by-line
//! reader.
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

use super::csv_text::{Layout, column_names, layout, scale};
use super::report::ReadReport;
use rayon::prelude::*;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use super::table::{Separator, Table, parse_number, parse_table, strip_comment};
use super::{ReadOptions, check_spacing};
use crate::{ProfileError, Result};

/// Bytes of the head read by the in-memory table reader.
const HEAD: usize = 256 * 1024;

/// Bytes of text parsed at a time after the head (more when a line is longer).
pub const BLOCK: usize = 4 << 20;

/// Bytes of a block parsed by one task (more when a line is longer): a piece ends with the
/// line that holds its last byte.
pub const PIECE_BYTES: usize = 256 * 1024;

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

/// A piece of the body, parsed.
#[derive(Debug)]
enum Piece {
    /// Every line a row of plain numbers (see [`LineFormat::parse_plain`]), in metres, and,
    /// for `x,z` columns, one row a bin: positions that do not decrease and bins that follow
    /// one another ([`LineFormat::parse_rows`]).
    Rows(Rows),
    /// Any other piece: its lines.
    Lines(Vec<Line>),
    /// A piece that is not UTF-8; `newlines` line ends precede the first bad byte in it.
    NotUtf8 { newlines: usize },
}

/// The rows of a [`Piece::Rows`]: `x` (empty without an `x` column) and `z`, in metres.
#[derive(Debug, Default)]
struct Rows {
    x: Vec<f64>,
    z: Vec<f64>,
}

/// How the lines of the body are parsed: the head's separator, decimal mark and columns,
/// and the scales and binning that [`LineFormat::parse_rows`] applies.
#[derive(Debug, Clone, Copy)]
struct LineFormat {
    separator: Separator,
    decimal_comma: bool,
    ncols: usize,
    x_col: Option<usize>,
    z_col: usize,
    /// Scales of `x` and `z` to metres.
    x_scale: f64,
    z_scale: f64,
    /// The first position (m) and the bin width (m) of `x,z` rows; `None` when the head has
    /// no row (every piece is then read as lines).
    bins: Option<(f64, f64)>,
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

    /// The lines of a piece of whole lines, in order, as `str::lines` cuts them and
    /// [`Self::parse`] reads them. The common line (numbers between single separators, see
    /// [`Self::parse_plain`]) is read straight from the bytes, its end found on the way;
    /// any other line is cut out and goes through [`Self::parse`].
    fn parse_piece(&self, piece: &str, out: &mut Vec<Line>) {
        let bytes = piece.as_bytes();
        let plain = self.plain_separator();
        let mut i = 0;
        while i < bytes.len() {
            if let Some(sep) = plain {
                if let Some((line, next)) = self.parse_plain_at(bytes, i, sep) {
                    out.push(line);
                    i = next;
                    continue;
                }
            }
            let end = bytes[i..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |k| i + k);
            let mut line = &piece[i..end];
            if end < bytes.len() {
                line = line.strip_suffix('\r').unwrap_or(line);
            }
            out.push(self.parse(line));
            i = end + 1;
        }
    }

    /// The separator byte of [`Self::parse_plain`]'s lines (a blank for a whitespace table),
    /// `None` when no line is read that way.
    fn plain_separator(&self) -> Option<u8> {
        match self.separator {
            _ if self.decimal_comma => None,
            Separator::Comma => Some(b','),
            Separator::Semicolon => Some(b';'),
            Separator::Tab => Some(b'\t'),
            Separator::Whitespace => Some(b' '),
            Separator::Mixed => None,
        }
    }

    /// [`Self::parse_plain`] of the line that starts at `bytes[i]`, read in place: the line
    /// and the start of the next one. A line ends at `\n`, `\r\n`, or the piece's end (a
    /// final `\r` there included).
    #[inline]
    fn parse_plain_at(&self, bytes: &[u8], mut i: usize, sep: u8) -> Option<(Line, usize)> {
        let blanks = self.separator == Separator::Whitespace;
        let (mut x, mut z) = (0.0, f64::NAN);
        let mut k = 0;
        loop {
            if blanks {
                while matches!(bytes.get(i), Some(b' ' | b'\t')) {
                    i += 1;
                }
                if let Some(next) = line_end(bytes, i) {
                    return (k == self.ncols && k > 0).then_some((Line::Row(x, z), next));
                }
            }
            if k == self.ncols {
                return None;
            }
            let (v, after) = field_number(bytes, i)
                .filter(|&(_, after)| is_field_end(bytes, after, sep, blanks))?;
            i = after;
            if k == self.z_col {
                z = v;
            }
            if Some(k) == self.x_col {
                x = v;
            }
            k += 1;
            if let Some(next) = line_end(bytes, i) {
                return (k == self.ncols).then_some((Line::Row(x, z), next));
            }
            match bytes[i] {
                b' ' | b'\t' if blanks => {}
                b if b == sep && !blanks => {
                    i += 1;
                    if line_end(bytes, i).is_some() {
                        return None;
                    }
                }
                _ => return None,
            }
        }
    }

    /// The rows of a piece of whole lines when every line is a plain row
    /// ([`Self::parse_plain_at`]) and, for `x,z` columns, the rows fill bins that follow one
    /// another (each row's bin `round((x - x0) / dx)` one more than the row's before, `x`
    /// not decreasing); `None` for any other piece, which is then read as lines. A row of
    /// short decimals between single separators is read by [`Self::exact_row`] and checked
    /// against its bin as it is read; any other line goes through [`Self::parse_plain_at`].
    fn parse_rows(&self, bytes: &[u8]) -> Option<Rows> {
        let sep = self.plain_separator()?;
        let blanks = self.separator == Separator::Whitespace;
        let has_x = self.x_col.is_some();
        // `x,z` rows are binned from the head's first row; without it the piece is lines
        let (x0, dx) = match self.bins {
            Some(bins) => bins,
            None if has_x => return None,
            None => (0.0, 1.0),
        };
        let lines = newlines(bytes) + 1;
        let mut rows = Rows {
            x: Vec::with_capacity(if has_x { lines } else { 0 }),
            z: Vec::with_capacity(lines),
        };
        let (mut last_x, mut last_bin) = (f64::NEG_INFINITY, None::<usize>);
        let mut i = 0;
        while i < bytes.len() {
            let fast = if blanks {
                None
            } else {
                self.exact_row(bytes, i, sep)
            };
            let (x, z, next) = match fast {
                Some(row) => row,
                None => match self.parse_plain_at(bytes, i, sep)? {
                    (Line::Row(x, z), next) => (x, z, next),
                    _ => return None,
                },
            };
            if has_x {
                let x = x * self.x_scale;
                let bin = bin_index((x - x0) / dx);
                if x < last_x || last_bin.is_some_and(|b| bin != b.wrapping_add(1)) {
                    return None;
                }
                (last_x, last_bin) = (x, Some(bin));
                rows.x.push(x);
            }
            rows.z.push(z * self.z_scale);
            i = next;
        }
        Some(rows)
    }

    /// The line at `bytes[i]` when it is `ncols` short decimals ([`exact_decimal`]) between
    /// single `sep` bytes (not blanks) and a line end (`\n`, `\r\n`, or the piece's end, a
    /// final `\r` there included): `x` (0 without an `x` column), `z` and the start of the
    /// next line, as [`Self::parse_plain_at`] reads it. `None` for any other line, which
    /// that then reads.
    #[inline(always)]
    fn exact_row(&self, bytes: &[u8], mut i: usize, sep: u8) -> Option<(f64, f64, usize)> {
        if self.ncols == 2 {
            // the two-column survey line, without the loop over the columns
            let (a, j) = exact_decimal(bytes, i)?;
            if bytes.get(j) != Some(&sep) {
                return None;
            }
            let (b, j) = exact_decimal(bytes, j + 1)?;
            let next = line_end(bytes, j)?;
            let z = if self.z_col == 0 { a } else { b };
            let x = match self.x_col {
                Some(0) => a,
                Some(_) => b,
                None => 0.0,
            };
            return Some((x, z, next));
        }
        let (mut x, mut z) = (0.0, f64::NAN);
        for k in 0..self.ncols {
            let (v, j) = exact_decimal(bytes, i)?;
            if k == self.z_col {
                z = v;
            }
            if Some(k) == self.x_col {
                x = v;
            }
            if k + 1 < self.ncols {
                if bytes.get(j) != Some(&sep) {
                    return None;
                }
                i = j + 1;
                continue;
            }
            return line_end(bytes, j).map(|next| (x, z, next));
        }
        None
    }

    /// The pieces of a block of whole lines, in order; pieces of [`PIECE_BYTES`] cut at line
    /// ends are parsed in parallel, each as rows ([`Self::parse_rows`], which read ASCII
    /// only) or else, checked as UTF-8, as lines.
    fn parse_block(&self, text: &[u8]) -> Vec<Piece> {
        let mut pieces = Vec::with_capacity(text.len() / PIECE_BYTES + 1);
        let mut rest = text;
        while rest.len() > PIECE_BYTES {
            let cut = rest[PIECE_BYTES..]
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
        pieces
            .par_iter()
            .map(|piece| {
                if let Some(rows) = self.parse_rows(piece) {
                    return Piece::Rows(rows);
                }
                let text = match std::str::from_utf8(piece) {
                    Ok(text) => text,
                    Err(e) => {
                        return Piece::NotUtf8 {
                            newlines: newlines(&piece[..e.valid_up_to()]),
                        };
                    }
                };
                // a line is at least two bytes
                let mut out = Vec::with_capacity(text.len() / 16);
                self.parse_piece(text, &mut out);
                Piece::Lines(out)
            })
            .collect()
    }
}

/// The start of the next line when a line ends at `bytes[j]` (`\n`, `\r\n`, or the end of
/// the text, a final `\r` there included); `None` when it does not end there.
#[inline(always)]
fn line_end(bytes: &[u8], j: usize) -> Option<usize> {
    match bytes.get(j) {
        None => Some(j),
        Some(b'\n') => Some(j + 1),
        Some(b'\r') => match bytes.get(j + 1) {
            None => Some(j + 1),
            Some(b'\n') => Some(j + 2),
            Some(_) => None,
        },
        Some(_) => None,
    }
}

/// `t.round() as usize` (rounding half away from zero, saturating, 0 for a negative `t` or
/// NaN), without the call to `round`: the integer part and whether the fraction, exact, is a
/// half or more.
#[inline]
fn bin_index(t: f64) -> usize {
    // negative, zero or NaN
    if t.is_nan() || t <= 0.0 {
        return 0;
    }
    // below 2^52 the integer part converts through i64, in one instruction each way, and
    // the fraction `t - i` is exact
    if t < 4_503_599_627_370_496.0 {
        let i = t as i64;
        return (i + i64::from(t - i as f64 >= 0.5)) as usize;
    }
    let i = t as usize;
    i.saturating_add(usize::from(t - i as f64 >= 0.5))
}

/// The line ends in `bytes`, counted in chunks that the compiler vectorises.
fn newlines(bytes: &[u8]) -> usize {
    let mut chunks = bytes.chunks_exact(128);
    let mut n = 0;
    for c in &mut chunks {
        n += usize::from(c.iter().fold(0u8, |a, &b| a + u8::from(b == b'\n')));
    }
    n + chunks.remainder().iter().filter(|&&b| b == b'\n').count()
}

/// Whether a number read up to `bytes[i]` ends its field there: at a separator (a blank for
/// a whitespace table), a line end or the end.
#[inline]
fn is_field_end(bytes: &[u8], i: usize, sep: u8, blanks: bool) -> bool {
    match bytes.get(i) {
        None | Some(b'\n' | b'\r') => true,
        Some(b' ' | b'\t') if blanks => true,
        Some(&b) => b == sep && !blanks,
    }
}

/// The finite number at `bytes[i]` and the index after it, correctly rounded, as
/// `str::parse` reads it: by [`exact_decimal`] when it is a short decimal, else by
/// `lexical-core`; `None` for anything else, which the caller then reads the general way
/// (words such as `NaN`, overflow, text).
#[inline]
fn field_number(bytes: &[u8], i: usize) -> Option<(f64, usize)> {
    match exact_decimal(bytes, i) {
        Some(parsed) => Some(parsed),
        None => lexical_number(bytes, i),
    }
}

/// Powers of ten that are exact in `f64` (`5^22 < 2^53`).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The decimal at `bytes[i]` when it is short: an optional sign, digits with at most one
/// point, at most 19 digits in all (a `u64` holds them) whose value `m` is at most `2^53`,
/// and no exponent after them; the value and the index after it. Then `m` and `10^f` (`f`
/// the digits after the point, at most 19) are exact in `f64` and one division rounds
/// their quotient correctly (Clinger's fast path), so the value is `str::parse`'s, bit for
/// bit. `None` for anything else (no digit, more digits, an exponent), which
/// [`lexical_number`] reads. The digits are read one byte at a time: eight at a time
/// (SWAR) measured slower on the survey's short runs (one to eight digits a run).
#[inline(always)]
fn exact_decimal(bytes: &[u8], i: usize) -> Option<(f64, usize)> {
    let first = *bytes.get(i)?;
    let neg = first == b'-';
    let mut j = i + usize::from(neg || first == b'+');
    let mut m = 0u64;
    let int = j;
    j = digit_run(bytes, j, &mut m);
    let mut digits = j - int;
    let mut frac = 0;
    if bytes.get(j) == Some(&b'.') {
        let start = j + 1;
        j = digit_run(bytes, start, &mut m);
        frac = j - start;
        digits += frac;
    }
    if digits == 0 || digits > 19 || m > 1 << 53 || matches!(bytes.get(j), Some(b'e' | b'E')) {
        return None;
    }
    // exact: `m <= 2^53` (and `m as i64` converts in one instruction)
    let v = (m as i64) as f64 / POW10[frac];
    // the sign set without a branch (`v` is +0 or more): `-` leads about one height in five
    // of a survey, a branch the processor mispredicts
    Some((f64::from_bits(v.to_bits() | (u64::from(neg) << 63)), j))
}

/// The run of decimal digits at `bytes[j]` appended to `m` (`m = 10^n m + run`, wrapping:
/// the caller refuses more than 19 digits); the index after the run.
#[inline(always)]
fn digit_run(bytes: &[u8], mut j: usize, m: &mut u64) -> usize {
    while let Some(&b) = bytes.get(j) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *m = m.wrapping_mul(10).wrapping_add(u64::from(d));
        j += 1;
    }
    j
}

/// The finite number at `bytes[i]` and the index after it, by `lexical-core`'s partial
/// parse (correctly rounded, as `str::parse`); `None` for anything else.
#[inline(never)]
fn lexical_number(bytes: &[u8], i: usize) -> Option<(f64, usize)> {
    let rest = bytes.get(i..)?;
    if !matches!(rest.first(), Some(b'0'..=b'9' | b'.' | b'-' | b'+')) {
        return None;
    }
    match lexical_core::parse_partial::<f64>(rest) {
        Ok((v, n)) if n > 0 && v.is_finite() => Some((v, i + n)),
        _ => None,
    }
}

/// A block of the body parsed by the reading thread: its pieces and its bytes.
type BlockResult = std::io::Result<(Vec<Piece>, u64)>;

/// The reading thread: the body in blocks of [`BLOCK`] bytes cut at a line end, each parsed
/// ([`LineFormat::parse_block`]) and sent in order; stops at the end of the file, at the
/// first error or piece that is not UTF-8 (sent) or when the stream is gone.
fn read_blocks(mut reader: BufReader<File>, format: LineFormat, send: SyncSender<BlockResult>) {
    let mut carry: Vec<u8> = Vec::new();
    loop {
        // room for the carried line and a block, so that the block is read in place
        let mut buf = Vec::with_capacity(carry.len() + BLOCK);
        buf.append(&mut carry);
        let mut bytes = 0u64;
        let mut eof = false;
        loop {
            let before = buf.len();
            let n = match (&mut reader).take(BLOCK as u64).read_to_end(&mut buf) {
                Ok(n) => n,
                Err(e) => {
                    let _ = send.send(Err(e));
                    return;
                }
            };
            bytes += n as u64;
            if n < BLOCK {
                eof = true;
                break;
            }
            // Whole lines only: the start of the last one waits for the next block.
            if let Some(i) = buf[before..].iter().rposition(|&b| b == b'\n') {
                carry = buf.split_off(before + i + 1);
                break;
            }
        }
        let pieces = format.parse_block(&buf);
        // the stream stops at a piece that is not UTF-8
        let stop = eof || pieces.iter().any(|p| matches!(p, Piece::NotUtf8 { .. }));
        if send.send(Ok((pieces, bytes))).is_err() || stop {
            return;
        }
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
    /// The parsed blocks of the body, from the reading thread.
    blocks: Receiver<BlockResult>,
    total_bytes: u64,
    bytes_read: u64,
    /// Line number of the next line to read (one-based).
    line_no: usize,
    /// Parsed lines of the current piece, the rows of the current piece and the next one to
    /// hand out, and the pieces of the block, not yet handed out.
    lines: std::vec::IntoIter<Line>,
    rows: Rows,
    rows_at: usize,
    pieces: std::vec::IntoIter<Piece>,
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

/// The head of the file, whole lines only (the rest of the last one is read with the body),
/// and the bytes read; `None` when it is compressed, UTF-16 or not UTF-8 text.
fn read_head(reader: &mut BufReader<File>) -> std::io::Result<Option<(String, u64)>> {
    let mut head = Vec::with_capacity(HEAD);
    reader.take(HEAD as u64).read_to_end(&mut head)?;
    if head.starts_with(&[0x1f, 0x8b])
        || head.starts_with(&[0xff, 0xfe])
        || head.starts_with(&[0xfe, 0xff])
    {
        return Ok(None);
    }
    let mut bytes_read = head.len() as u64;
    if head.len() == HEAD {
        let cut = head.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let mut rest = head.split_off(cut);
        let mut line = Vec::new();
        reader.read_until(b'\n', &mut line)?;
        rest.extend_from_slice(&line);
        bytes_read += line.len() as u64;
        head.extend_from_slice(&rest);
    }
    Ok(String::from_utf8(head).ok().map(|t| (t, bytes_read)))
}

/// The head's rows `(x, z)` scaled to metres, checked as the in-memory reader checks its
/// columns.
fn head_rows(
    path: &Path,
    table: &Table,
    x_col: Option<(usize, f64)>,
    z_col: (usize, f64),
) -> Result<Vec<(f64, f64)>> {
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
    Ok(rows)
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
        let Some((text, bytes_read)) = read_head(&mut reader).map_err(io)? else {
            return Ok(None);
        };
        let head_lines = text.lines().count();
        let table = parse_table(path, &text)?;
        let names = column_names(path, &table)?;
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
        let rows = head_rows(path, &table, x_col, z_col)?;
        // Lines after the head's last data row: a trailer if the head ended with one.
        let trailer = table.trailer.first().map(|(l, _)| *l);
        let format = LineFormat {
            separator: table.separator,
            decimal_comma: table.decimal_comma,
            ncols: table.ncols,
            x_col: x_col.map(|c| c.0),
            z_col: z_col.0,
            x_scale: x_col.map_or(1.0, |c| c.1),
            z_scale: z_col.1,
            // the first row's position is the first bin's
            bins: rows.first().map(|r| (r.0, dx)),
        };
        // The body is read and parsed a block ahead of the one handed out, by a thread of its
        // own; it ends when the file does or when the stream is dropped.
        let (send, blocks) = sync_channel(1);
        std::thread::Builder::new()
            .name("profile-stream".into())
            .spawn(move || read_blocks(reader, format, send))
            .map_err(io)?;
        Ok(Some(Self {
            path: path.to_path_buf(),
            blocks,
            total_bytes,
            bytes_read,
            line_no: head_lines + 1,
            lines: Vec::new().into_iter(),
            rows: Rows::default(),
            rows_at: 0,
            pieces: Vec::new().into_iter(),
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
            if let Some((x, z)) = self.head_rows.next() {
                self.row(x, z, out)?;
            } else if self.rows_at < self.rows.z.len() {
                self.take_rows(out, want - (out.len() - before))?;
            } else if let Some(line) = self.lines.next() {
                self.line(line, out)?;
            } else if let Some(piece) = self.pieces.next() {
                match piece {
                    Piece::Rows(rows) => {
                        self.rows = rows;
                        self.rows_at = 0;
                    }
                    Piece::Lines(lines) => self.lines = lines.into_iter(),
                    Piece::NotUtf8 { newlines } => {
                        return Err(ProfileError::Io {
                            path: self.path.clone(),
                            source: std::io::Error::new(
                                std::io::ErrorKind::InvalidData,
                                format!("line {} is not UTF-8 text", self.line_no + newlines),
                            ),
                        });
                    }
                }
            } else if !self.next_block()? {
                break;
            }
        }
        Ok(out.len() - before)
    }

    /// One line of a [`Piece::Lines`]: a row into the profile, a blank or comment skipped,
    /// the trailer's start noted.
    fn line(&mut self, line: Line, out: &mut Vec<f64>) -> Result<()> {
        let line_no = self.line_no;
        self.line_no += 1;
        match (self.trailer, line) {
            (_, Line::Skip) => {}
            (None, Line::Row(x, z)) => {
                check_value(&self.path, line_no, z, self.z_col.0, "z", true)?;
                if let Some((cx, _)) = self.x_col {
                    check_value(&self.path, line_no, x, cx, "x", false)?;
                }
                self.row(x * self.x_col.map_or(1.0, |c| c.1), z * self.z_col.1, out)?;
            }
            (Some(trailer), Line::Row(..)) => return Err(self.amid_the_data(trailer)),
            (None, Line::Text) => self.trailer = Some(line_no),
            (Some(_), Line::Text) => {}
        }
        Ok(())
    }

    fn amid_the_data(&self, trailer: usize) -> ProfileError {
        ProfileError::Parse {
            path: self.path.clone(),
            line: trailer,
            message: "a line that is not numbers amid the data".into(),
        }
    }

    /// Rows of the current [`Piece::Rows`] into the profile, about `budget` of them. The
    /// first row (which may close bins of earlier rows) and, for `x,z`, the second (whose
    /// bin may hold rows of the piece before), and any row while a gap is open, go through
    /// [`Self::row`]; after them each row closes the one-row bin of the row before (`x,z`)
    /// or is a sample (`z`), with no gap open, and the heights are copied as
    /// [`Self::close_bin`] and [`Self::sample`] would hand them out.
    fn take_rows(&mut self, out: &mut Vec<f64>, budget: usize) -> Result<()> {
        if let Some(trailer) = self.trailer {
            return Err(self.amid_the_data(trailer));
        }
        let has_x = self.x_col.is_some();
        let i = self.rows_at;
        let n = self.rows.z.len();
        if i < 1 + usize::from(has_x) || self.gap > 0 {
            self.rows_at += 1;
            self.line_no += 1;
            let x = if has_x { self.rows.x[i] } else { 0.0 };
            return self.row(x, self.rows.z[i], out);
        }
        let k = budget.clamp(1, n - i);
        // the heights handed out: a bin of one row, summed from 0 (`x,z`); one value a bin,
        // summed from 0 (`z`, as the in-memory reader bins `r dx`). The sum from 0 turns -0
        // into +0; the mean of one value (a division by one) is exact, so it is left out.
        let done = if has_x { i - 1..i - 1 + k } else { i..i + k };
        let z = &self.rows.z[done];
        out.extend(z.iter().map(|&z| 0.0 + z));
        self.last_valid = out.last().copied();
        self.samples += k;
        if has_x {
            self.bin += k;
            self.bin_sum = 0.0 + self.rows.z[i + k - 1];
            self.bin_count = 1;
            self.last_x = self.rows.x[i + k - 1];
        }
        self.rows_at += k;
        self.line_no += k;
        Ok(())
    }

    /// The next parsed block of whole lines; `false` at the end of the file.
    fn next_block(&mut self) -> Result<bool> {
        let io = |path: &Path, e: std::io::Error| ProfileError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        match self.blocks.recv() {
            // the reading thread is done
            Err(_) => Ok(false),
            Ok(Ok((pieces, bytes))) => {
                self.bytes_read += bytes;
                self.pieces = pieces.into_iter();
                Ok(true)
            }
            Ok(Err(e)) => Err(io(&self.path, e)),
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A field's number is `str::parse`'s, bit for bit, for every decimal `str::parse` reads;
    /// what is not a number is left to the general parser.
    #[test]
    fn field_numbers_are_those_of_str_parse() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut texts: Vec<String> = [
            "0",
            "-0",
            "-0.0",
            "0.0000",
            "7",
            "007.50",
            "1.5",
            "-1.2345",
            "9007199254740991",
            "9007199254740992",
            "0.9007199254740991",
            "1234567890123456789",
            "12345678901234567890",
            "0.0000000000000000000001",
            "0.00000000000000000000001",
            "1.",
            ".5",
            "1e5",
            "-",
            "",
            "1.7976931348623157",
            "4.9406564584124654",
            "123456.78901234567",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for _ in 0..20_000 {
            let digits = rng.random_range(1..=15);
            let point = rng.random_range(0..=digits);
            let mut s = String::new();
            if rng.random_bool(0.5) {
                s.push('-');
            }
            for k in 0..digits {
                if k == point && k > 0 {
                    s.push('.');
                }
                s.push(char::from(b'0' + rng.random_range(0..10u8)));
            }
            texts.push(s);
        }
        let mut read = 0;
        for t in &texts {
            let Ok(want) = t.parse::<f64>() else {
                continue;
            };
            let (v, end) = field_number(t.as_bytes(), 0).unwrap_or_else(|| panic!("{t}"));
            assert_eq!(end, t.len(), "{t}");
            assert_eq!(v.to_bits(), want.to_bits(), "{t}");
            read += 1;
        }
        assert!(read > 20_000, "{read} of {}", texts.len());
        for t in ["-", "", "+", "NaN", "inf", "-inf", "1e400", "x1"] {
            assert!(field_number(t.as_bytes(), 0).is_none(), "{t}");
        }
    }

    /// A decimal of random sign, digits on either side of the point (leading and trailing
    /// zeros among them), with or without the point, and an exponent now and then.
    fn decimal() -> impl proptest::strategy::Strategy<Value = String> {
        use proptest::prelude::*;
        (
            prop_oneof![Just(""), Just("-"), Just("+")],
            "[0-9]{0,20}",
            prop_oneof![Just(true), Just(false)],
            "[0-9]{0,20}",
            prop_oneof![
                4 => Just(String::new()),
                1 => "[eE][+-]?[0-9]{1,3}",
                1 => Just("e".to_string()),
            ],
        )
            .prop_map(|(sign, int, point, frac, exp)| {
                let point = if point { "." } else { "" };
                format!("{sign}{int}{point}{frac}{exp}")
            })
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]

        /// Every field `str::parse` reads as a finite number is read to its end with the same
        /// bits; what it does not read is not a number here either.
        #[test]
        fn field_number_is_str_parse(t in decimal()) {
            let got = field_number(t.as_bytes(), 0);
            match t.parse::<f64>() {
                Ok(want) if want.is_finite() => {
                    let (v, end) = got.unwrap_or_else(|| panic!("{t}"));
                    proptest::prop_assert_eq!(end, t.len(), "{}", t);
                    proptest::prop_assert_eq!(v.to_bits(), want.to_bits(), "{}", t);
                }
                // a prefix may be a number (`1e` reads as 1), never the whole field
                _ => proptest::prop_assert!(got.is_none_or(|(_, end)| end < t.len()), "{}", t),
            }
        }

        /// The fast path gives `lexical-core`'s number and end, also with more text after the
        /// number (a second point, a sign, a separator, letters).
        #[test]
        fn exact_decimal_is_lexical(
            t in decimal(),
            tail in proptest::prop_oneof![
                proptest::prelude::Just(String::new()),
                "[.+\\-,; \t\r\na-z0-9]{1,4}",
            ],
            pad in "[0-9.,\n]{0,12}",
        ) {
            let text = format!(",{t}{tail}{pad}");
            if let Some((v, end)) = exact_decimal(text.as_bytes(), 1) {
                let (w, want_end) = lexical_number(text.as_bytes(), 1)
                    .unwrap_or_else(|| panic!("{text:?}"));
                proptest::prop_assert_eq!(end, want_end, "{:?}", text);
                proptest::prop_assert_eq!(v.to_bits(), w.to_bits(), "{:?}", text);
            }
        }
    }

    /// [`LineFormat::parse_rows`] by the plain reader alone, as it was before the fast row
    /// ([`LineFormat::exact_row`]): every line through [`LineFormat::parse_plain_at`], then
    /// the bins checked in a second pass.
    fn rows_line_by_line(format: &LineFormat, bytes: &[u8]) -> Option<Rows> {
        let sep = format.plain_separator()?;
        let mut rows = Rows::default();
        let mut i = 0;
        while i < bytes.len() {
            let (Line::Row(x, z), next) = format.parse_plain_at(bytes, i, sep)? else {
                return None;
            };
            if format.x_col.is_some() {
                rows.x.push(x * format.x_scale);
            }
            rows.z.push(z * format.z_scale);
            i = next;
        }
        if format.x_col.is_some() {
            let (x0, dx) = format.bins?;
            let (mut last_x, mut last_bin) = (f64::NEG_INFINITY, None::<usize>);
            for &x in &rows.x {
                let bin = bin_index((x - x0) / dx);
                if x < last_x || last_bin.is_some_and(|b| bin != b.wrapping_add(1)) {
                    return None;
                }
                (last_x, last_bin) = (x, Some(bin));
            }
        }
        Some(rows)
    }

    /// One line of a piece: mostly survey rows (`x` on its bin, a short `z`), now and then
    /// a long or exponent number, a skipped or repeated bin, a trailing separator, a third
    /// field, a CR, blanks, text.
    fn piece_line() -> impl proptest::strategy::Strategy<Value = (u8, String, u8, String)> {
        use proptest::prelude::*;
        (
            prop_oneof![40 => Just(1u8), 1 => 0u8..3],
            prop_oneof![8 => "-?[0-9]{1,3}\\.[0-9]{4}", 1 => decimal()],
            prop_oneof![40 => Just(0u8), 1 => 1u8..9],
            "[0-9]{1,6}",
        )
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2_000))]

        /// The rows of a piece, read by the fast row where it can, are those of the plain
        /// reader line by line: the same bits, the same pieces refused.
        #[test]
        fn rows_are_those_read_line_by_line(
            lines in proptest::collection::vec(piece_line(), 1..40),
            sep in 0usize..4,
            x_col in proptest::prop_oneof![
                proptest::prelude::Just(None),
                proptest::prelude::Just(Some(0usize)),
            ],
            final_end in 0u8..3,
            clean in proptest::prelude::any::<bool>(),
            first_col in proptest::prelude::any::<bool>(),
        ) {
            let (separator, sb) = [
                (Separator::Comma, ","),
                (Separator::Semicolon, ";"),
                (Separator::Tab, "\t"),
                (Separator::Whitespace, " "),
            ][sep];
            let mut text = String::new();
            for (r, (bin_step, z, kind, digits)) in lines.iter().enumerate() {
                // a clean piece is rows on their bins (its `z` may still be any decimal)
                let (bin_step, kind) = if clean { (&1, &0) } else { (bin_step, kind) };
                // the row's position in tenths of a mm: one bin a row, or off by one
                let bin = r as i64 + i64::from(*bin_step) - 1;
                let x = format!("{}.{}", bin / 10, bin.rem_euclid(10));
                let line = match kind {
                    0 => format!("{x}{sb}{z}"),
                    1 => format!("{x}{sb}{z}{sb}"),
                    2 => format!("{x}{sb}{z}{sb}{digits}"),
                    3 => format!("{x}{sb}{z}\r"),
                    4 => format!(" {x}{sb}{z}"),
                    5 => format!("{x}{sb}{sb}{z}"),
                    6 => format!("{x}{sb}{digits}e-3"),
                    7 => format!("{x}{sb}x{digits}"),
                    _ => format!("{x}{sb}{digits}{digits}{digits}.{digits}"),
                };
                // three columns: a first one before `x,z`
                if first_col {
                    text.push_str(digits);
                    text.push_str(sb);
                }
                text.push_str(&line);
                text.push('\n');
            }
            match final_end {
                0 => {}
                1 => { text.pop(); }
                _ => { text.pop(); text.push('\r'); }
            }
            let format = LineFormat {
                separator,
                decimal_comma: false,
                ncols: 2 + usize::from(first_col),
                x_col: x_col.map(|c| c + usize::from(first_col)),
                z_col: 1 + usize::from(first_col),
                x_scale: 1e-3,
                z_scale: 1e-3,
                bins: Some((0.0, 1e-4)),
            };
            let got = format.parse_rows(text.as_bytes());
            let want = rows_line_by_line(&format, text.as_bytes());
            let bits = |r: Option<Rows>| r.map(|r| {
                let b = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
                (b(r.x), b(r.z))
            });
            proptest::prop_assert_eq!(bits(got), bits(want), "{:?}", text);
        }
    }

    /// The fast row puts each column where the format says, two columns or more, and
    /// agrees with the plain reader on where the line ends.
    #[test]
    fn exact_row_takes_the_columns_of_the_format() {
        let format = |ncols, x_col, z_col| LineFormat {
            separator: Separator::Semicolon,
            decimal_comma: false,
            ncols,
            x_col,
            z_col,
            x_scale: 1.0,
            z_scale: 1.0,
            bins: None,
        };
        for (f, text, want) in [
            (format(2, Some(1), 0), "1.5;-2.25\r\n", (-2.25, 1.5, 11)),
            (format(2, Some(0), 1), "1.5;-2.25\n7", (1.5, -2.25, 10)),
            (format(2, None, 0), "1.5;-2.25", (0.0, 1.5, 9)),
            (format(3, Some(2), 0), "1;2;3\r", (3.0, 1.0, 6)),
            (format(3, None, 1), "1;2;3\n", (0.0, 2.0, 6)),
        ] {
            let got = f.exact_row(text.as_bytes(), 0, b';');
            assert_eq!(got, Some(want), "{text:?}");
            let (Line::Row(x, z), next) = f.parse_plain_at(text.as_bytes(), 0, b';').unwrap()
            else {
                panic!("{text:?}")
            };
            assert_eq!((x, z, next), want, "{text:?}");
        }
        for text in ["1;2;", "1;;2", "1;2 ", "1;2;3", "1;2\r3", "1e2;3"] {
            assert_eq!(
                format(2, Some(0), 1).exact_row(text.as_bytes(), 0, b';'),
                None,
                "{text}"
            );
        }
    }

    /// The fast path takes the survey's numbers and the edges of its range (`2^53`, 19
    /// digits, a lone point's neighbours) and leaves the rest to `lexical-core`.
    #[test]
    fn exact_decimal_takes_short_decimals_only() {
        for (t, want) in [
            ("123456.7000", Some(123456.7)),
            ("-0.0281", Some(-0.0281)),
            ("-0.0", Some(-0.0)),
            ("5.", Some(5.0)),
            (".5", Some(0.5)),
            ("+7", Some(7.0)),
            ("9007199254740992", Some(9007199254740992.0)),
            ("0.000000000000000001", Some(1e-18)),
            ("9007199254740993", None),
            ("00000000000000000001", None),
            ("1e5", None),
            (".", None),
            ("-", None),
            ("", None),
            ("inf", None),
        ] {
            let got = exact_decimal(t.as_bytes(), 0);
            assert_eq!(got.map(|g| g.0.to_bits()), want.map(f64::to_bits), "{t}");
            if got.is_some() {
                assert_eq!(got.map(|g| g.1), Some(t.len()), "{t}");
            }
        }
    }

    /// The bin of a position is `round` of it as a count, on halves, near-halves, integers,
    /// negatives, NaN and beyond `usize`.
    #[test]
    fn bin_index_is_round_as_usize() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut ts = vec![
            0.0,
            -0.0,
            0.5,
            0.49999999999999994,
            1.5,
            2.5,
            -0.5,
            -0.49,
            -3.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            4503599627370495.5,
            4503599627370497.0,
            9007199254740993.0,
            1.8446744073709552e19,
            1e300,
            f64::MIN_POSITIVE,
        ];
        for _ in 0..100_000 {
            let k = rng.random_range(0..1u64 << 40) as f64;
            ts.push(k + 0.5);
            ts.push(k + 0.5 - k.max(1.0) * f64::EPSILON);
            ts.push(k + rng.random::<f64>());
            ts.push(rng.random::<f64>() * 10f64.powi(rng.random_range(-5..25)));
        }
        for t in ts {
            assert_eq!(bin_index(t), t.round() as usize, "{t:e}");
        }
    }

    /// Line ends are counted over chunks and a remainder.
    #[test]
    fn newlines_are_counted() {
        for n in [0, 1, 127, 128, 129, 1000] {
            let text: Vec<u8> = (0..n)
                .map(|i| if i % 3 == 1 { b'\n' } else { b'7' })
                .collect();
            let want = text.iter().filter(|&&b| b == b'\n').count();
            assert_eq!(newlines(&text), want, "{n}");
        }
        assert_eq!(newlines(&[b'\n'; 300]), 300);
    }

    /// A piece read in place gives the lines `str::lines` and [`LineFormat::parse`] give:
    /// CRLF and LF ends, a final `\r`, blanks, trailing separators, exponents, text, comments.
    #[test]
    fn pieces_read_in_place_as_line_by_line() {
        let text = "1.5,2.25\r\n-0.0,7\n1e3,2E-2\n3.5,4.5,\n\n# note\n5,6 \n 7,8\n9,10,11\nx,y\n\
                    12345678901234567890,1\n-,1\n1.,2\n.5,3\n1,2\r";
        for (separator, text) in [
            (Separator::Comma, text.to_string()),
            (Separator::Whitespace, text.replace(',', " ")),
            (Separator::Tab, text.replace(',', "\t")),
        ] {
            for x_col in [None, Some(0)] {
                let format = LineFormat {
                    separator,
                    decimal_comma: false,
                    ncols: 2,
                    x_col,
                    z_col: 1,
                    x_scale: 1.0,
                    z_scale: 1.0,
                    bins: None,
                };
                let mut got = Vec::new();
                format.parse_piece(&text, &mut got);
                let want: Vec<Line> = text.lines().map(|l| format.parse(l)).collect();
                assert_eq!(format!("{got:?}"), format!("{want:?}"), "{separator:?}");
            }
        }
    }
}
