//! ISO 5436-2 / X3P reader.
//!
//! An X3P file is a zip archive holding `main.xml` (the description) and the binary point
//! data it links to (usually `bindata/data.bin`), optionally a point-validity mask
//! (`bindata/valid.bin`) and `md5checksum.hex` (the MD5 of `main.xml`). What is read:
//!
//! - `Record1/FeatureType`: `SUR` (surface) or `PRF` (profile, one row).
//! - `Record1/Axes/CX`, `CY`: `AxisType` `I` (incremental: positions `Offset + i Increment`,
//!   m). Absolute `A` X/Y axes (an unordered point cloud) are refused.
//! - `Record1/Axes/CZ`: `DataType` of the heights, `D` (f64), `F` (f32), `L` (i32) or `I`
//!   (i16), little-endian; heights are `Offset + Increment * value` (Increment 1 and
//!   Offset 0 when absent, as for float data).
//! - `Record3/MatrixDimension`: `SizeX`, `SizeY`, `SizeZ` (only `SizeZ = 1`, a single
//!   layer); the points are stored with `x` fastest: point `(i, j)` is value `i + SizeX j`.
//! - `Record3/DataLink/PointDataLink`, optional `MD5ChecksumPointData` (checked: a file whose
//!   point data do not match their checksum is refused as corrupt), optional
//!   `ValidPointsLink` (bit `k` of the mask, least significant bit first, is 1 for a valid
//!   point `k`).
//!
//! **Invalid points** (a `NaN` float, or a 0 bit of the mask) become dropouts, filled row by
//! row along `x` under the crate's default dropout policy
//! ([`crate::clean::fill_dropouts`] with [`crate::clean::DropoutPolicy::default`]: gaps up to
//! 10 mm, at most 20 % of a row); a row beyond those limits is an error naming the row, so
//! a surface is never returned with a silently invented patch.
//!
//! The surface's row `j` is the X3P `y` index, its column `i` the `x` index; `dx` and `dy`
//! are the X and Y increments. Offsets are not kept ([`crate::Surface`] starts at 0).

use std::io::Read;
use std::path::{Path, PathBuf};

use ndarray::Array2;

use crate::clean::{DropoutPolicy, fill_dropouts};
use crate::{ProfileError, Result, Surface};

/// The parts of `main.xml` the reader uses, as `(element path, text)` pairs; element names
/// without their namespace prefix, joined by `/` below the root.
fn xml_fields(path: &Path, xml: &[u8]) -> Result<Vec<(String, String)>> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_reader(xml);
    let mut stack: Vec<String> = Vec::new();
    let mut out = Vec::new();
    let mut buf = Vec::new();
    let bad = |m: String| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!("main.xml: {m}"),
    };
    loop {
        match reader.read_event_into(&mut buf) {
            Ok(Event::Start(e)) => {
                stack.push(String::from_utf8_lossy(e.local_name().as_ref()).into_owned());
            }
            Ok(Event::End(_)) => {
                stack.pop();
            }
            Ok(Event::Text(t)) => {
                let text = t
                    .decode()
                    .map_err(|e| bad(format!("bad text: {e}")))?
                    .trim()
                    .to_string();
                if !text.is_empty() && stack.len() > 1 {
                    out.push((stack[1..].join("/"), text));
                }
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => {
                return Err(bad(format!(
                    "not well-formed XML at byte {}: {e}",
                    reader.error_position()
                )));
            }
        }
        buf.clear();
    }
    if !stack.is_empty() {
        return Err(bad(format!(
            "truncated: element <{}> not closed",
            stack.join("/")
        )));
    }
    Ok(out)
}

/// Height encodings of X3P.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DataType {
    I16,
    I32,
    F32,
    F64,
}

impl DataType {
    fn size(self) -> usize {
        match self {
            DataType::I16 => 2,
            DataType::I32 | DataType::F32 => 4,
            DataType::F64 => 8,
        }
    }
}

