//! `tyre-contact envelope`: the peak-envelope decomposition (`docs/method.md`, section 2) of
//! the input profile, or of the centre strip profile of a surface; one row a level.
//!
//! `--json` prints one object: `dx`, `samples`, `levels` (per level `n`, `q`,
//! `search_length`, `peaks`, `mean_envelope`, `step`, `displacement`, `contacts`,
//! `contact_diameter`, `mean_interval`, SI units; the mean across segments when there are
//! several), and `segments` (count, length, per-level spread and per-segment levels) when the
//! profile was cut into more than one segment; plus `input`, `source`, `dropout_fraction`,
//! `longest_gap`, `trimmed`, `z_min`, `z_max` (heights of the analysed profile before
//! detrending, m).
//!
//! `--jsonl` prints one JSON object a line: one a segment as soon as it is done
//! (`segment`, `start` (m), `samples`, `levels`), then the summary, the `--json` object
//! without `segments.per_segment` and with `completed` (false when Ctrl-C stopped the run).
//!
//! Long surveys are streamed (`--stream`, and by default for text profiles larger than
//! 64 MiB): the profile is read piece by piece ([`profile_core::read::stream`]) and cut into
//! segments as it arrives ([`envelope::SegmentStream`]), the segments decomposed in parallel
//! and written in order, so that memory stays bounded; the results are those of the
//! in-memory run.

use std::io::Write;

use crate::input::{InputArgs, LoadedInput};
use envelope::{
    Decomposition, EnvelopeParams, Level, LevelSpec, LevelSpread, SegmentSpec, SegmentStream,
    decompose_segmented, summarise,
};
use profile_core::read::SurfaceData;
use rayon::prelude::*;
use serde_json::{Value, json};

/// Options of `tyre-contact envelope`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data.
    #[command(flatten)]
    pub input: InputArgs,
    /// Coarsest search length (m): the number of levels is the smallest N with 2^N dx >= it.
    #[arg(
        long,
        value_name = "LEN",
        default_value_t = 0.2,
        conflicts_with = "levels"
    )]
    pub coarsest: f64,
    /// Finest level index N directly (q_0 = 2^N samples, N + 1 levels).
    #[arg(long, value_name = "N")]
    pub levels: Option<usize>,
    /// Segment length (m); default: the whole profile up to 2 m, else 1 m segments.
    #[arg(long, value_name = "LEN")]
    pub segment: Option<f64>,
    /// Print one JSON object instead of the table.
    #[arg(long, conflicts_with = "jsonl")]
    pub json: bool,
    /// Print one JSON object a line: each segment as it is done, then the summary.
    #[arg(long)]
    pub jsonl: bool,
    /// Read the input piece by piece in bounded memory (text profiles); the default for
    /// text profiles larger than 64 MiB.
    #[arg(long)]
    pub stream: bool,
}

/// What the output needs of a run, in memory or streamed.
struct Summary {
    header: Value,
    segment_length: f64,
    per_segment: Vec<(usize, Vec<Level>)>,
    mean: Vec<Level>,
    spread: Vec<LevelSpread>,
    completed: bool,
}

/// One `--jsonl` line of a segment.
fn segment_line(index: usize, start: usize, dx: f64, d: &Decomposition) -> Value {
    json!({
        "segment": index,
        "start": start as f64 * dx,
        "samples": d.samples,
        "levels": d.levels,
    })
}

/// Writes text to stdout; a closed pipe (`| head`) stops quietly.
fn emit(out: &mut impl Write, text: &str) -> anyhow::Result<bool> {
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(false),
        Err(e) => Err(e.into()),
    }
}

fn params_of(args: &Args) -> (EnvelopeParams, SegmentSpec) {
    let params = EnvelopeParams {
        levels: match args.levels {
            Some(n) => LevelSpec::Levels(n),
            None => LevelSpec::Coarsest(args.coarsest),
        },
        ..EnvelopeParams::default()
    };
    let spec = match args.segment {
        Some(l) => SegmentSpec::Length(l),
        None => SegmentSpec::Auto,
    };
    (params, spec)
}

