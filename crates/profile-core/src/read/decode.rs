//! Bytes to text, as instruments and spreadsheet programs write it.
//!
//! In this order:
//!
//! 1. **gzip**: a file starting with the gzip magic `1f 8b` is decompressed first (at most
//!    [`MAX_DECOMPRESSED`] bytes; a larger or corrupt stream is an error naming the file).
//! 2. **Byte order mark**: `EF BB BF` is UTF-8, `FF FE` UTF-16 little-endian, `FE FF` UTF-16
//!    big-endian; the mark is removed.
//! 3. **UTF-16 without a mark**: when, in the first 4 KiB, at least a third of the bytes at odd
//!    (even) offsets are NUL and almost none at the other parity, the text is UTF-16 LE (BE):
//!    what Windows programs write for ASCII text.
//! 4. **UTF-8**, and when the bytes are not valid UTF-8, **Latin-1** (ISO 8859-1, every byte one
//!    character): older instruments write `µ` as the single byte `B5`.
//!
//! UTF-16 with an odd number of bytes or an unpaired surrogate is an error naming the byte.

use std::io::Read;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{ProfileError, Result};

/// Largest decompressed size of a gzip file (bytes): the memory budget of [`crate::limits`].
pub const MAX_DECOMPRESSED: u64 = crate::limits::MEMORY_BUDGET;

/// The character encoding a text file was read in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TextEncoding {
    /// UTF-8 (or plain ASCII) without a byte order mark.
    Utf8,
    /// UTF-8 with the byte order mark `EF BB BF`.
    Utf8Bom,
    /// UTF-16 little-endian (with or without the mark `FF FE`).
    Utf16Le,
    /// UTF-16 big-endian (with or without the mark `FE FF`).
    Utf16Be,
    /// ISO 8859-1: bytes that are not valid UTF-8, one character a byte.
    Latin1,
}

impl std::fmt::Display for TextEncoding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Utf8 => "UTF-8",
            Self::Utf8Bom => "UTF-8 with BOM",
            Self::Utf16Le => "UTF-16LE",
            Self::Utf16Be => "UTF-16BE",
            Self::Latin1 => "Latin-1",
        })
    }
}

/// A text file after decompression and decoding.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    /// The text (without a byte order mark).
    pub text: String,
    /// How it was encoded.
    pub encoding: TextEncoding,
    /// True when the file was gzip-compressed.
    pub gzip: bool,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> ProfileError + '_ {
    move |source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// True when `bytes` start with the gzip magic.
pub fn is_gzip(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0x1f, 0x8b])
}

/// The file's bytes, decompressed when it is gzip; the flag says whether it was.
pub fn read_bytes(path: &Path) -> Result<(Vec<u8>, bool)> {
    let raw = std::fs::read(path).map_err(io_err(path))?;
    if !is_gzip(&raw) {
        return Ok((raw, false));
    }
    let mut out = Vec::new();
    flate2::read::MultiGzDecoder::new(&raw[..])
        .take(MAX_DECOMPRESSED + 1)
        .read_to_end(&mut out)
        .map_err(|e| ProfileError::Format {
            path: path.to_path_buf(),
            message: format!("gzip stream is corrupt or truncated: {e}"),
        })?;
    if out.len() as u64 > MAX_DECOMPRESSED {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "gzip stream decompresses to more than {MAX_DECOMPRESSED} bytes; refused"
            ),
        });
    }
    Ok((out, true))
}

/// At most `limit` bytes from the start of the file, decompressed when it is gzip (a cut
/// stream is fine here: this is for format detection).
pub fn head_bytes(path: &Path, limit: usize) -> Result<(Vec<u8>, bool)> {
    let mut head = Vec::with_capacity(limit.min(1 << 20));
    std::fs::File::open(path)
        .map_err(io_err(path))?
        .take(limit as u64)
        .read_to_end(&mut head)
        .map_err(io_err(path))?;
    if !is_gzip(&head) {
        return Ok((head, false));
    }
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    let mut out = Vec::with_capacity(limit.min(1 << 20));
    let mut dec = flate2::read::MultiGzDecoder::new(file).take(limit as u64);
    // A stream cut by the window or corrupt after the first bytes: keep what was decoded.
    let mut buf = [0u8; 8192];
    loop {
        match dec.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(e) if out.is_empty() => {
                return Err(ProfileError::Format {
                    path: path.to_path_buf(),
                    message: format!("gzip stream is corrupt: {e}"),
                });
            }
            Err(_) => break,
        }
    }
    Ok((out, true))
}

/// The UTF-16 byte order suggested by NUL bytes at one parity, without a byte order mark.
fn sniff_utf16(bytes: &[u8]) -> Option<TextEncoding> {
    let probe = &bytes[..bytes.len().min(4096)];
    if probe.len() < 4 {
        return None;
    }
    let half = probe.len() / 2;
    let even = probe.iter().step_by(2).filter(|b| **b == 0).count();
    let odd = probe.iter().skip(1).step_by(2).filter(|b| **b == 0).count();
    if odd * 3 >= half && even * 50 <= half {
        Some(TextEncoding::Utf16Le)
    } else if even * 3 >= half && odd * 50 <= half {
        Some(TextEncoding::Utf16Be)
    } else {
        None
    }
}

