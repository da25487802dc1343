//! Digital Surf `.sur` (MountainsMap), binary, profiles and surfaces.
//!
//! Layout of one object, all numbers little-endian, as described in Gwyddion's `surffile`
//! module and SurfaceTopography's SUR reader (both read the same header; this reader
//! follows their description, not their code):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 12 | signature `DIGITAL SURF` (uncompressed) or `DSCOMPRESSED` (zlib) |
//! | 12 | 2 | format: 0 = PC (little-endian); 257 = Macintosh (refused) |
//! | 14 | 2 | number of objects |
//! | 18 | 2 | object type: 1 = profile, 2 = surface (others refused) |
//! | 86 | 2 | special points: 1 when non-measured points are present |
//! | 98 | 2 | bits per point: 16 or 32 (signed integers) |
//! | 100, 104 | 4 + 4 | `zmin`, `zmax` (integers) |
//! | 108, 112 | 4 + 4 | points per line (`x`), lines (`y`) |
//! | 116 | 4 | total points (must be their product) |
//! | 120, 124, 128 | 4 + 4 + 4 | `dx`, `dy`, `dz`: spacings and height per integer step (f32) |
//! | 180, 196, 212 | 16 each | units of `dx`, `dy`, `dz` (`µm`, `mm`, `nm`, ...; Latin-1, `µ` also as the old DOS byte `E6`) |
//! | 290 | 2 | inversion: 0 none, 1 heights inverted (others refused) |
//! | 324 | 4 | compressed data size (`DSCOMPRESSED`) |
//! | 334, 336 | 2 + 2 | sizes of the comment and the private zone that follow the header |
//! | 474 | 4 | `zoffset` (f32, in the unit of `dz`) |
//!
//! The 512-byte header is followed by the comment, the private zone, then the points: `x`
//! fastest, one line after another. `DSCOMPRESSED` data are a count of streams, then a
//! (raw size, compressed size) pair per stream (u32 each), then the zlib streams.
//!
//! Heights: `z = (value dz + zoffset)` in the unit of `dz`, then metres (Gwyddion's reading;
//! rosettasciio also subtracts `zmin`, which only shifts every height by a constant). When
//! the special-points flag is 1, a value outside `zmin..=zmax` is a non-measured point
//! (MountainsMap writes `zmin - 2`): a dropout, filled along rows under
//! [`ReadOptions::dropouts`]. A file of several objects: the first is read and the report
//! says how many there are.

use std::io::Read;
use std::path::Path;

use ndarray::Array2;

use super::report::ReadReport;
use super::units::parse_length_unit;
use super::{ReadOptions, format_error};
use crate::clean::fill_dropouts;
use crate::{ProfileError, Result, Surface};

/// Size of the fixed header (bytes).
pub const HEADER: usize = 512;

/// Largest number of points read (the data are refused beyond it before allocating).
pub const MAX_POINTS: usize = 1 << 28;

struct Header<'a> {
    b: &'a [u8],
}

impl Header<'_> {
    fn u16(&self, o: usize) -> u16 {
        u16::from_le_bytes([self.b[o], self.b[o + 1]])
    }
    fn i32(&self, o: usize) -> i32 {
        i32::from_le_bytes(self.b[o..o + 4].try_into().expect("4 bytes"))
    }
    fn u32(&self, o: usize) -> u32 {
        u32::from_le_bytes(self.b[o..o + 4].try_into().expect("4 bytes"))
    }
    fn f32(&self, o: usize) -> f64 {
        f32::from_le_bytes(self.b[o..o + 4].try_into().expect("4 bytes")) as f64
    }
    /// A space- or NUL-padded Latin-1 string field.
    fn text(&self, o: usize, n: usize) -> String {
        self.b[o..o + n]
            .iter()
            .map(|&c| match c {
                0xe6 => 'µ',
                c => c as char,
            })
            .collect::<String>()
            .trim_matches(|c: char| c == ' ' || c == '\0')
            .to_string()
    }
}

