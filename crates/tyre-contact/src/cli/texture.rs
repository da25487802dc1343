//! `tyre-contact texture`: ISO 13473-1 mean profile depth (MPD), estimated texture depth,
//! the mean segment depth of every 100 mm segment (valid or not, with the reason) and the
//! one-third-octave texture spectrum (ISO 13473-4 style, 2 mm to 500 mm where the data
//! allow), from [`profile_core::texture`].
//!
//! What is analysed:
//! - a CAPTIF `.dat` file: the raw scan as stored (dropouts and reference plates are part of
//!   the MPD chain), with plate detection on under either preset;
//! - another profile (CSV): the profile as read (dropouts already filled by the reader);
//! - a surface (X3P, SDF, grid, or the embedded default without `--input`): its centre row
//!   (`y` index `ny / 2`), said in the output.
//!
//! `--json` prints one object in SI units: `mpd`, `etd`, `msd_std` (sample standard
//! deviation of the valid MSD), `valid_segments`, `total_segments`, `segments` (`index`,
//! `start`, `msd`, `valid`, `reason`) and `third_octave` (`wavelength`, `level_db` re
//! 1e-6 m).

use std::io::Write;

use anyhow::Context;
use profile_core::read::captif::read_captif_raw;
use profile_core::read::{Format, SurfaceData, detect_format};
use profile_core::texture::{
    MpdParams, MpdResult, PlateParams, SlopeSuppression, mean_profile_depth,
    mean_profile_depth_profile,
};
use tyre_contact::input::InputArgs;

/// MPD parameter presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Preset {
    /// ISO 13473-1:2019 (alpha = 3, 174.2 mm high-pass slope suppression).
    #[default]
    Iso,
    /// CAPTIF's open implementation (alpha = 6, per-segment line fit, plates, rounding).
    Captif,
}

/// Slope suppression as given on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SlopeArg {
    /// Least-squares line per segment (spot measurements).
    Line,
    /// 174.2 mm Butterworth high-pass (continuous profiles).
    HighPass,
}

/// Options of `tyre-contact texture`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data.
    #[command(flatten)]
    pub input: InputArgs,
    /// Parameter preset of the MPD chain.
    #[arg(long, value_enum, default_value_t = Preset::Iso)]
    pub preset: Preset,
    /// Spike threshold factor alpha (threshold alpha x spacing), overriding the preset.
    #[arg(long, value_name = "ALPHA")]
    pub spike_alpha: Option<f64>,
    /// Slope suppression, overriding the preset.
    #[arg(long, value_enum)]
    pub slope: Option<SlopeArg>,
    /// Segment length (m), overriding the preset's 0.1 m.
    #[arg(long, value_name = "LEN")]
    pub segment_length: Option<f64>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut params = match args.preset {
        Preset::Iso => MpdParams::iso(),
        Preset::Captif => MpdParams::captif(),
    };
    if let Some(a) = args.spike_alpha {
        params.spike_alpha = a;
    }
    if let Some(s) = args.slope {
        params.slope = match s {
            SlopeArg::Line => SlopeSuppression::LineFit,
            SlopeArg::HighPass => SlopeSuppression::HighPass { cutoff: 0.1742 },
        };
    }
    if let Some(l) = args.segment_length {
        params.segment_length = l;
    }
    let format = match (&args.input.input, args.input.format.format()) {
        (Some(_), Some(f)) => Some(f),
        (Some(p), None) => Some(detect_format(p)?),
        (None, _) => None,
    };
    let (name, what, result) =
        if let (Some(path), Some(Format::Captif)) = (&args.input.input, format) {
            let raw = read_captif_raw(path)?;
            if params.plates.is_none() {
                params.plates = Some(PlateParams::default());
            }
            let r = mean_profile_depth(&raw.x, &raw.z, &params)
                .with_context(|| format!("{}: MPD", path.display()))?;
            let what = format!(
                "CAPTIF scan of {} samples, plates trimmed: {:.3}..{:.3} mm analysed",
                raw.x.len(),
                r.range.0 * 1e3,
                r.range.1 * 1e3
            );
            (path.display().to_string(), what, r)
        } else {
            let loaded = args.input.load()?;
            let (profile, what) = match &loaded.data {
                SurfaceData::Profile(m) => (m.profile.clone(), loaded.describe()),
                SurfaceData::Surface(s) => {
                    let j = s.ny() / 2;
                    (
                        s.row(j),
                        format!(
                            "{}; MPD of its centre row (y index {j} of {})",
                            loaded.describe(),
                            s.ny()
                        ),
                    )
                }
            };
            let r = mean_profile_depth_profile(&profile, &params)
                .with_context(|| format!("{}: MPD", loaded.name))?;
            (loaded.name, what, r)
        };
    let text = if args.json {
        serde_json::to_string(&result)? + "\n"
    } else {
        human(&name, &what, args.preset, &result)
    };
    // A closed pipe (`| head`) is not an error.
    match std::io::stdout().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// The human-readable report.
fn human(name: &str, what: &str, preset: Preset, r: &MpdResult) -> String {
    let mut out = String::new();
    macro_rules! w {
        ($($t:tt)*) => {{
            out.push_str(&format!($($t)*));
            out.push('\n');
        }};
    }
    w!("input: {name}");
    w!("  {what}");
    w!(
        "preset: {}",
        match preset {
            Preset::Iso => "iso (ISO 13473-1:2019)",
            Preset::Captif => "captif (CAPTIF captif-slp conventions)",
        }
    );
    w!("MPD  {:.4} mm", r.mpd * 1e3);
    w!("ETD  {:.4} mm  (0.2 mm + 0.8 MPD)", r.etd * 1e3);
    w!(
        "MSD standard deviation {:.4} mm (sample, n - 1); valid segments {} of {}",
        r.msd_std * 1e3,
        r.valid_segments,
        r.total_segments
    );
    w!("{:>7} {:>10} {:>9}  valid", "segment", "start mm", "MSD mm");
    for s in &r.segments {
        w!(
            "{:>7} {:>10.1} {:>9.4}  {}",
            s.index,
            s.start * 1e3,
            s.msd * 1e3,
            match &s.reason {
                None => "yes".to_string(),
                Some(why) => format!("no: {why}"),
            }
        );
    }
    w!("one-third-octave texture spectrum (dB re 1e-6 m):");
    w!("{:>15} {:>9}", "wavelength mm", "level dB");
    for b in &r.third_octave {
        w!("{:>15.2} {:>9.2}", b.wavelength * 1e3, b.level_db);
    }
    out
}
