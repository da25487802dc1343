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
//!
//! Long surveys are streamed (`--stream`, and by default for text profiles larger than
//! 64 MiB; not with reference plates, which need the whole profile): the profile is read
//! piece by piece and analysed in windows of 10 m with 2 m on either side
//! ([`profile_core::texture::mean_profile_depth_window`]), in parallel; each window keeps
//! the segments of its middle 10 m, where the filters have forgotten the window's ends, so
//! that the segments are those of the whole profile up to rounding. The spectrum is then the
//! power average of the windows' spectra (weighted by their samples). A profile of at most
//! 12 m is one window: the in-memory result exactly.

use std::io::Write;

use crate::input::{InputArgs, LoadedInput};
use anyhow::Context;
use profile_core::read::captif::read_captif_raw;
use profile_core::read::stream::ProfileStream;
use profile_core::read::{Format, SurfaceData, detect_format};
use profile_core::spectrum::WavelengthBand;
use profile_core::texture::{
    MpdParams, MpdResult, PlateParams, SegmentMsd, SlopeSuppression, mean_profile_depth,
    mean_profile_depth_profile, mean_profile_depth_window, summarise_segments,
};
use rayon::prelude::*;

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
    /// Read the input piece by piece in bounded memory (text profiles); the default for
    /// text profiles larger than 64 MiB.
    #[arg(long)]
    pub stream: bool,
}

/// Middle of a streamed window, whose segments it keeps (m).
const WINDOW_CORE: f64 = 10.0;
/// Length on either side of the middle (m): the high-pass filter's start-up (cut-off
/// 174.2 mm, decay rate `2 pi 0.707 / 174.2 mm`) falls below 1e-22 over it.
const WINDOW_MARGIN: f64 = 2.0;

/// One streamed window: its number, first sample and heights.
struct Window {
    index: usize,
    first: usize,
    z: Vec<f64>,
    last: bool,
}