/// Reads a Digital Surf `.sur` file (module doc), filling `rep`.
pub fn read_sur(path: &Path, opts: &ReadOptions, rep: &mut ReadReport) -> Result<Surface> {
    let bytes = std::fs::read(path).map_err(|source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let l = parse_header(path, &bytes, rep)?;
    let data = point_bytes(path, &bytes, &l)?;
    let z = decode_points(&l, &data);
    let (nx, ny, bits) = (l.nx, l.ny, l.bits);
    rep.values = l.n;
    rep.missing = z.iter().filter(|v| v.is_nan()).count();
    rep.columns.push(format!(
        "{} of {nx} x {ny} points, {bits}-bit integers{}",
        if l.kind == 1 { "profile" } else { "surface" },
        if l.compressed {
            ", zlib-compressed"
        } else {
            ""
        }
    ));
    let mut z = Array2::from_shape_vec((ny, nx), z)
        .map_err(|e| ProfileError::Invalid(format!("{}: {e}", path.display())))?;
    for (j, mut row) in z.rows_mut().into_iter().enumerate() {
        if row.iter().any(|v| v.is_nan()) {
            let mut r = row.to_vec();
            fill_dropouts(&mut r, l.dx, &opts.dropouts).map_err(|e| {
                format_error(
                    path,
                    format!("line {j} has non-measured points that cannot be filled: {e}"),
                )
            })?;
            row.iter_mut().zip(r).for_each(|(a, b)| *a = b);
        }
    }
    Surface::new(l.dx, l.dy, z)
}

/// The header fields the reader uses, checked.
struct Layout {
    compressed: bool,
    /// Object type: 1 profile, 2 surface.
    kind: u16,
    /// Bits per point: 16 or 32.
    bits: u16,
    nx: usize,
    ny: usize,
    /// `nx * ny`, at most [`MAX_POINTS`].
    n: usize,
    /// 0 none, 1 heights inverted.
    inversion: u16,
    /// Spacings along and across, height per integer step and height offset (m).
    dx: f64,
    dy: f64,
    dz: f64,
    zoff: f64,
    /// Byte offset of the first point.
    start: usize,
    /// Valid integer range when `special` (non-measured points outside it).
    zmin: i32,
    zmax: i32,
    special: bool,
}

fn field_error(path: &Path, name: &str, value: String, why: &str) -> ProfileError {
    format_error(path, format!("header field {name} = {value}: {why}"))
}

/// The signature, the object's kind, point size and count, and its spacings.
fn parse_header(path: &Path, bytes: &[u8], rep: &mut ReadReport) -> Result<Layout> {
    let field = |name: &str, value: String, why: &str| field_error(path, name, value, why);
    if bytes.len() < HEADER {
        return Err(format_error(
            path,
            format!(
                "{} bytes: shorter than the 512-byte Digital Surf header (truncated)",
                bytes.len()
            ),
        ));
    }
    let h = Header {
        b: &bytes[..HEADER],
    };
    let compressed = match &bytes[..12] {
        b"DIGITAL SURF" => false,
        b"DSCOMPRESSED" => true,
        _ => {
            return Err(format_error(
                path,
                "not a Digital Surf file: no `DIGITAL SURF` signature".into(),
            ));
        }
    };
    if h.u16(12) != 0 {
        return Err(field(
            "format",
            h.u16(12).to_string(),
            "only the PC (little-endian) variant 0 is supported",
        ));
    }
    let objects = h.u16(14);
    if objects > 1 {
        rep.note(format!("{objects} objects in the file: the first is read"));
    }
    let kind = h.u16(18);
    if kind != 1 && kind != 2 {
        return Err(field(
            "object type",
            kind.to_string(),
            "only profiles (1) and surfaces (2) are supported",
        ));
    }
    let bits = h.u16(98);
    if bits != 16 && bits != 32 {
        return Err(field(
            "bits per point",
            bits.to_string(),
            "expected 16 or 32",
        ));
    }
    let (nx, ny, n) = point_count(path, &h)?;
    let inversion = h.u16(290);
    if inversion > 1 {
        return Err(field(
            "inversion",
            inversion.to_string(),
            "flipped data (2, 3) are not supported",
        ));
    }
    let (dx, dy, dz, zoff) = spacings(path, &h, ny, rep)?;
    Ok(Layout {
        compressed,
        kind,
        bits,
        nx,
        ny,
        n,
        inversion,
        dx,
        dy,
        dz,
        zoff,
        start: HEADER + h.u16(334) as usize + h.u16(336) as usize,
        zmin: h.i32(100),
        zmax: h.i32(104),
        special: h.u16(86) == 1,
    })
}

/// Points per line, lines and their product, checked against the total and [`MAX_POINTS`].
fn point_count(path: &Path, h: &Header<'_>) -> Result<(usize, usize, usize)> {
    let field = |name: &str, value: String, why: &str| field_error(path, name, value, why);
    let (nx, ny) = (h.i32(108), h.i32(112));
    if nx < 1 || ny < 1 {
        return Err(field(
            "points x lines",
            format!("{nx} x {ny}"),
            "must be positive",
        ));
    }
    let (nx, ny) = (nx as usize, ny as usize);
    let n = nx
        .checked_mul(ny)
        .filter(|n| *n <= MAX_POINTS)
        .ok_or_else(|| field("points x lines", format!("{nx} x {ny}"), "too large"))?;
    if h.u32(116) as usize != n {
        return Err(field(
            "total points",
            h.u32(116).to_string(),
            &format!("differs from {nx} x {ny}"),
        ));
    }
    Ok((nx, ny, n))
}

/// `dx`, `dy`, `dz` and the height offset in metres from the header's units (`dy = dx` for
/// a profile).
fn spacings(
    path: &Path,
    h: &Header<'_>,
    ny: usize,
    rep: &mut ReadReport,
) -> Result<(f64, f64, f64, f64)> {
    let field = |name: &str, value: String, why: &str| field_error(path, name, value, why);
    let mut unit = |o: usize, axis: &str| -> Result<f64> {
        let u = h.text(o, 16);
        let lu = parse_length_unit(&u).ok_or_else(|| {
            field(
                &format!("{axis} unit"),
                format!("{u:?}"),
                "not a length unit",
            )
        })?;
        rep.unit(
            axis,
            &lu.symbol,
            lu.metres,
            format!("header field {axis} unit {u:?}"),
        );
        Ok(lu.metres)
    };
    let (ux, uy, uz) = (unit(180, "x")?, unit(196, "y")?, unit(212, "z")?);
    let dx = h.f32(120) * ux;
    let dy = if ny == 1 { dx } else { h.f32(124) * uy };
    let dz = h.f32(128) * uz;
    let zoff = h.f32(474) * uz;
    for (name, v) in [("dx", dx), ("dy", dy), ("dz", dz)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(field(name, v.to_string(), "must be positive and finite"));
        }
    }
    Ok((dx, dy, dz, zoff))
}

