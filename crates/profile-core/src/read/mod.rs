//! Readers of measured surface data. Each reader returns a typed error naming the file, the
//! line (for text formats) or the header field, and what was expected.
//!
//! [`read_path`] dispatches on [`ReadOptions::format`] (or on [`detect_format`] when it is
//! `None`) and returns [`SurfaceData`]: a [`MeasuredProfile`] for profiles and a [`Surface`]
//! for areal data (a surface of a single row is returned as a profile).
//! [`read_path_report`] also returns a [`ReadReport`]: encoding, layout, the units applied
//! and where each came from, and what was ignored (shown by `tyre-contact info`).
//!
//! | format | module | what |
//! |---|---|---|
//! | text columns | [`csv_text`] | `z`, `x,z`, `x,y,z` points; headers with units, metadata blocks (stylus profilometers), any separator, decimal comma, UTF-8/UTF-16, gzip |
//! | grid text | [`grid`] | rows of heights; needs `--dx`, `--dy` |
//! | Gwyddion ASCII | [`gwyddion`] | the `# Width:` / `# Height:` / `# Value units:` export |
//! | CAPTIF `.dat` | [`captif`] | the CAPTIF stationary laser profilometer |
//! | X3P | [`x3p`] | ISO 5436-2 |
//! | SDF | [`sdf`] | ISO 25178-7 / BCR ASCII |
//! | Digital Surf `.sur` | [`sur`] | MountainsMap binary, profiles and surfaces |
//! | OpenCRG `.crg` | [`crg`] | ASAM OpenCRG, KRBI / KDBI / LRFI / LDFI |
//!
//! Profile readers share one cleaning path (`docs/method.md`, section 1): positions sorted,
//! resampled to a uniform spacing by bin averaging ([`crate::clean::resample_bins`]), NaN
//! dropouts filled under the [`DropoutPolicy`] ([`crate::clean::fill_dropouts`]). The spacing
//! is, in order of precedence, [`ReadOptions::resample_dx`], [`ReadOptions::dx`], or the data's
//! own interval ([`crate::clean::sampling_interval`]: the mean step for data on a uniform grid
//! up to rounding, else the median step). A spacing finer than the data's own interval is
//! refused: bin averaging cannot refine.
//!
//! Units: a text column whose header names its unit is read in that unit; otherwise
//! [`ReadOptions::units`] applies (positions and heights of text columns and grids). CAPTIF
//! files are always millimetres; X3P, SDF, Gwyddion, `.sur` and OpenCRG carry their own units.
//! The spacings in [`ReadOptions`] are always metres.
//!
//! Each reader keeps its validation in one place: the header or layout checks at the top of
//! its read function, every refusal a [`ProfileError`] naming the file and the line or field.

pub mod captif;
pub mod crg;
pub mod csv_text;
pub mod decode;
pub mod detect;
pub mod grid;
pub mod gwyddion;
pub mod report;
pub mod sdf;
pub mod stream;
pub mod sur;
pub mod table;
pub mod units;
pub mod x3p;

pub use detect::{Format, detect_format};
pub use report::{ReadReport, UnitFound};

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use crate::clean::DropoutPolicy;
use crate::clean::{fill_dropouts, resample_bins, sampling_interval};
use crate::{Profile, ProfileError, Result, Surface};
use decode::read_decoded;

/// Length unit of the numbers in a text file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres.
    #[default]
    M,
    /// Millimetres.
    Mm,
}

impl Units {
    /// Metres per unit.
    pub fn scale(self) -> f64 {
        match self {
            Units::M => 1.0,
            Units::Mm => 1e-3,
        }
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "m" => Ok(Units::M),
            "mm" => Ok(Units::Mm),
            _ => Err(format!("unknown unit `{s}`: expected m or mm")),
        }
    }
}

/// How reference plates are found in a CAPTIF profile ([`captif::detect_plates`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlateOptions {
    /// A sample belongs to a plate when it stands more than this above the median height of
    /// the valid samples (m); default 0.015 m (the plates are about 45 mm high, the texture
    /// within about 7 mm of its median).
    pub threshold: f64,
    /// Low samples shorter than this (m) inside a plate do not end it; default 0.001 m.
    pub bridge: f64,
    /// Extra length trimmed beyond each plate edge (m); default 0.001 m.
    pub margin: f64,
}