struct Fields<'a> {
    path: &'a Path,
    f: Vec<(String, String)>,
}

impl Fields<'_> {
    fn get(&self, key: &str) -> Option<&str> {
        self.f
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    fn err(&self, m: String) -> ProfileError {
        ProfileError::Format {
            path: self.path.to_path_buf(),
            message: m,
        }
    }
    fn need(&self, key: &str) -> Result<&str> {
        self.get(key)
            .ok_or_else(|| self.err(format!("main.xml has no {key}")))
    }
    fn num(&self, key: &str) -> Result<Option<f64>> {
        match self.get(key) {
            None => Ok(None),
            Some(s) => match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(self.err(format!("main.xml {key} `{s}` is not a finite number"))),
            },
        }
    }
    fn size(&self, key: &str) -> Result<usize> {
        let s = self.need(key)?;
        s.parse::<usize>()
            .map_err(|_| self.err(format!("main.xml {key} `{s}` is not a count")))
    }
}

fn zip_err(path: &Path, what: &str, e: impl std::fmt::Display) -> ProfileError {
    ProfileError::Format {
        path: path.to_path_buf(),
        message: format!("{what}: {e}"),
    }
}

/// Reads a zip entry fully, refusing more than `limit` bytes.
fn read_entry<R: std::io::Read + std::io::Seek>(
    path: &Path,
    zip: &mut zip::ZipArchive<R>,
    name: &str,
    limit: u64,
) -> Result<Vec<u8>> {
    let entry = zip.by_name(name).map_err(|e| match e {
        zip::result::ZipError::FileNotFound => ProfileError::Format {
            path: path.to_path_buf(),
            message: format!("the archive holds no `{name}`: not a complete X3P file"),
        },
        e => zip_err(path, &format!("cannot open `{name}` in the archive"), e),
    })?;
    let mut out = Vec::new();
    entry
        .take(limit)
        .read_to_end(&mut out)
        .map_err(|e| zip_err(path, &format!("`{name}` is corrupt or truncated"), e))?;
    Ok(out)
}