/// The streamed run (module documentation).
fn run_stream(args: &Args, params: &MpdParams, stream: ProfileStream) -> anyhow::Result<()> {
    let name = super::survey::name(&args.input);
    if params.plates.is_some() {
        anyhow::bail!(
            "{name}: reference-plate detection needs the whole profile, which --stream does not hold (use --preset iso)"
        );
    }
    let dx = stream.dx();
    let per_core = (WINDOW_CORE / params.segment_length).round().max(1.0) as usize;
    let core = ((per_core as f64 * params.segment_length / dx).round() as usize).max(1);
    let margin = (WINDOW_MARGIN / dx).round() as usize;
    let mut buf: Vec<f64> = Vec::new();
    let mut buf_start = 0usize;
    let mut next = 0usize;
    let mut segments: Vec<SegmentMsd> = Vec::new();
    // Per band (by centre wavelength): the summed weighted mean square and the weight.
    let mut bands: Vec<(f64, f64, f64)> = Vec::new();
    let mut spacing = None;
    let analyse = |windows: Vec<Window>,
                   segments: &mut Vec<SegmentMsd>,
                   bands: &mut Vec<(f64, f64, f64)>,
                   spacing: &mut Option<f64>|
     -> anyhow::Result<()> {
        let results: Vec<MpdResult> = windows
            .par_iter()
            .map(|w| mean_profile_depth_window(&w.z, dx, w.first, params))
            .collect::<Result<_, _>>()
            .with_context(|| format!("{name}: MPD"))?;
        for (w, r) in windows.iter().zip(results) {
            let lo = w.index * per_core;
            let hi = (w.index + 1) * per_core;
            segments.extend(
                r.segments
                    .into_iter()
                    .filter(|s| s.index >= lo && (w.last || s.index < hi)),
            );
            let weight = w.z.len() as f64;
            for b in r.third_octave {
                let power = 10f64.powf(b.level_db / 10.0) * weight;
                match bands.iter_mut().find(|e| e.0 == b.wavelength) {
                    Some(e) => {
                        e.1 += power;
                        e.2 += weight;
                    }
                    None => bands.push((b.wavelength, power, weight)),
                }
            }
            spacing.get_or_insert(r.spacing);
        }
        Ok(())
    };
    let window = |buf: &[f64], buf_start: usize, j: usize, end: usize, last: bool| {
        let a = (j * core).saturating_sub(margin);
        let b = ((j + 1) * core + margin).min(end);
        Window {
            index: j,
            first: a,
            z: buf[a - buf_start..b - buf_start].to_vec(),
            last,
        }
    };
    let read = super::survey::run(stream, "texture", |piece| {
        buf.extend_from_slice(piece);
        let have = buf_start + buf.len();
        let mut ready = Vec::new();
        while (next + 1) * core + margin < have {
            ready.push(window(&buf, buf_start, next, have, false));
            next += 1;
        }
        if !ready.is_empty() {
            analyse(ready, &mut segments, &mut bands, &mut spacing)?;
            let keep_from = (next * core).saturating_sub(margin);
            buf.drain(..keep_from - buf_start);
            buf_start = keep_from;
        }
        Ok(())
    })?;
    let Some(report) = read.report else {
        anyhow::bail!("{name}: stopped by Ctrl-C; MPD needs the whole profile");
    };
    let total = report.samples;
    let result = if next == 0 && total <= core + margin {
        // One window: the whole profile, as in memory.
        mean_profile_depth_window(&buf, dx, 0, params).with_context(|| format!("{name}: MPD"))?
    } else {
        let mut rest = Vec::new();
        let mut j = next;
        while j * core < total {
            let last = (j + 1) * core >= total;
            rest.push(window(&buf, buf_start, j, total, last));
            j += 1;
        }
        analyse(rest, &mut segments, &mut bands, &mut spacing)?;
        let mut third_octave: Vec<WavelengthBand> = bands
            .iter()
            .map(|&(wavelength, power, weight)| WavelengthBand {
                wavelength,
                level_db: 10.0 * (power / weight).log10(),
            })
            .collect();
        third_octave.sort_by(|a, b| b.wavelength.total_cmp(&a.wavelength));
        summarise_segments(
            segments,
            third_octave,
            (0.0, (total - 1) as f64 * dx),
            spacing.unwrap_or(dx),
        )
        .with_context(|| format!("{name}: MPD"))?
    };
    let what = format!(
        "streamed profile of {total} samples at dx = {:.4} mm ({:.1} mm long), dropouts {:.2} % filled, in windows of {WINDOW_CORE} m",
        dx * 1e3,
        total as f64 * dx * 1e3,
        report.dropout_fraction * 100.0
    );
    write_out(args, &name, &what, &result)
}

fn write_out(args: &Args, name: &str, what: &str, result: &MpdResult) -> anyhow::Result<()> {
    let text = if args.json {
        serde_json::to_string(result)? + "\n"
    } else {
        human(name, what, args.preset, result)
    };
    // A closed pipe (`| head`) is not an error.
    match std::io::stdout().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// The MPD parameters of the preset with the overrides of `args`.
pub fn params_of(args: &Args) -> MpdParams {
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
    params
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let params = params_of(&args);
    if let Some(stream) = super::survey::open(&args.input, args.stream)? {
        return run_stream(&args, &params, stream);
    }
    let (name, what, result) = in_memory(&args, params, None)?;
    write_out(&args, &name, &what, &result)
}

/// The `--json` object of a result: the one the command prints.
pub fn json(result: &MpdResult) -> serde_json::Value {
    serde_json::to_value(result).unwrap_or_default()
}

/// The in-memory analysis (module documentation): the input's name, what was analysed,
/// and the result. A CAPTIF file named by `args.input` is read raw; other input is
/// `loaded` when given (data already read from `args.input`, or made in memory), else
/// loaded from `args.input`.
pub fn in_memory(
    args: &Args,
    mut params: MpdParams,
    loaded: Option<&LoadedInput>,
) -> anyhow::Result<(String, String, MpdResult)> {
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
            let owned;
            let loaded = match loaded {
                Some(l) => l,
                None => {
                    owned = args.input.load()?;
                    &owned
                }
            };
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
            (loaded.name.clone(), what, r)
        };
    Ok((name, what, result))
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
