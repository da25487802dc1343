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

use envelope::{EnvelopeParams, LevelSpec, SegmentSpec, decompose_segmented};
use profile_core::read::SurfaceData;
use serde_json::json;
use tyre_contact::input::InputArgs;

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
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let loaded = args.input.load()?;
    let profile = loaded.road_profile(args.input.strip, args.input.strip_width)?;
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
    if args.json {
        let mut out = json!({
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
            "segment_length": d.segment_length,
            "levels": d.mean,
        });
        if d.segments.len() > 1 {
            out["segments"] = json!({
                "count": d.segments.len(),
                "segment_length": d.segment_length,
                "mean": d.mean,
                "spread": d.spread,
                "per_segment": d.segments.iter().map(|s| json!({"samples": s.samples, "levels": s.levels})).collect::<Vec<_>>(),
            });
        }
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!("input: {} ({}; {})", loaded.name, source, loaded.describe());
    if d.segments.len() > 1 {
        println!(
            "{} segments of {:.3} m: per-level mean across segments (+- standard deviation of the displacement)",
            d.segments.len(),
            d.segment_length
        );
    }
    println!(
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
    for (l, s) in d.mean.iter().zip(&d.spread) {
        let disp = if d.segments.len() > 1 {
            format!("{:.3}+-{:.3}", l.displacement * 1e3, s.displacement * 1e3)
        } else {
            format!("{:.3}", l.displacement * 1e3)
        };
        println!(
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
    Ok(())
}
