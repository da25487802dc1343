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
//! ([`profile_core::texture::mean_profile_depth_window`]); each window keeps the segments of
//! its middle 10 m, where the filters have forgotten the window's ends, so that the segments
//! are those of the whole profile up to rounding. The spectrum is then the power average of
//! the windows' spectra (weighted by their samples). A profile of at most 12 m is one window:
//! the in-memory result exactly.
//!
//! A window goes to the rayon pool as soon as its samples are in, while this thread takes
//! the next pieces from the reader (whose parsing shares the pool), so that both run at
//! once. At most four windows per thread are out (analysed, waiting for a thread, or done
//! and waiting for an earlier one): the memory held is bounded by those windows (14 m of
//! heights each, 1.1 MB at 0.1 mm, plus the working arrays of the ones being analysed, a few
//! times that), the samples not yet cut into windows (at most a window and a piece) and the
//! reader's blocks, whatever the survey's length. The results are folded in window order,
//! so the output is the same bit for bit whatever the number of threads or the order in
//! which they finish.

use std::collections::BTreeMap;
use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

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
/// Windows analysed or waiting for a thread at once, per rayon thread: enough that no thread
/// waits for the next window while the reader is parsing.
const IN_FLIGHT_PER_THREAD: usize = 4;

/// One streamed window: its number, first sample and heights.
struct Window {
    index: usize,
    first: usize,
    z: Vec<f64>,
    last: bool,
}

/// A window's analysis, sent back from its thread.
struct Analysed {
    index: usize,
    samples: usize,
    last: bool,
    /// `Err` when the analysis panicked.
    result: std::thread::Result<profile_core::Result<MpdResult>>,
}

/// The windowed analysis of a streamed profile (module documentation). Heights are pushed in
/// order; each window is analysed on the rayon pool as soon as its samples are in, with at
/// most `in_flight` windows handed out and not yet folded, so that the memory held is
/// `in_flight` windows of `core + 2 margin` heights (plus the pieces not yet cut into
/// windows); the results are folded in window order, so the output does not depend on
/// which thread finishes first.
struct Windowed {
    name: String,
    dx: f64,
    params: Arc<MpdParams>,
    /// Segments per window middle.
    per_core: usize,
    /// Samples of a window's middle and of each margin.
    core: usize,
    margin: usize,
    /// Heights from sample `buf_start` on.
    buf: Vec<f64>,
    buf_start: usize,
    /// Next window to hand out.
    next: usize,
    in_flight: usize,
    /// `None`: rayon's global pool.
    pool: Option<Arc<rayon::ThreadPool>>,
    tx: Sender<Analysed>,
    rx: Receiver<Analysed>,
    /// Results come back in any order: those waiting for an earlier window.
    waiting: BTreeMap<usize, Analysed>,
    /// Next window to fold.
    folded: usize,
    segments: Vec<SegmentMsd>,
    /// Per band (by centre wavelength): the summed weighted mean square and the weight.
    bands: Vec<(f64, f64, f64)>,
    spacing: Option<f64>,
}

impl Windowed {
    fn new(
        name: String,
        dx: f64,
        params: &MpdParams,
        in_flight: usize,
        pool: Option<Arc<rayon::ThreadPool>>,
    ) -> Self {
        let per_core = (WINDOW_CORE / params.segment_length).round().max(1.0) as usize;
        let core = ((per_core as f64 * params.segment_length / dx).round() as usize).max(1);
        let margin = (WINDOW_MARGIN / dx).round() as usize;
        let (tx, rx) = channel();
        Self {
            name,
            dx,
            params: Arc::new(params.clone()),
            per_core,
            core,
            margin,
            buf: Vec::new(),
            buf_start: 0,
            next: 0,
            in_flight: in_flight.max(1),
            pool,
            tx,
            rx,
            waiting: BTreeMap::new(),
            folded: 0,
            segments: Vec::new(),
            bands: Vec::new(),
            spacing: None,
        }
    }