impl Default for PlateOptions {
    fn default() -> Self {
        Self {
            threshold: 0.015,
            bridge: 0.001,
            margin: 0.001,
        }
    }
}

/// Options of the readers (see the module doc for precedence and units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ReadOptions {
    /// The format; `None` detects it from the content ([`detect_format`]).
    pub format: Option<Format>,
    /// Unit of the numbers in CSV and grid files.
    pub units: Units,
    /// Sample spacing along travel (m): required for a single `z` column and for grids;
    /// the resampling spacing for `x,z` data.
    pub dx: Option<f64>,
    /// Row spacing across travel (m), required for grids.
    pub dy: Option<f64>,
    /// Resample profiles to this spacing (m) by bin averaging (too-fine data).
    pub resample_dx: Option<f64>,
    /// Limits on the dropouts that may be filled.
    pub dropouts: DropoutPolicy,
    /// Reference-plate detection of CAPTIF files.
    pub plates: PlateOptions,
}

/// A measured profile after cleaning, with what the cleaning found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredProfile {
    /// The uniform, dropout-free profile (heights in metres).
    pub profile: Profile,
    /// Position of the first sample in the file's coordinates (m).
    pub x0: f64,
    /// Fraction of the analysed samples that were dropouts (0..1).
    pub dropout_fraction: f64,
    /// Longest filled gap (m).
    pub longest_gap: f64,
    /// Plate-trimmed x range in the file's coordinates (m), when plates were trimmed.
    pub trimmed: Option<(f64, f64)>,
}

/// What a file holds: a profile or an areal surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceData {
    /// A single profile.
    Profile(MeasuredProfile),
    /// An areal surface.
    Surface(Surface),
}

/// Reads a file of any supported format (see the module doc).
pub fn read_path(path: &Path, opts: &ReadOptions) -> Result<SurfaceData> {
    read_path_report(path, opts).map(|(d, _)| d)
}

