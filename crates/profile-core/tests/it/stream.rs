//! `read::stream::ProfileStream`: the streamed profile equals the in-memory reader's, across
//! block boundaries, and its errors name the line.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use profile_core::read::stream::{BLOCK, PIECE_BYTES, ProfileStream};
use profile_core::read::{ReadOptions, SurfaceData, read_path};

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("profile-core-stream");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn opts() -> ReadOptions {
    ReadOptions {
        dx: Some(1e-4),
        ..Default::default()
    }
}

/// All heights of a streamed file, read in pieces of `piece` samples.
fn streamed(path: &Path, piece: usize) -> profile_core::Result<Vec<f64>> {
    let mut s = ProfileStream::open(path, &opts())?.expect("a streamable file");
    let mut z = Vec::new();
    while s.read(&mut z, piece)? > 0 {}
    s.finish(&mut z)?;
    Ok(z)
}

fn in_memory(path: &Path) -> Vec<f64> {
    match read_path(path, &opts()).unwrap() {
        SurfaceData::Profile(p) => p.profile.z,
        other => panic!("expected a profile: {other:?}"),
    }
}

/// A deterministic height in mm, with a few digits of every length.
fn height(i: usize) -> f64 {
    let u = (i as f64 * 0.618_033_988_7).fract();
    ((u - 0.5) * 8.0 * 1e4).round() / 1e4 * (1.0 + (i % 7) as f64)
}

/// Two columns `x,z` in mm over three blocks and more, CRLF line ends, comments and blank
/// lines amid the data, dropouts (empty and `NaN` fields), a trailer at the end.
#[test]
fn xz_columns_across_blocks_equal_the_in_memory_profile() {
    let path = tmp("xz.csv");
    let mut text = String::from("# survey\r\nx [mm],z [mm]\r\n");
    let mut i = 0;
    while text.len() < 3 * BLOCK + BLOCK / 3 {
        let z = match i % 997 {
            5 => String::new(),
            6 => "NaN".into(),
            _ => format!("{}", height(i)),
        };
        writeln!(text, "{:.1},{z}\r", i as f64 * 0.1).unwrap();
        if i % 50_000 == 7 {
            text.push_str("# a comment amid the data\r\n\r\n");
        }
        i += 1;
    }
    text.push_str("end of data\r\n");
    std::fs::write(&path, &text).unwrap();
    let expected = in_memory(&path);
    assert_eq!(expected.len(), i);
    for piece in [1000, 65_536] {
        let z = streamed(&path, piece).unwrap();
        assert_eq!(z.len(), expected.len());
        assert!(
            z.iter()
                .zip(&expected)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
}

/// One column of heights in metres, with whitespace around the fields and no line end after
/// the last line.
#[test]
fn one_column_without_a_last_line_end() {
    let path = tmp("z.txt");
    let mut text = String::new();
    let n = 2 * BLOCK / 12;
    for i in 0..n {
        writeln!(text, "  {:e} ", height(i) * 1e-3).unwrap();
    }
    text.pop();
    std::fs::write(&path, &text).unwrap();
    let z = streamed(&path, 4096).unwrap();
    assert_eq!(z, in_memory(&path));
    assert_eq!(z.len(), n);
}

/// A line that is not numbers two blocks into the file, followed by data: an error naming
/// that line, as the in-memory reader names it.
#[test]
fn a_bad_line_deep_in_the_file_is_named() {
    let path = tmp("bad.csv");
    let mut text = String::from("x [mm],z [mm]\n");
    let bad = 2 * BLOCK / 10;
    for i in 0..bad + 1000 {
        if i == bad {
            text.push_str("1.0,oops\n");
        }
        writeln!(text, "{:.1},{}", i as f64 * 0.1, height(i)).unwrap();
    }
    std::fs::write(&path, &text).unwrap();
    let e = streamed(&path, 1 << 16).unwrap_err().to_string();
    let line = bad + 2;
    assert!(e.contains(&format!(":{line}: ")), "{e}");
    let e = read_path(&path, &opts()).unwrap_err().to_string();
    assert!(e.contains(&format!(":{line}: ")), "{e}");
}

/// Bytes that are not UTF-8 in a later block: an I/O error naming the line.
#[test]
fn invalid_utf8_in_a_later_block_is_named() {
    let path = tmp("utf8.csv");
    let mut bytes = Vec::new();
    let bad = BLOCK / 8;
    for i in 0..bad + 10 {
        if i == bad {
            bytes.extend_from_slice(b"0.5\xff\n");
        }
        writeln!(bytes_as(&mut bytes), "{}", height(i)).unwrap();
    }
    std::fs::write(&path, &bytes).unwrap();
    let e = streamed(&path, 1 << 16).unwrap_err().to_string();
    assert!(e.contains(&format!("line {} is not UTF-8", bad + 1)), "{e}");
}

fn bytes_as(v: &mut Vec<u8>) -> impl std::fmt::Write + '_ {
    struct W<'a>(&'a mut Vec<u8>);
    impl std::fmt::Write for W<'_> {
        fn write_str(&mut self, s: &str) -> std::fmt::Result {
            self.0.extend_from_slice(s.as_bytes());
            Ok(())
        }
    }
    W(v)
}