    /// Window `j` of the heights `..end` held in `buf`.
    fn window(&self, j: usize, end: usize, last: bool) -> Window {
        let a = (j * self.core).saturating_sub(self.margin);
        let b = ((j + 1) * self.core + self.margin).min(end);
        Window {
            index: j,
            first: a,
            z: self.buf[a - self.buf_start..b - self.buf_start].to_vec(),
            last,
        }
    }

    /// The next heights of the profile: the windows they complete are handed out.
    fn push(&mut self, piece: &[f64]) -> anyhow::Result<()> {
        self.buf.extend_from_slice(piece);
        let have = self.buf_start + self.buf.len();
        let start = self.next;
        while (self.next + 1) * self.core + self.margin < have {
            let w = self.window(self.next, have, false);
            self.submit(w)?;
            self.next += 1;
        }
        if self.next > start {
            let keep_from = (self.next * self.core).saturating_sub(self.margin);
            self.buf.drain(..keep_from - self.buf_start);
            self.buf_start = keep_from;
        }
        Ok(())
    }

    /// Hands `w` to the pool, first waiting for results while `in_flight` are out.
    fn submit(&mut self, w: Window) -> anyhow::Result<()> {
        while self.next - self.folded >= self.in_flight {
            self.receive()?;
        }
        let (dx, params, tx) = (self.dx, self.params.clone(), self.tx.clone());
        let job = move || {
            let result = std::panic::catch_unwind(AssertUnwindSafe(|| {
                mean_profile_depth_window(&w.z, dx, w.first, &params)
            }));
            // The receiver is gone only when the run stopped on an error.
            let _ = tx.send(Analysed {
                index: w.index,
                samples: w.z.len(),
                last: w.last,
                result,
            });
        };
        match &self.pool {
            Some(pool) => pool.spawn(job),
            None => rayon::spawn(job),
        }
        Ok(())
    }

    /// Waits for one result and folds every result now in order.
    fn receive(&mut self) -> anyhow::Result<()> {
        let a = self
            .rx
            .recv()
            .map_err(|_| anyhow::anyhow!("{}: MPD: a window's analysis was lost", self.name))?;
        self.waiting.insert(a.index, a);
        while let Some(a) = self.waiting.remove(&self.folded) {
            self.fold(a)?;
            self.folded += 1;
        }
        Ok(())
    }

    /// Adds a window's segments of its middle and its spectrum, weighted by its samples.
    fn fold(&mut self, a: Analysed) -> anyhow::Result<()> {
        let r = match a.result {
            Ok(r) => r.with_context(|| format!("{}: MPD", self.name))?,
            Err(_) => anyhow::bail!(
                "{}: MPD: the analysis of window {} failed",
                self.name,
                a.index
            ),
        };
        let lo = a.index * self.per_core;
        let hi = (a.index + 1) * self.per_core;
        self.segments.extend(
            r.segments
                .into_iter()
                .filter(|s| s.index >= lo && (a.last || s.index < hi)),
        );
        let weight = a.samples as f64;
        for b in r.third_octave {
            let power = 10f64.powf(b.level_db / 10.0) * weight;
            match self.bands.iter_mut().find(|e| e.0 == b.wavelength) {
                Some(e) => {
                    e.1 += power;
                    e.2 += weight;
                }
                None => self.bands.push((b.wavelength, power, weight)),
            }
        }
        self.spacing.get_or_insert(r.spacing);
        Ok(())
    }

