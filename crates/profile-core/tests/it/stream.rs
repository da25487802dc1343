//! `read::stream::ProfileStream`: the streamed profile equals the in-memory reader's, across
//! block boundaries, and its errors name the line.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use profile_core::read::stream::{BLOCK, ProfileStream};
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