/// Reads a file of any supported format and reports what was found (see the module doc).
pub fn read_path_report(path: &Path, opts: &ReadOptions) -> Result<(SurfaceData, ReadReport)> {
    if !path.exists() {
        return Err(ProfileError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let format = match opts.format {
        Some(f) => f,
        None => detect_format(path)?,
    };
    let mut rep = ReadReport {
        format: Some(format),
        ..ReadReport::default()
    };
    let data = read_format(path, format, opts, &mut rep)?;
    check_plausible(path, &data)?;
    Ok((data, rep))
}

/// The plausibility limits of [`crate::limits`] on what a reader returned, with the file
/// in front of the message.
fn check_plausible(path: &Path, data: &SurfaceData) -> Result<()> {
    let checked = match data {
        SurfaceData::Profile(m) => crate::limits::check_profile(&m.profile),
        SurfaceData::Surface(s) => crate::limits::check_surface(s),
    };
    checked.map_err(|e| in_file(path, e))
}

/// A [`ProfileError::Format`] of the file `path`.
fn format_error(path: &Path, message: String) -> ProfileError {
    ProfileError::Format {
        path: path.to_path_buf(),
        message,
    }
}

/// A [`ProfileError::Parse`] of line `line` (one-based) of the file `path`.
fn parse_error(path: &Path, line: usize, message: String) -> ProfileError {
    ProfileError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// `e` with the file it is about.
fn in_file(path: &Path, e: ProfileError) -> ProfileError {
    ProfileError::InFile {
        path: path.to_path_buf(),
        error: Box::new(e),
    }
}

/// One reader, by format.
fn read_format(
    path: &Path,
    format: Format,
    opts: &ReadOptions,
    rep: &mut ReadReport,
) -> Result<SurfaceData> {
    let surface = match format {
        Format::Csv => return csv_text::read_columns(path, opts, rep),
        Format::Captif => {
            let d = read_decoded(path)?;
            rep.encoding = Some(d.encoding);
            rep.gzip = d.gzip;
            rep.unit("x", "mm", 1e-3, "CAPTIF files are in millimetres");
            rep.unit("z", "mm", 1e-3, "CAPTIF files are in millimetres");
            let m = captif::read_captif(path, opts)?;
            return Ok(SurfaceData::Profile(m));
        }
        Format::Crg => return crg::read_crg(path, opts, rep),
        Format::Grid => grid::read_grid_report(path, opts, rep)?,
        Format::Gwyddion => gwyddion::read_gwyddion(path, opts, rep)?,
        Format::X3p => x3p::read_x3p_report(path, rep)?,
        Format::Sdf => {
            rep.unit("x", "m", 1.0, "SDF Xscale (metres)");
            rep.unit("y", "m", 1.0, "SDF Yscale (metres)");
            rep.unit("z", "m", 1.0, "SDF Zscale (metres per data unit)");
            sdf::read_sdf(path)?
        }
        Format::Sur => sur::read_sur(path, opts, rep)?,
    };
    if surface.ny() == 1 {
        let profile = surface.row(0);
        let n = profile.len().max(1) as f64;
        return Ok(SurfaceData::Profile(MeasuredProfile {
            profile,
            x0: 0.0,
            dropout_fraction: rep.missing as f64 / n,
            longest_gap: 0.0,
            trimmed: None,
        }));
    }
    Ok(SurfaceData::Surface(surface))
}

/// Reads the whole file as text (gzip, byte order marks, UTF-16 and Latin-1 decoded:
/// [`decode`]), with a typed error naming it.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    read_decoded(path).map(|d| d.text)
}

/// Checks a user-given spacing along travel against [`crate::limits::check_spacing`].
pub(crate) fn check_spacing(name: &'static str, v: f64) -> Result<f64> {
    crate::limits::check_spacing(name, v)
}

/// The shared cleaning path of profile readers: sorted positions `x` (m) and heights `z`
/// (m, NaN = dropout) to a uniform, filled profile. `trimmed` is passed through.
pub(crate) fn clean_profile(
    path: &Path,
    x: &[f64],
    z: &[f64],
    opts: &ReadOptions,
    trimmed: Option<(f64, f64)>,
) -> Result<MeasuredProfile> {
    let own = sampling_interval(x).ok_or_else(|| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!(
            "need at least two samples at distinct positions, found {}",
            x.len()
        ),
    })?;
    let dx = match (opts.resample_dx, opts.dx) {
        (Some(d), _) => check_spacing("resample_dx", d)?,
        (None, Some(d)) => check_spacing("dx", d)?,
        (None, None) => own,
    };
    if dx < own * (1.0 - 1e-6) {
        return Err(ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "asked spacing {} m is finer than the data's interval {} m; bin averaging cannot refine",
                crate::limits::Num(dx),
                crate::limits::Num(own)
            ),
        });
    }
    let (_, mut zb) = resample_bins(x, z, dx).map_err(|e| match e {
        ProfileError::OverBudget { .. } => in_file(path, e),
        other => other,
    })?;
    let report = fill_dropouts(&mut zb, dx, &opts.dropouts).map_err(|e| match e {
        ProfileError::GapTooLong {
            start,
            length,
            limit,
        } => ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "dropout gap of {:.3} mm at x = {:.3} mm exceeds the limit {:.3} mm (--max-gap)",
                length * 1e3,
                (start + x[0]) * 1e3,
                limit * 1e3
            ),
        },
        ProfileError::TooManyDropouts { fraction, limit } => ProfileError::Format {
            path: path.to_path_buf(),
            message: format!(
                "dropout fraction {:.1} % exceeds the limit {:.1} %",
                fraction * 100.0,
                limit * 100.0
            ),
        },
        other => other,
    })?;
    let profile = Profile::new(dx, zb)?;
    Ok(MeasuredProfile {
        profile,
        x0: x[0],
        dropout_fraction: report.fraction,
        longest_gap: report.longest_gap,
        trimmed,
    })
}