/// The points' bytes (inflated when compressed), their size budgeted before reading.
fn point_bytes(path: &Path, bytes: &[u8], l: &Layout) -> Result<Vec<u8>> {
    let (nx, ny, bits, start) = (l.nx, l.ny, l.bits, l.start);
    crate::limits::check_budget(
        &format!(".sur matrix of {nx} x {ny} points"),
        l.n as f64,
        8 + bits as usize / 8,
        "the header declares more points than a road measurement holds (corrupt header?)",
    )
    .map_err(|e| super::in_file(path, e))?;
    let need = l.n * bits as usize / 8;
    if l.compressed {
        return inflate(path, bytes.get(start..).unwrap_or(&[]), need);
    }
    let d = bytes.get(start..start + need).ok_or_else(|| {
        format_error(
            path,
            format!(
                "{} bytes of points after the header, {nx} x {ny} points of {bits} bits need {need}: truncated",
                bytes.len().saturating_sub(start)
            ),
        )
    })?;
    Ok(d.to_vec())
}

/// Heights (m) of the points, `x` fastest: `sign (value dz + zoffset)`, NaN for a
/// non-measured point.
fn decode_points(l: &Layout, data: &[u8]) -> Vec<f64> {
    let sign = if l.inversion == 1 { -1.0 } else { 1.0 };
    let mut z = Vec::with_capacity(l.n);
    for c in data.chunks_exact(l.bits as usize / 8) {
        let v = if l.bits == 16 {
            i16::from_le_bytes([c[0], c[1]]) as i32
        } else {
            i32::from_le_bytes([c[0], c[1], c[2], c[3]])
        };
        z.push(if l.special && !(l.zmin..=l.zmax).contains(&v) {
            f64::NAN
        } else {
            sign * (v as f64 * l.dz + l.zoff)
        });
    }
    z
}

/// Decompresses the zlib streams of a `DSCOMPRESSED` object to exactly `need` bytes.
fn inflate(path: &Path, b: &[u8], need: usize) -> Result<Vec<u8>> {
    let bad = |m: String| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!("compressed points: {m}"),
    };
    let u32_at = |o: usize| -> Result<usize> {
        b.get(o..o + 4)
            .map(|s| u32::from_le_bytes(s.try_into().expect("4 bytes")) as usize)
            .ok_or_else(|| bad("the stream directory is truncated".into()))
    };
    let streams = u32_at(0)?;
    if streams == 0 || streams > 1024 {
        return Err(bad(format!("{streams} streams (expected 1 to 1024)")));
    }
    let mut out = Vec::with_capacity(need);
    let mut pos = 4 + 8 * streams;
    for s in 0..streams {
        let raw = u32_at(4 + 8 * s)?;
        let zipped = u32_at(8 + 8 * s)?;
        let chunk = b
            .get(pos..pos + zipped)
            .ok_or_else(|| bad(format!("stream {s} is truncated")))?;
        let before = out.len();
        flate2::read::ZlibDecoder::new(chunk)
            .take((need - before.min(need)) as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| bad(format!("stream {s} is corrupt: {e}")))?;
        if out.len() - before != raw {
            return Err(bad(format!(
                "stream {s} inflates to {} bytes, its directory says {raw}",
                out.len() - before
            )));
        }
        pos += zipped;
    }
    if out.len() != need {
        return Err(bad(format!("{} bytes, the points need {need}", out.len())));
    }
    Ok(out)
}