/// Opens an X3P archive, with typed errors for a missing, truncated or non-zip file.
pub(crate) fn open_archive(path: &Path) -> Result<zip::ZipArchive<std::fs::File>> {
    let file = std::fs::File::open(path).map_err(|source| ProfileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    zip::ZipArchive::new(file).map_err(|e| zip_err(path, "not a readable zip archive (X3P)", e))
}

/// The grid of an X3P file before invalid points are filled.
#[derive(Debug, Clone, PartialEq)]
pub struct X3pGrid {
    /// Spacing along x (m), the X increment.
    pub dx: f64,
    /// Spacing along y (m), the Y increment.
    pub dy: f64,
    /// Offsets of the X and Y axes (m).
    pub offset: (f64, f64),
    /// Heights (m), `SizeY` rows by `SizeX` columns; `NaN` at invalid points.
    pub z: Array2<f64>,
    /// Number of invalid points.
    pub invalid: usize,
}

/// Reads an X3P file's grid with invalid points as `NaN` (module documentation).
pub fn read_x3p_grid(path: &Path) -> Result<X3pGrid> {
    let mut zip = open_archive(path)?;
    let xml = read_main_xml(path, &mut zip)?;
    let f = Fields {
        path,
        f: xml_fields(path, &xml)?,
    };
    if let Some(t) = f
        .get("Record1/FeatureType")
        .filter(|t| *t != "SUR" && *t != "PRF")
    {
        return Err(f.err(format!("FeatureType `{t}` is not supported (SUR or PRF)")));
    }
    let (dx, dy, offset) = axes(&f)?;
    let m = matrix(&f)?;
    let data = read_points(&f, &mut zip, &m)?;
    let mask = read_mask(&f, &mut zip, m.npts)?;
    let mut z = Array2::<f64>::zeros((m.ny, m.nx));
    let mut invalid = 0usize;
    for (k, c) in data.chunks_exact(m.dt.size()).enumerate() {
        let raw = match m.dt {
            DataType::F64 => f64::from_le_bytes(c.try_into().expect("8 bytes")),
            DataType::F32 => f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
            DataType::I32 => i32::from_le_bytes(c.try_into().expect("4 bytes")) as f64,
            DataType::I16 => i16::from_le_bytes(c.try_into().expect("2 bytes")) as f64,
        };
        let ok = mask.as_ref().is_none_or(|m| (m[k / 8] >> (k % 8)) & 1 == 1) && raw.is_finite();
        let v = if ok {
            m.z_off + m.z_inc * raw
        } else {
            f64::NAN
        };
        if !ok {
            invalid += 1;
        }
        z[[k / m.nx, k % m.nx]] = v;
    }
    Ok(X3pGrid {
        dx,
        dy,
        offset,
        z,
        invalid,
    })
}

/// `main.xml`, checked against `md5checksum.hex` when the archive has one.
fn read_main_xml(path: &Path, zip: &mut zip::ZipArchive<std::fs::File>) -> Result<Vec<u8>> {
    let xml = read_entry(path, zip, "main.xml", 64 << 20)?;
    if zip.by_name("md5checksum.hex").is_ok() {
        let sum = read_entry(path, zip, "md5checksum.hex", 4096)?;
        let want: String = String::from_utf8_lossy(&sum).chars().take(32).collect();
        let got = hex(&md5(&xml));
        if !got.eq_ignore_ascii_case(&want) {
            return Err(ProfileError::Format {
                path: path.to_path_buf(),
                message: format!(
                    "main.xml does not match md5checksum.hex ({got} != {want}): corrupt"
                ),
            });
        }
    }
    Ok(xml)
}

/// The X and Y increments (m, a profile may omit Y's) and the axes' offsets; both axes must
/// be incremental.
fn axes(f: &Fields<'_>) -> Result<(f64, f64, (f64, f64))> {
    for ax in ["CX", "CY"] {
        let t = f.need(&format!("Record1/Axes/{ax}/AxisType"))?;
        if t != "I" {
            return Err(f.err(format!(
                "axis {ax} has AxisType `{t}`: only incremental (I) X and Y axes are supported"
            )));
        }
    }
    let inc = |ax: &str| -> Result<f64> {
        let key = format!("Record1/Axes/{ax}/Increment");
        match f.num(&key)? {
            Some(v) if v > 0.0 => Ok(v),
            Some(v) => Err(ProfileError::InvalidParameter {
                name: if ax == "CX" {
                    "X3P CX Increment"
                } else {
                    "X3P CY Increment"
                },
                value: v,
                reason: "the axis increment must be positive",
            }),
            None => Err(f.err(format!("main.xml has no {key}"))),
        }
    };
    let dx = inc("CX")?;
    let dy = inc("CY").or_else(|e| {
        // A profile (one row) may omit the Y increment.
        if f.get("Record1/Axes/CY/Increment").is_none() {
            Ok(dx)
        } else {
            Err(e)
        }
    })?;
    let offset = (
        f.num("Record1/Axes/CX/Offset")?.unwrap_or(0.0),
        f.num("Record1/Axes/CY/Offset")?.unwrap_or(0.0),
    );
    Ok((dx, dy, offset))
}

/// The declared point matrix: its type, height scale and size.
struct Matrix {
    dt: DataType,
    z_inc: f64,
    z_off: f64,
    nx: usize,
    ny: usize,
    /// `nx * ny`.
    npts: usize,
}

/// The CZ axis and the matrix dimensions, checked against the budget before the entry is
/// inflated: a small archive can declare gigabytes.
fn matrix(f: &Fields<'_>) -> Result<Matrix> {
    let dt = match f.need("Record1/Axes/CZ/DataType")? {
        "D" => DataType::F64,
        "F" => DataType::F32,
        "L" => DataType::I32,
        "I" => DataType::I16,
        other => {
            return Err(f.err(format!("CZ DataType `{other}` is not one of D, F, L, I")));
        }
    };
    let z_inc = f.num("Record1/Axes/CZ/Increment")?.unwrap_or(1.0);
    let z_off = f.num("Record1/Axes/CZ/Offset")?.unwrap_or(0.0);
    let nx = f.size("Record3/MatrixDimension/SizeX")?;
    let ny = f.size("Record3/MatrixDimension/SizeY")?;
    let nz = f.size("Record3/MatrixDimension/SizeZ")?;
    if nz != 1 {
        return Err(f.err(format!(
            "SizeZ = {nz}: only single-layer matrices (SizeZ = 1) are supported"
        )));
    }
    if nx == 0 || ny == 0 {
        return Err(f.err(format!("empty matrix {nx} x {ny}")));
    }
    let npts = nx
        .checked_mul(ny)
        .filter(|n| n.checked_mul(8).is_some())
        .ok_or_else(|| f.err(format!("matrix {nx} x {ny} is too large")))?;
    crate::limits::check_budget(
        &format!("X3P matrix of {nx} x {ny} points"),
        npts as f64,
        8 + dt.size(),
        "the file declares more points than a road measurement holds (corrupt header?)",
    )
    .map_err(|e| super::in_file(f.path, e))?;
    Ok(Matrix {
        dt,
        z_inc,
        z_off,
        nx,
        ny,
        npts,
    })
}

/// The binary point data of the matrix `m`, its size and (when given) MD5 checked.
fn read_points(
    f: &Fields<'_>,
    zip: &mut zip::ZipArchive<std::fs::File>,
    m: &Matrix,
) -> Result<Vec<u8>> {
    let (nx, ny, dt) = (m.nx, m.ny, m.dt);
    let need = m.npts * dt.size();
    let link = f
        .get("Record3/DataLink/PointDataLink")
        .ok_or_else(|| f.err("main.xml has no Record3/DataLink/PointDataLink (inline XML point lists are not supported)".into()))?
        .to_string();
    let data = read_entry(f.path, zip, &link, need as u64 + 1)?;
    if data.len() != need {
        return Err(f.err(format!(
            "`{link}` holds {} bytes, the {nx} x {ny} matrix of type {dt:?} needs {need}: truncated or corrupt",
            data.len()
        )));
    }
    if let Some(sum) = f.get("Record3/DataLink/MD5ChecksumPointData") {
        let got = hex(&md5(&data));
        if !got.eq_ignore_ascii_case(sum) {
            return Err(f.err(format!(
                "`{link}` does not match its MD5 checksum ({got} != {sum}): corrupt"
            )));
        }
    }
    Ok(data)
}

/// The validity mask of `npts` points (one bit a point), when the file has one.
fn read_mask(
    f: &Fields<'_>,
    zip: &mut zip::ZipArchive<std::fs::File>,
    npts: usize,
) -> Result<Option<Vec<u8>>> {
    let Some(vl) = f.get("Record3/DataLink/ValidPointsLink") else {
        return Ok(None);
    };
    let vl = vl.to_string();
    let m = read_entry(f.path, zip, &vl, npts.div_ceil(8) as u64 + 1)?;
    if m.len() < npts.div_ceil(8) {
        return Err(f.err(format!(
            "`{vl}` holds {} bytes, the validity mask of {npts} points needs {}",
            m.len(),
            npts.div_ceil(8)
        )));
    }
    Ok(Some(m))
}

/// Reads an X3P file (a zip holding `main.xml` and the binary point data) into a surface;
/// invalid points are filled along rows under the default dropout policy (module doc).
pub fn read_x3p(path: &Path) -> Result<Surface> {
    read_x3p_report(path, &mut super::ReadReport::default())
}

/// [`read_x3p`], filling `rep`.
pub fn read_x3p_report(path: &Path, rep: &mut super::ReadReport) -> Result<Surface> {
    let mut g = read_x3p_grid(path)?;
    for axis in ["x", "y", "z"] {
        rep.unit(axis, "m", 1.0, "ISO 5436-2 axes are in metres");
    }
    rep.values = g.z.len();
    rep.missing = g.invalid;
    if g.offset != (0.0, 0.0) {
        rep.note(format!(
            "axis offsets ({} m, {} m) not kept: the surface starts at 0",
            g.offset.0, g.offset.1
        ));
    }
    if g.invalid > 0 {
        let policy = DropoutPolicy::default();
        for (j, mut row) in g.z.rows_mut().into_iter().enumerate() {
            if row.iter().any(|v| v.is_nan()) {
                let mut r = row.to_vec();
                fill_dropouts(&mut r, g.dx, &policy).map_err(|e| ProfileError::Format {
                    path: PathBuf::from(path),
                    message: format!(
                        "row {j} (y index) has invalid points that cannot be filled: {e}"
                    ),
                })?;
                row.iter_mut().zip(r).for_each(|(a, b)| *a = b);
            }
        }
    }
    Surface::new(g.dx, g.dy, g.z)
}

/// Lower-case hexadecimal.
pub(crate) fn hex(b: &[u8]) -> String {
    b.iter().map(|v| format!("{v:02x}")).collect()
}

/// MD5 digest (RFC 1321) of `data`: X3P stores it for `main.xml` and the point data.
pub(crate) fn md5(data: &[u8]) -> [u8; 16] {
    const S: [u32; 64] = [
        7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 5, 9, 14, 20, 5, 9, 14, 20, 5,
        9, 14, 20, 5, 9, 14, 20, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 6, 10,
        15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21,
    ];
    let k: Vec<u32> = (0..64)
        .map(|i| ((i as f64 + 1.0).sin().abs() * 4294967296.0) as u32)
        .collect();
    let mut h: [u32; 4] = [0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476];
    let mut msg = data.to_vec();
    let bits = (data.len() as u64).wrapping_mul(8);
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&bits.to_le_bytes());
    for block in msg.chunks_exact(64) {
        let m: Vec<u32> = block
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let (mut a, mut b, mut c, mut d) = (h[0], h[1], h[2], h[3]);
        for i in 0..64 {
            let (f, g) = match i / 16 {
                0 => ((b & c) | (!b & d), i),
                1 => ((d & b) | (!d & c), (5 * i + 1) % 16),
                2 => (b ^ c ^ d, (3 * i + 5) % 16),
                _ => (c ^ (b | !d), (7 * i) % 16),
            };
            let t = d;
            d = c;
            c = b;
            b = b.wrapping_add(
                a.wrapping_add(f)
                    .wrapping_add(k[i])
                    .wrapping_add(m[g])
                    .rotate_left(S[i]),
            );
            a = t;
        }
        h[0] = h[0].wrapping_add(a);
        h[1] = h[1].wrapping_add(b);
        h[2] = h[2].wrapping_add(c);
        h[3] = h[3].wrapping_add(d);
    }
    let mut out = [0u8; 16];
    for (i, v) in h.iter().enumerate() {
        out[4 * i..4 * i + 4].copy_from_slice(&v.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn md5_rfc1321_vectors() {
        assert_eq!(hex(&md5(b"")), "d41d8cd98f00b204e9800998ecf8427e");
        assert_eq!(hex(&md5(b"abc")), "900150983cd24fb0d6963f7d28e17f72");
        assert_eq!(
            hex(&md5(
                b"12345678901234567890123456789012345678901234567890123456789012345678901234567890"
            )),
            "57edf4a22be3c955ac49da2e2107b67a"
        );
    }
}
