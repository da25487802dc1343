//! `tyre-contact report [input options] [--out DIR]`: the whole chain on the user's surface
//! (or the embedded default), the paper's figures (SVG and PNG) and `report.md` /
//! `report.html` in `DIR` (default `target/figures`).

use std::path::PathBuf;

use crate::input::InputArgs;
use crate::report::{ReportOptions, generate};
use anyhow::Context;

/// Options of `tyre-contact report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input surface or profile (default: the embedded particulate surface).
    #[command(flatten)]
    pub input: InputArgs,
    /// Output folder for the figures and the report.
    #[arg(long, value_name = "DIR", default_value = "target/figures")]
    pub out: PathBuf,
    /// Tyre parameters, TOML or JSON (fields not named keep the paper's values).
    #[arg(long, value_name = "FILE")]
    pub tyre: Option<PathBuf>,
    /// Operating pressure p_s0 (Pa).
    #[arg(long, value_name = "P", default_value_t = 2e5)]
    pub operating_pressure: f64,
    /// Wheel load (N).
    #[arg(long, value_name = "F", default_value_t = 2500.0)]
    pub load: f64,
    /// Rolling speed (m/s); default 50 km/h.
    #[arg(long, value_name = "V", default_value_t = 50.0 / 3.6)]
    pub speed: f64,
    /// Simulated time of the force pass (s). Default: one pass over the road.
    #[arg(long, value_name = "T")]
    pub duration: Option<f64>,
    /// Simulated time of the belt dynamics (s); 0 skips them.
    #[arg(long, value_name = "T", default_value_t = 0.05)]
    pub dynamics_duration: f64,
    /// Coarsest road spacing of the force pass (m); a finer road is coarsened to it by the
    /// maximum over bins (`rolling --force-dx` takes the same value).
    #[arg(long = "force-dx", value_name = "DX", default_value_t = 0.25e-3)]
    pub force_dx: f64,
    /// Road law of the rolling model: consistent (the law the force pass implies on its
    /// tracks, default: mean force = wheel load), table (computed levels, the paper's
    /// construction) or fit (eq. 15, 13).
    #[arg(long = "road-law", value_enum, default_value_t = super::RoadLawArg::Consistent)]
    pub road_law: super::RoadLawArg,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let input = args.input.load()?;
    let mut opts = ReportOptions {
        operating_pressure: args.operating_pressure,
        load: args.load,
        speed: args.speed,
        duration: args.duration,
        strip: args.input.strip,
        seed: args.input.seed,
        dynamics_duration: (args.dynamics_duration > 0.0).then_some(args.dynamics_duration),
        road_law: args.road_law.into(),
        force_dx: args.force_dx,
        ..ReportOptions::default()
    };
    if let Some(path) = &args.tyre {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let tyre = if is_json {
            crate::contact_mech::TyreParams::from_json_str(&text)
        } else {
            crate::contact_mech::TyreParams::from_toml_str(&text)
        };
        opts.tyre = tyre.with_context(|| path.display().to_string())?;
    }
    opts.tyre.strip_width = args.input.strip_width;
    opts.tracks = (opts.tyre.width / opts.tyre.strip_width + 1e-9)
        .floor()
        .max(1.0) as usize;
    let summary = generate(&input, &opts, &args.out)?;
    println!(
        "wrote {} files to {} (report: {})",
        summary.files.len(),
        summary.out_dir.display(),
        summary.out_dir.join("report.html").display()
    );
    for m in &summary.missing {
        eprintln!("not produced: {m}");
    }
    Ok(())
}
