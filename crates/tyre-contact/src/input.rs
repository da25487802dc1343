//! Input handling shared by the subcommands: the `--input ...` flags ([`InputArgs`], flatten
//! it into a command's `Args`) and the loaded data ([`LoadedInput`]).
//!
//! Without `--input` the embedded default particulate surface
//! ([`profile_core::synth::default_surface_with_seed`], seed `--seed`) is used, so that the first
//! command a new user types shows a result. Spacings and gap limits are always metres;
//! `--units` only says how the numbers inside CSV and grid files are written.

use std::path::PathBuf;

use anyhow::Context;
use profile_core::read::{
    DropoutPolicy, Format, ReadOptions, ReadReport, SurfaceData, Units, read_path_report,
};
use profile_core::strip::{StripVariant, strip_profile, strips_across};
use profile_core::synth::{DEFAULT_SEED, default_surface_with_seed};
use profile_core::{Parallelism, Profile, ProfileError};

/// File format as given on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum FormatArg {
    /// Detect the format from the file's content.
    #[default]
    Auto,
    /// Text columns: `z`, `x,z` or `x,y,z`, units from the header, any separator.
    Csv,
    /// CAPTIF stationary laser profilometer `.dat`.
    Captif,
    /// Plain grid text of a surface (rows of heights; needs --dx and --dy).
    Grid,
    /// ISO 5436-2 X3P.
    X3p,
    /// ISO 25178-7 / BCR SDF.
    Sdf,
    /// Gwyddion's ASCII data matrix export.
    Gwyddion,
    /// Digital Surf `.sur` (MountainsMap).
    Sur,
    /// ASAM OpenCRG `.crg`.
    Crg,
}

impl FormatArg {
    /// The reader's format; `None` for detection.
    pub fn format(self) -> Option<Format> {
        match self {
            Self::Auto => None,
            Self::Csv => Some(Format::Csv),
            Self::Captif => Some(Format::Captif),
            Self::Grid => Some(Format::Grid),
            Self::X3p => Some(Format::X3p),
            Self::Sdf => Some(Format::Sdf),
            Self::Gwyddion => Some(Format::Gwyddion),
            Self::Sur => Some(Format::Sur),
            Self::Crg => Some(Format::Crg),
        }
    }
}

/// Length unit of the numbers in a text file, as given on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum UnitsArg {
    /// Metres.
    #[default]
    M,
    /// Millimetres.
    Mm,
}

fn parse_strip(s: &str) -> Result<StripVariant, String> {
    s.parse()
}

/// The input flags of every subcommand.
#[derive(clap::Args, Debug, Clone)]
pub struct InputArgs {
    /// Surface data file; without it the embedded default particulate surface is used.
    #[arg(long, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Format of the input file.
    #[arg(long, value_enum, default_value_t = FormatArg::Auto)]
    pub format: FormatArg,
    /// Unit of the numbers in text columns whose header names no unit, and in grid files
    /// (CAPTIF is always mm; the other formats carry their units).
    #[arg(long, value_enum, default_value_t = UnitsArg::M)]
    pub units: UnitsArg,
    /// Sample spacing along travel (m): needed for a single `z` column and for grids; for
    /// `x,z` data the spacing to resample to by bin averaging.
    #[arg(long, value_name = "DX")]
    pub dx: Option<f64>,
    /// Row spacing across travel (m), needed for grids.
    #[arg(long, value_name = "DY")]
    pub dy: Option<f64>,
    /// Strip profile of a surface: single, triple or full (`docs/method.md`, section 1).
    #[arg(long, value_parser = parse_strip, default_value = "triple", value_name = "single|triple|full")]
    pub strip: StripVariant,
    /// Strip width D (m), the largest stone.
    #[arg(long, value_name = "D", default_value_t = 0.01)]
    pub strip_width: f64,
    /// Longest dropout gap filled by interpolation (m); longer gaps are refused.
    #[arg(long, value_name = "LEN", default_value_t = 0.01)]
    pub max_gap: f64,
    /// Largest dropout fraction (0..1) accepted.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.2)]
    pub max_dropouts: f64,
    /// Seed of the embedded default surface (used without --input).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
}

impl Default for InputArgs {
    fn default() -> Self {
        Self {
            input: None,
            format: FormatArg::Auto,
            units: UnitsArg::M,
            dx: None,
            dy: None,
            strip: StripVariant::Triple,
            strip_width: 0.01,
            max_gap: 0.01,
            max_dropouts: 0.2,
            seed: DEFAULT_SEED,
        }
    }
}

/// Data loaded from `--input` (or the embedded default).
#[derive(Debug, Clone)]
pub struct LoadedInput {
    /// The file path, or `embedded default particulate surface (seed N)`.
    pub name: String,
    /// The profile or surface.
    pub data: SurfaceData,
}