/// The streamed run (module documentation).
fn run_stream(
    args: &Args,
    stream: profile_core::read::stream::ProfileStream,
) -> anyhow::Result<()> {
    let name = super::survey::name(&args.input);
    let (params, spec) = params_of(args);
    let dx = stream.dx();
    let mut cutter =
        SegmentStream::new(dx, &params, spec).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    let mut per_segment: Vec<(usize, Vec<Level>)> = Vec::new();
    let mut out = std::io::stdout().lock();
    let mut open = true;
    let handle = |segs: Vec<envelope::StreamSegment>,
                  per_segment: &mut Vec<(usize, Vec<Level>)>,
                  out: &mut std::io::StdoutLock<'_>,
                  open: &mut bool|
     -> anyhow::Result<()> {
        // each segment's heights moved into its decomposition, not copied
        let done: Vec<(usize, usize, Decomposition)> = segs
            .into_par_iter()
            .map(|s| {
                let (index, start) = (s.index, s.start);
                s.into_decomposition().map(|d| (index, start, d))
            })
            .collect::<Result<_, _>>()
            .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        let mut text = String::new();
        for (index, start, d) in done {
            if args.jsonl {
                text += &segment_line(index, start, dx, &d).to_string();
                text.push('\n');
            }
            per_segment.push((d.samples, d.levels));
        }
        if *open && !text.is_empty() {
            *open = emit(out, &text)?;
        }
        Ok(())
    };
    let read = super::survey::run(stream, "envelope", |piece| {
        cutter.push(piece);
        let ready = cutter.take_ready();
        handle(ready, &mut per_segment, &mut out, &mut open)
    })?;
    let completed = read.report.is_some();
    let segment_length = if completed {
        let (last, length) = cutter
            .finish()
            .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        handle(last, &mut per_segment, &mut out, &mut open)?;
        length
    } else {
        eprintln!(
            "envelope: stopped by Ctrl-C after {} segments ({} samples read)",
            per_segment.len(),
            read.samples
        );
        cutter.segment_length().unwrap_or(read.samples as f64 * dx)
    };
    if per_segment.is_empty() {
        anyhow::bail!("{name}: stopped before the first segment was done");
    }
    let samples = if completed {
        read.samples
    } else {
        per_segment.iter().map(|(n, _)| n).sum()
    };
    let levels: Vec<&[Level]> = per_segment.iter().map(|(_, l)| l.as_slice()).collect();
    let (mean, spread) = summarise(&levels);
    let report = read.report;
    let summary = Summary {
        header: json!({
            "input": name,
            "source": "profile",
            "dx": dx,
            "samples": samples,
            "length": samples as f64 * dx,
            "dropout_fraction": report.map_or(0.0, |r| r.dropout_fraction),
            "longest_gap": report.map_or(0.0, |r| r.longest_gap),
            "trimmed": Value::Null,
            "z_min": read.z_min,
            "z_max": read.z_max,
        }),
        segment_length,
        per_segment,
        mean,
        spread,
        completed,
    };
    let describe = format!(
        "streamed profile of {samples} samples at dx = {:.4} mm ({:.1} mm long), dropouts {:.2} % filled (longest gap {:.3} mm)",
        dx * 1e3,
        samples as f64 * dx * 1e3,
        summary.header["dropout_fraction"].as_f64().unwrap_or(0.0) * 100.0,
        summary.header["longest_gap"].as_f64().unwrap_or(0.0) * 1e3
    );
    if open {
        emit(
            &mut out,
            &render(args, &summary, &name, "profile", &describe)?,
        )?;
    }
    Ok(())
}

/// The `--json` object of a run (`jsonl`: the `--jsonl` summary line, without
/// `segments.per_segment` and with `completed`).
fn summary_json(s: &Summary, jsonl: bool) -> Value {
    let mut out = s.header.clone();
    out["segment_length"] = json!(s.segment_length);
    out["levels"] = json!(s.mean);
    if s.per_segment.len() > 1 {
        out["segments"] = json!({
            "count": s.per_segment.len(),
            "segment_length": s.segment_length,
            "mean": s.mean,
            "spread": s.spread,
        });
        if !jsonl {
            out["segments"]["per_segment"] = s
                .per_segment
                .iter()
                .map(|(n, l)| json!({"samples": n, "levels": l}))
                .collect::<Vec<_>>()
                .into();
        }
    }
    if jsonl {
        out["completed"] = json!(s.completed);
    }
    out
}