    /// The result of the profile of `total` samples: the last windows analysed, every result
    /// folded, and the segments summarised with the power average of the spectra.
    fn finish(mut self, total: usize) -> anyhow::Result<MpdResult> {
        let name = self.name.clone();
        if self.next == 0 && total <= self.core + self.margin {
            // One window: the whole profile, as in memory.
            return mean_profile_depth_window(&self.buf, self.dx, 0, &self.params)
                .with_context(|| format!("{name}: MPD"));
        }
        while self.next * self.core < total {
            let last = (self.next + 1) * self.core >= total;
            let w = self.window(self.next, total, last);
            self.submit(w)?;
            self.next += 1;
        }
        self.buf = Vec::new();
        while self.folded < self.next {
            self.receive()?;
        }
        let mut third_octave: Vec<WavelengthBand> = self
            .bands
            .iter()
            .map(|&(wavelength, power, weight)| WavelengthBand {
                wavelength,
                level_db: 10.0 * (power / weight).log10(),
            })
            .collect();
        third_octave.sort_by(|a, b| b.wavelength.total_cmp(&a.wavelength));
        summarise_segments(
            self.segments,
            third_octave,
            (0.0, (total - 1) as f64 * self.dx),
            self.spacing.unwrap_or(self.dx),
        )
        .with_context(|| format!("{name}: MPD"))
    }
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
    let in_flight = IN_FLIGHT_PER_THREAD * rayon::current_num_threads();
    let mut windowed = Windowed::new(name.clone(), dx, params, in_flight, None);
    let read = super::survey::run(stream, "texture", |piece| windowed.push(piece))?;
    let Some(report) = read.report else {
        anyhow::bail!("{name}: stopped by Ctrl-C; MPD needs the whole profile");
    };
    let total = report.samples;
    let result = windowed.finish(total)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use profile_core::Profile;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A rough road at 0.1 mm (m): a random walk, roughness of 1 mm, and in every 17th
    /// stretch of 100 mm a square wave of 6 mm at 1 mm, whose jumps make spikes, so that
    /// some segments are invalid.
    fn road(samples: usize) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut walk = 0.0f64;
        (0..samples)
            .map(|r| {
                walk = 0.999 * walk + rng.random_range(-0.05..0.05);
                let spike = if (r / 1000) % 17 == 3 {
                    6.0 * ((r / 5) % 2) as f64
                } else {
                    0.0
                };
                (walk + rng.random_range(-0.5..0.5) + spike) * 1e-3
            })
            .collect()
    }

    /// The streamed analysis of `z`, handed over in pieces of `piece` heights, with at most
    /// `in_flight` windows out, on a pool of `threads`.
    fn streamed(z: &[f64], piece: usize, in_flight: usize, threads: usize) -> MpdResult {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut w = Windowed::new(
            "road".into(),
            1e-4,
            &MpdParams::iso(),
            in_flight,
            Some(Arc::new(pool)),
        );
        for p in z.chunks(piece) {
            w.push(p).unwrap();
        }
        w.finish(z.len()).unwrap()
    }

    /// Windows analysed in parallel and folded as they come give, bit for bit, the result of
    /// one window at a time on one thread, whatever the pieces; and the segments are those
    /// of the whole profile analysed in memory (to rounding; the module documentation).
    #[test]
    fn windows_in_parallel_are_the_windows_one_at_a_time() {
        // 43.7 m: four full windows and a short last one.
        let z = road(437_000);
        let one = streamed(&z, 1 << 18, 1, 1);
        assert_eq!(one.total_segments, 437);
        assert!(
            one.valid_segments > 350 && one.valid_segments < 430,
            "{} valid",
            one.valid_segments
        );
        let text = serde_json::to_string(&one).unwrap();
        for (piece, in_flight, threads) in [(1 << 18, 8, 2), (12_345, 3, 2), (2_000_000, 16, 2)] {
            let r = streamed(&z, piece, in_flight, threads);
            assert_eq!(r, one, "pieces {piece}, {in_flight} in flight");
            assert_eq!(serde_json::to_string(&r).unwrap(), text);
        }
        let mem =
            mean_profile_depth_profile(&Profile::new(1e-4, z).unwrap(), &MpdParams::iso()).unwrap();
        assert_eq!(mem.segments.len(), one.segments.len());
        for (a, b) in mem.segments.iter().zip(&one.segments) {
            assert_eq!((a.index, a.valid), (b.index, b.valid));
            assert!(
                (a.msd - b.msd).abs() < 1e-15,
                "{}: {} vs {}",
                a.index,
                a.msd,
                b.msd
            );
        }
        assert!((mem.mpd - one.mpd).abs() < 1e-15);
    }
}
