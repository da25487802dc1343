//! Writers: CSV for profiles, X3P (ISO 5436-2) for surfaces and profiles, ASAM OpenCRG
//! ([`crg`]) for surfaces and profiles.
//!
//! All write SI units and read back through this crate's readers to the same numbers, to
//! the precision the format stores (round-trip tests in `tests/it/formats.rs` and
//! `tests/it/crg.rs`): CSV prints every number with Rust's shortest representation that
//! parses back exactly; X3P stores heights as little-endian f64 (`DataType D`), a surface as
//! `FeatureType SUR` and a profile as `PRF` (one row); OpenCRG as its module says. Every
//! writer refuses non-finite heights or spacings with a typed error.

pub mod crg;

pub use crg::{write_crg_profile, write_crg_surface};

use std::io::Write;
use std::path::Path;

use crate::error::positive_finite;
use crate::read::x3p::{hex, md5};
use crate::{Profile, ProfileError, Result, Surface};

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> ProfileError + '_ {
    move |source| ProfileError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes a profile as CSV: header `x,z`, then `x = r dx` and `z` in metres, one sample a
/// line.
pub fn write_profile_csv(path: &Path, profile: &Profile) -> Result<()> {
    let file = std::fs::File::create(path).map_err(io_err(path))?;
    let mut w = std::io::BufWriter::new(file);
    let mut body = String::with_capacity(32 * profile.len() + 8);
    body.push_str("x,z\n");
    for (r, z) in profile.z.iter().enumerate() {
        body.push_str(&format!("{:?},{:?}\n", profile.x(r), z));
    }
    w.write_all(body.as_bytes()).map_err(io_err(path))?;
    w.flush().map_err(io_err(path))
}

/// Civil UTC date-time `YYYY-MM-DDThh:mm:ss` of a Unix time (Howard Hinnant's
/// days-to-civil algorithm).
fn utc_datetime(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

/// The `main.xml` of an X3P grid (`SUR` or `PRF`) with incremental X/Y axes and f64
/// heights.
fn main_xml(s: &Surface, feature: &str, data_md5: &str, date: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<p:ISO5436_2 xmlns:p="http://www.opengps.eu/2008/ISO5436_2" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:schemaLocation="http://www.opengps.eu/2008/ISO5436_2 http://www.opengps.eu/2008/ISO5436_2/ISO5436_2.xsd">
  <Record1>
    <Revision>ISO5436 - 2000</Revision>
    <FeatureType>{feature}</FeatureType>
    <Axes>
      <CX>
        <AxisType>I</AxisType>
        <DataType>D</DataType>
        <Increment>{dx:e}</Increment>
        <Offset>0</Offset>
      </CX>
      <CY>
        <AxisType>I</AxisType>
        <DataType>D</DataType>
        <Increment>{dy:e}</Increment>
        <Offset>0</Offset>
      </CY>
      <CZ>
        <AxisType>A</AxisType>
        <DataType>D</DataType>
      </CZ>
    </Axes>
  </Record1>
  <Record2>
    <Date>{date}</Date>
    <Instrument>
      <Manufacturer>tyre-contact</Manufacturer>
      <Model>profile-core</Model>
      <Serial>not available</Serial>
      <Version>{version}</Version>
    </Instrument>
    <CalibrationDate>{date}</CalibrationDate>
    <ProbingSystem>
      <Type>Software</Type>
      <Identification>not available</Identification>
    </ProbingSystem>
    <Comment>written by tyre-contact; heights in metres</Comment>
  </Record2>
  <Record3>
    <MatrixDimension>
      <SizeX>{nx}</SizeX>
      <SizeY>{ny}</SizeY>
      <SizeZ>1</SizeZ>
    </MatrixDimension>
    <DataLink>
      <PointDataLink>bindata/data.bin</PointDataLink>
      <MD5ChecksumPointData>{md5}</MD5ChecksumPointData>
    </DataLink>
  </Record3>
  <Record4>
    <ChecksumFile>md5checksum.hex</ChecksumFile>
  </Record4>
</p:ISO5436_2>
"#,
        dx = s.dx,
        dy = s.dy,
        nx = s.nx(),
        ny = s.ny(),
        md5 = data_md5.to_ascii_uppercase(),
        version = env!("CARGO_PKG_VERSION"),
    )
}

/// Writes a surface as X3P (ISO 5436-2): `main.xml` (incremental X/Y axes with the grid
/// spacings, `SizeZ = 1`), `bindata/data.bin` (little-endian f64 heights, `x` fastest, with
/// its MD5 in `MD5ChecksumPointData`) and `md5checksum.hex` (the MD5 of `main.xml`, as
/// `hex *main.xml`), deflate-compressed.
pub fn write_x3p(path: &Path, surface: &Surface) -> Result<()> {
    write_x3p_grid(path, surface, "SUR")
}

/// Writes a profile as X3P: `FeatureType PRF`, one row (`SizeY = 1`), the Y increment equal
/// to the X increment; otherwise as [`write_x3p`].
pub fn write_x3p_profile(path: &Path, profile: &Profile) -> Result<()> {
    let z = ndarray::Array2::from_shape_vec((1, profile.len()), profile.z.clone())
        .map_err(|e| ProfileError::Invalid(format!("profile to X3P: {e}")))?;
    let s = Surface {
        dx: profile.dx,
        dy: profile.dx,
        z,
    };
    write_x3p_grid(path, &s, "PRF")
}

fn write_x3p_grid(path: &Path, surface: &Surface, feature: &str) -> Result<()> {
    for (name, v) in [("dx", surface.dx), ("dy", surface.dy)] {
        positive_finite(name, v, "spacing must be positive and finite to write X3P")?;
    }
    if let Some(((j, i), _)) = surface.z.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(ProfileError::Invalid(format!(
            "height at row {j}, column {i} is not finite: X3P is written from finite heights only"
        )));
    }
    if surface.z.is_empty() {
        return Err(ProfileError::TooShort {
            samples: 0,
            needed: 1,
        });
    }
    let mut data = Vec::with_capacity(8 * surface.z.len());
    for row in surface.z.rows() {
        for v in row {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    let date = utc_datetime(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0),
    );
    let xml = main_xml(surface, feature, &hex(&md5(&data)), &date);
    let checksum = format!("{} *main.xml\n", hex(&md5(xml.as_bytes())));
    let file = std::fs::File::create(path).map_err(io_err(path))?;
    let mut zip = zip::ZipWriter::new(std::io::BufWriter::new(file));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let zerr = |e: zip::result::ZipError| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!("cannot write the X3P archive: {e}"),
    };
    for (name, bytes) in [
        ("main.xml", xml.as_bytes()),
        ("bindata/data.bin", &data[..]),
        ("md5checksum.hex", checksum.as_bytes()),
    ] {
        zip.start_file(name, opts).map_err(zerr)?;
        zip.write_all(bytes).map_err(io_err(path))?;
    }
    let mut inner = zip.finish().map_err(zerr)?;
    inner.flush().map_err(io_err(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(utc_datetime(0), "1970-01-01T00:00:00");
        // 2000-03-01 00:00:00 UTC = 951868800 (leap-year boundary), 2026-12-14 03:40:31.
        assert_eq!(utc_datetime(951_868_800), "2000-03-01T00:00:00");
        assert_eq!(utc_datetime(1_797_219_631), "2026-12-14T03:40:31");
    }
}