impl InputArgs {
    /// The reader options these flags ask for.
    pub fn read_options(&self) -> ReadOptions {
        ReadOptions {
            format: self.format.format(),
            units: match self.units {
                UnitsArg::M => Units::M,
                UnitsArg::Mm => Units::Mm,
            },
            dx: self.dx,
            dy: self.dy,
            dropouts: DropoutPolicy {
                max_gap: self.max_gap,
                max_fraction: self.max_dropouts,
            },
            ..ReadOptions::default()
        }
    }

    /// Loads the input file, or generates the embedded default surface.
    pub fn load(&self) -> anyhow::Result<LoadedInput> {
        self.load_with_report().map(|(l, _)| l)
    }

    /// [`InputArgs::load`], with what the reader found in the file (`None` for the embedded
    /// default).
    pub fn load_with_report(&self) -> anyhow::Result<(LoadedInput, Option<ReadReport>)> {
        let Some(path) = &self.input else {
            return Ok((
                LoadedInput {
                    name: format!("embedded default particulate surface (seed {})", self.seed),
                    data: SurfaceData::Surface(default_surface_with_seed(self.seed)),
                },
                None,
            ));
        };
        let name = path.display().to_string();
        let (data, report) = read_path_report(path, &self.read_options()).map_err(|e| {
            // One line: the error's own message (which names the file for I/O, parse and
            // format errors; the others get the file in front).
            let names_file = matches!(
                e,
                ProfileError::Io { .. }
                    | ProfileError::Write { .. }
                    | ProfileError::Parse { .. }
                    | ProfileError::Format { .. }
                    | ProfileError::InFile { .. }
            );
            if names_file {
                anyhow::anyhow!("{e}")
            } else {
                anyhow::anyhow!("{name}: {e}")
            }
        })?;
        Ok((LoadedInput { name, data }, Some(report)))
    }
}

impl LoadedInput {
    /// The profile to analyse: a profile itself, or the strip profile of the centre strip
    /// of a surface.
    pub fn analysis_profile(
        &self,
        variant: StripVariant,
        strip_width: f64,
    ) -> anyhow::Result<Profile> {
        match &self.data {
            SurfaceData::Profile(m) => Ok(m.profile.clone()),
            SurfaceData::Surface(s) => {
                let centre = (s.ny() as f64 - 1.0) * s.dy / 2.0;
                strip_profile(s, centre, strip_width, variant).with_context(|| {
                    format!("{}: {variant} strip of width {strip_width} m", self.name)
                })
            }
        }
    }

    /// [`LoadedInput::analysis_profile`], refused when it is too short to be analysed as a
    /// road (envelope, pressure curve): fewer than
    /// [`profile_core::limits::MIN_ROAD_SAMPLES`] samples or
    /// [`profile_core::limits::MIN_ROAD_STONES`] strip widths.
    pub fn road_profile(&self, variant: StripVariant, strip_width: f64) -> anyhow::Result<Profile> {
        let p = self.analysis_profile(variant, strip_width)?;
        profile_core::limits::check_road_length(&p, strip_width)
            .map_err(|e| anyhow::anyhow!("{}: {e}", self.name))?;
        Ok(p)
    }

    /// The strip profiles across a tyre width: `floor(b/D)` strips of a surface (in
    /// parallel), or the one profile.
    pub fn strips(
        &self,
        tyre_width: f64,
        strip_width: f64,
        variant: StripVariant,
    ) -> anyhow::Result<Vec<Profile>> {
        match &self.data {
            SurfaceData::Profile(m) => Ok(vec![m.profile.clone()]),
            SurfaceData::Surface(s) => {
                strips_across(s, tyre_width, strip_width, variant, Parallelism::Rayon)
                    .with_context(|| format!("{}: strips across {tyre_width} m", self.name))
            }
        }
    }

    /// A one-line description of the data: samples, spacing, dropouts and trimming.
    pub fn describe(&self) -> String {
        match &self.data {
            SurfaceData::Profile(m) => {
                let mut s = format!(
                    "profile of {} samples at dx = {:.4} mm ({:.1} mm long), dropouts {:.2} % filled (longest gap {:.3} mm)",
                    m.profile.len(),
                    m.profile.dx * 1e3,
                    m.profile.length() * 1e3,
                    m.dropout_fraction * 100.0,
                    m.longest_gap * 1e3
                );
                if let Some((a, b)) = m.trimmed {
                    s += &format!(
                        ", plates trimmed: {:.3}..{:.3} mm analysed",
                        a * 1e3,
                        b * 1e3
                    );
                }
                s
            }
            SurfaceData::Surface(s) => format!(
                "surface of {} x {} samples at dx = {:.4} mm, dy = {:.4} mm",
                s.nx(),
                s.ny(),
                s.dx * 1e3,
                s.dy * 1e3
            ),
        }
    }
}