/// The output after the run: `--json`, the `--jsonl` summary line, or the table.
fn render(
    args: &Args,
    s: &Summary,
    name: &str,
    source: &str,
    describe: &str,
) -> anyhow::Result<String> {
    if args.jsonl {
        return Ok(serde_json::to_string(&summary_json(s, true))? + "\n");
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&summary_json(s, false))? + "\n");
    }
    use std::fmt::Write as _;
    let mut t = String::new();
    let _ = writeln!(t, "input: {name} ({source}; {describe})");
    if s.per_segment.len() > 1 {
        let _ = writeln!(
            t,
            "{} segments of {:.3} m: per-level mean across segments (+- standard deviation of the displacement)",
            s.per_segment.len(),
            s.segment_length
        );
    }
    let _ = writeln!(
        t,
        "{:>3} {:>8} {:>10} {:>7} {:>10} {:>9} {:>10} {:>8} {:>9} {:>9}",
        "n",
        "q",
        "Ls (mm)",
        "peaks",
        "wbar (mm)",
        "W (mm)",
        "disp (mm)",
        "contacts",
        "d (mm)",
        "L (mm)"
    );
    for (l, sp) in s.mean.iter().zip(&s.spread) {
        let disp = if s.per_segment.len() > 1 {
            format!("{:.3}+-{:.3}", l.displacement * 1e3, sp.displacement * 1e3)
        } else {
            format!("{:.3}", l.displacement * 1e3)
        };
        let _ = writeln!(
            t,
            "{:>3} {:>8} {:>10.3} {:>7} {:>10.3} {:>9.3} {:>10} {:>8} {:>9.3} {:>9.3}",
            l.n,
            l.q,
            l.search_length * 1e3,
            l.peaks,
            l.mean_envelope * 1e3,
            l.step * 1e3,
            disp,
            l.contacts,
            l.contact_diameter * 1e3,
            l.mean_interval * 1e3
        );
    }
    if !s.completed {
        let _ = writeln!(t, "(stopped by Ctrl-C: the segments done so far)");
    }
    Ok(t)
}

/// An in-memory run on loaded input: the decomposition and what the output needs of it.
pub struct InMemory {
    /// The profile analysed (the input profile, or the strip profile of a surface).
    pub profile: profile_core::Profile,
    /// The segmented decomposition.
    pub decomposition: envelope::SegmentedDecomposition,
    /// What was analysed: `profile`, or the strip of a surface.
    pub source: String,
    summary: Summary,
}

impl InMemory {
    /// The `--json` object: the one the command prints.
    pub fn json(&self) -> Value {
        summary_json(&self.summary, false)
    }
}

/// The in-memory decomposition of loaded input with the options of `args` (its `input`
/// strip and strip width; `input.input` is not read). `keep_envelopes` keeps the envelopes
/// of every level in the segments (not printed by the command).
pub fn in_memory(
    args: &Args,
    loaded: &LoadedInput,
    keep_envelopes: bool,
) -> anyhow::Result<InMemory> {
    let profile = loaded.road_profile(args.input.strip, args.input.strip_width)?;
    let (mut params, spec) = params_of(args);
    params.keep_envelopes = keep_envelopes;
    let d = decompose_segmented(&profile, &params, spec)
        .map_err(|e| anyhow::anyhow!("{}: {e}", loaded.name))?;
    let (zmin, zmax) = profile
        .z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (dropout_fraction, longest_gap, trimmed, source) = match &loaded.data {
        SurfaceData::Profile(m) => (
            m.dropout_fraction,
            m.longest_gap,
            m.trimmed,
            "profile".to_string(),
        ),
        SurfaceData::Surface(_) => (
            0.0,
            0.0,
            None,
            format!(
                "{} strip profile of width {} m",
                args.input.strip, args.input.strip_width
            ),
        ),
    };
    let summary = Summary {
        header: json!({
            "input": loaded.name,
            "source": source,
            "dx": profile.dx,
            "samples": profile.len(),
            "length": profile.length(),
            "dropout_fraction": dropout_fraction,
            "longest_gap": longest_gap,
            "trimmed": trimmed,
            "z_min": zmin,
            "z_max": zmax,
        }),
        segment_length: d.segment_length,
        per_segment: d
            .segments
            .iter()
            .map(|s| (s.samples, s.levels.clone()))
            .collect(),
        mean: d.mean.clone(),
        spread: d.spread.clone(),
        completed: true,
    };
    Ok(InMemory {
        profile,
        decomposition: d,
        source,
        summary,
    })
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(stream) = super::survey::open(&args.input, args.stream)? {
        return run_stream(&args, stream);
    }
    let loaded = args.input.load()?;
    let run = in_memory(&args, &loaded, false)?;
    let mut out = std::io::stdout().lock();
    if args.jsonl {
        let mut text = String::new();
        let mut start = 0;
        for (k, s) in run.decomposition.segments.iter().enumerate() {
            text += &segment_line(k, start, run.profile.dx, s).to_string();
            text.push('\n');
            start += s.samples;
        }
        if !emit(&mut out, &text)? {
            return Ok(());
        }
    }
    emit(
        &mut out,
        &render(
            &args,
            &run.summary,
            &loaded.name,
            &run.source,
            &loaded.describe(),
        )?,
    )?;
    Ok(())
}