/// The encoding of `bytes` and the length of its byte order mark.
pub fn sniff_encoding(bytes: &[u8]) -> (TextEncoding, usize) {
    if bytes.starts_with(&[0xef, 0xbb, 0xbf]) {
        (TextEncoding::Utf8Bom, 3)
    } else if bytes.starts_with(&[0xff, 0xfe]) {
        (TextEncoding::Utf16Le, 2)
    } else if bytes.starts_with(&[0xfe, 0xff]) {
        (TextEncoding::Utf16Be, 2)
    } else if let Some(e) = sniff_utf16(bytes) {
        (e, 0)
    } else if std::str::from_utf8(bytes).is_ok() {
        (TextEncoding::Utf8, 0)
    } else {
        (TextEncoding::Latin1, 0)
    }
}

/// Decodes `bytes` (module doc); `lossy` accepts a cut last character (format detection on a
/// window of the file).
pub fn decode(path: &Path, bytes: &[u8], lossy: bool) -> Result<(String, TextEncoding)> {
    let (enc, bom) = sniff_encoding(bytes);
    let body = &bytes[bom..];
    let bad = |message: String| ProfileError::Format {
        path: path.to_path_buf(),
        message,
    };
    let text = match enc {
        TextEncoding::Utf8 | TextEncoding::Utf8Bom => match std::str::from_utf8(body) {
            Ok(s) => s.to_string(),
            Err(_) if lossy => String::from_utf8_lossy(body).into_owned(),
            // A mark that says UTF-8 over bytes that are not: refuse rather than guess.
            Err(e) => {
                return Err(bad(format!(
                    "starts with a UTF-8 byte order mark but is not UTF-8 (byte {})",
                    bom + e.valid_up_to()
                )));
            }
        },
        TextEncoding::Latin1 => body.iter().map(|&b| b as char).collect(),
        TextEncoding::Utf16Le | TextEncoding::Utf16Be => {
            let n = if lossy { body.len() & !1 } else { body.len() };
            if n % 2 == 1 {
                return Err(bad(format!(
                    "{enc} text has an odd number of bytes ({}): truncated",
                    body.len() + bom
                )));
            }
            let units = body[..n].chunks_exact(2).map(|c| match enc {
                TextEncoding::Utf16Le => u16::from_le_bytes([c[0], c[1]]),
                _ => u16::from_be_bytes([c[0], c[1]]),
            });
            let mut s = String::with_capacity(n / 2);
            for (k, r) in char::decode_utf16(units).enumerate() {
                match r {
                    Ok(c) => s.push(c),
                    Err(_) if lossy => s.push(char::REPLACEMENT_CHARACTER),
                    Err(e) => {
                        return Err(bad(format!(
                            "{enc} text has an unpaired surrogate {:04x} at byte {}",
                            e.unpaired_surrogate(),
                            bom + 2 * k
                        )));
                    }
                }
            }
            s
        }
    };
    Ok((text, enc))
}

/// Reads a text file: decompressed, decoded (module doc).
pub fn read_decoded(path: &Path) -> Result<Decoded> {
    let (bytes, gzip) = read_bytes(path)?;
    let (text, encoding) = decode(path, &bytes, false)?;
    Ok(Decoded {
        text,
        encoding,
        gzip,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn utf16(s: &str, le: bool, bom: bool) -> Vec<u8> {
        let mut out = Vec::new();
        if bom {
            out.extend(if le { [0xff, 0xfe] } else { [0xfe, 0xff] });
        }
        for u in s.encode_utf16() {
            out.extend(if le { u.to_le_bytes() } else { u.to_be_bytes() });
        }
        out
    }

    #[test]
    fn encodings_are_recognised() {
        let p = Path::new("t.txt");
        let s = "x in µm,y in µm\n1,2\n";
        for (le, bom) in [(true, true), (false, true), (true, false), (false, false)] {
            let (t, e) = decode(p, &utf16(s, le, bom), false).unwrap();
            assert_eq!(t, s);
            assert_eq!(
                e,
                if le {
                    TextEncoding::Utf16Le
                } else {
                    TextEncoding::Utf16Be
                }
            );
        }
        let mut b = vec![0xef, 0xbb, 0xbf];
        b.extend(s.as_bytes());
        assert_eq!(
            decode(p, &b, false).unwrap(),
            (s.into(), TextEncoding::Utf8Bom)
        );
        assert_eq!(
            decode(p, s.as_bytes(), false).unwrap(),
            (s.into(), TextEncoding::Utf8)
        );
        // Latin-1 µ is the single byte B5.
        let (t, e) = decode(p, b"x (\xb5m)\n", false).unwrap();
        assert_eq!((t.as_str(), e), ("x (µm)\n", TextEncoding::Latin1));
        // Odd length and unpaired surrogates are refused.
        let mut odd = utf16("1\n2\n", true, true);
        odd.push(b'3');
        assert!(
            decode(p, &odd, false)
                .unwrap_err()
                .to_string()
                .contains("odd")
        );
        let bad = [0xff, 0xfe, 0x00, 0xd8, b'1', 0];
        assert!(
            decode(p, &bad, false)
                .unwrap_err()
                .to_string()
                .contains("surrogate")
        );
    }
}