/// `x,z` rows of plain numbers whose bins do not follow one another everywhere: two rows in
/// one bin (also the last row of a piece and the first of the next, at every line of a
/// stretch longer than a piece), positions a little off the grid, bins skipped (a gap filled),
/// heights `-0` and `-0.0`; and a position that decreases deep in the file, named by its line.
#[test]
fn xz_rows_off_one_a_bin_equal_the_in_memory_profile() {
    let path = tmp("xz-bins.csv");
    let mut text = String::from("x_mm,z_mm\n");
    let mut x = 0.0f64;
    let mut rows = 0;
    while text.len() < 2 * BLOCK + BLOCK / 5 {
        let z = match rows % 1013 {
            3 => "-0".to_string(),
            4 => "-0.0".to_string(),
            _ => format!("{:.4}", height(rows)),
        };
        writeln!(text, "{x:.4},{z}").unwrap();
        rows += 1;
        x += match rows % 40_009 {
            // a bin skipped
            17 => 0.3,
            // two rows in one bin, for a stretch of some 2 pieces
            r if (20_000..50_000).contains(&rows) && r % 2 == 0 => 0.0,
            // a row a little off the grid
            r if r % 97 == 0 => 0.13,
            r if r % 97 == 1 => 0.07,
            _ => 0.1,
        };
    }
    std::fs::write(&path, &text).unwrap();
    let expected = in_memory(&path);
    for piece in [777, 1 << 16] {
        let z = streamed(&path, piece).unwrap();
        assert_eq!(z.len(), expected.len());
        let same = z
            .iter()
            .zip(&expected)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "piece {piece}");
    }
    // a position that decreases, on line `bad` of a piece of plain rows
    let mut lines: Vec<&str> = text.lines().collect();
    let bad = 2 * BLOCK / 20 + 5;
    let decreasing = format!("{:.4},1.0", 1.0);
    lines[bad - 1] = &decreasing;
    std::fs::write(&path, lines.join("\n")).unwrap();
    let e = streamed(&path, 1 << 16).unwrap_err().to_string();
    assert!(
        e.contains(&format!("positions decrease at line {bad}:")),
        "{e}"
    );
}

/// A single column of plain heights after a dropout closes it with the interpolated gap, and
/// `-0` is handed out as the in-memory reader hands it out (`+0`).
#[test]
fn z_rows_after_a_dropout_and_negative_zero() {
    let path = tmp("z-gap.csv");
    let mut text = String::from("z_mm\n");
    let n = 3 * BLOCK / 9;
    for i in 0..n {
        match i {
            _ if i == n / 2 => text.push_str("NaN\n"),
            _ if i % 5003 == 0 => text.push_str("-0\n"),
            _ => writeln!(text, "{:.4}", height(i)).unwrap(),
        }
    }
    std::fs::write(&path, &text).unwrap();
    let expected = in_memory(&path);
    let z = streamed(&path, 1000).unwrap();
    assert_eq!(z.len(), n);
    assert!(
        z.iter()
            .zip(&expected)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert_eq!(z[5003].to_bits(), 0.0f64.to_bits());
}

/// Two rows in one bin where the body's first piece of [`PIECE_BYTES`] ends: the last row of
/// one piece and the first of the next (the second row is put after each of the rows around
/// the cut, which the head's end and the piece's size place).
#[test]
fn a_bin_across_two_pieces() {
    let row = |i: usize| format!("{:.4},{:.4}\n", i as f64 * 0.1, height(i));
    let header = "x_mm,z_mm\n";
    let mut text = String::from(header);
    let mut starts = Vec::new();
    for i in 0..(HEAD_BYTES + 2 * PIECE_BYTES) / 16 {
        starts.push(text.len());
        text.push_str(&row(i));
    }
    // the head ends with the line holding its last byte (or the line after, at a line end);
    // the first piece with the line holding the byte `PIECE_BYTES` into the body
    let line_of = |b: usize| starts.partition_point(|&s| s <= b) - 1;
    let body = starts[line_of(HEAD_BYTES - 1) + 1];
    let cut = line_of(body + PIECE_BYTES);
    for last in cut - 2..=cut + 2 {
        let path = tmp(&format!("xz-cut-{last}.csv"));
        let mut text = String::from(header);
        for i in 0..starts.len() {
            text.push_str(&row(i));
            if i == last {
                // a second row at row `last`'s position: one bin of two rows
                text.push_str(&format!("{:.4},1.2345\n", i as f64 * 0.1));
            }
        }
        std::fs::write(&path, &text).unwrap();
        let expected = in_memory(&path);
        let z = streamed(&path, 4096).unwrap();
        assert_eq!(z.len(), expected.len());
        let same = z
            .iter()
            .zip(&expected)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "duplicate at line {last} (cut at {cut})");
    }
}

/// Bytes of the head read by the in-memory table reader.
const HEAD_BYTES: usize = 256 * 1024;
