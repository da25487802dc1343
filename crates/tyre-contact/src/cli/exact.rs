//! `tyre-contact exact`: the exact elastic contact of the tread on an areal surface
//! ([`contact_mech::exact`]: FFT boundary elements, periodic grid, Polonsky-Keer constrained
//! conjugate gradient at each mean pressure), the yardstick of the envelope model.
//!
//! The input must be a surface (X3P, SDF, grid, or the embedded default without `--input`);
//! a profile is refused. `--window LXxLY` solves on a centred window of the surface
//! (metres); without it the whole surface is solved. `E*` comes from the tyre parameters
//! (`--tyre`, default the paper's car tyre).
//!
//! `--json` prints one object in SI units: `pressures` (per mean pressure `pressure`,
//! `approach`, `mean_gap`, `contact_fraction`, `islands`, `iterations`, `residual`, and
//! `max_pressure`), `grid` (`[nx, ny]`), `dx`, `dy`, `e_star`, plus `input`, `window`
//! (`[lx, ly]`, m) and `full_contact_pressure` (Pa).

use crate::input::{InputArgs, LoadedInput};
use anyhow::Context;
use contact_mech::exact::{ExactCurve, ExactParams, ExactSolver, centred_window};
use profile_core::Surface;
use profile_core::read::SurfaceData;
use serde_json::json;

/// Default of `--pressures` (Pa).
pub const DEFAULT_PRESSURES: &str = "1e4,3e4,1e5,2e5,5e5,1e6,2e6";

/// Options of `tyre-contact exact`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data (a surface).
    #[command(flatten)]
    pub input: InputArgs,
    /// Tyre parameters, TOML or JSON: `E*` = E / (1 - nu^2) of the rubber.
    #[arg(long, value_name = "FILE")]
    pub tyre: Option<std::path::PathBuf>,
    /// Mean pressures (Pa), comma-separated, solved in this order (each starts from the
    /// previous solution).
    #[arg(long, value_name = "P,P,...", default_value = DEFAULT_PRESSURES)]
    pub pressures: String,
    /// Centred window of the surface to solve on, `LXxLY` in metres (e.g. `0.1x0.1`);
    /// default the whole surface.
    #[arg(long, value_name = "LXxLY")]
    pub window: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Parses `--pressures`.
pub fn parse_pressures(text: &str) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .with_context(|| format!("--pressures: {s:?} is not a number"))
        })
        .collect()
}

/// Parses `--window LXxLY` (metres).
pub fn parse_window(text: &str) -> anyhow::Result<(f64, f64)> {
    let bad = || anyhow::anyhow!("--window {text:?}: expected LXxLY in metres, e.g. 0.1x0.1");
    let (a, b) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let lx: f64 = a.trim().parse().map_err(|_| bad())?;
    let ly: f64 = b.trim().parse().map_err(|_| bad())?;
    Ok((lx, ly))
}

/// The surface of a loaded input, or the error for a profile.
pub fn surface_of<'a>(loaded: &'a LoadedInput, command: &str) -> anyhow::Result<&'a Surface> {
    match &loaded.data {
        SurfaceData::Surface(s) => Ok(s),
        SurfaceData::Profile(_) => anyhow::bail!(
            "{}: {command} needs an areal surface (X3P, SDF, grid), and this input is a profile",
            loaded.name
        ),
    }
}

/// The surface to solve on: the whole surface or its centred `--window`.
pub fn windowed(surface: &Surface, window: Option<&str>) -> anyhow::Result<Surface> {
    match window {
        None => Ok(surface.clone()),
        Some(w) => {
            let (lx, ly) = parse_window(w)?;
            centred_window(surface, lx, ly).context("--window")
        }
    }
}

/// The exact curve of a surface at the pressures.
pub fn exact_curve(
    surface: &Surface,
    e_star: f64,
    pressures: &[f64],
) -> anyhow::Result<ExactCurve> {
    let params = ExactParams {
        e_star,
        ..ExactParams::default()
    };
    let mut solver = ExactSolver::new(surface, params)?;
    Ok(solver.curve(pressures)?)
}

/// The `pressures` array of the JSON output.
pub fn points_json(curve: &ExactCurve) -> serde_json::Value {
    curve
        .points
        .iter()
        .map(|p| {
            json!({
                "pressure": p.pressure,
                "approach": p.approach,
                "mean_gap": p.mean_gap,
                "contact_fraction": p.contact_fraction,
                "islands": p.islands,
                "iterations": p.iterations,
                "residual": p.residual,
                "max_pressure": p.max_pressure,
            })
        })
        .collect()
}

/// The exact curve of loaded input (a surface, or its centred `window`) at the pressures,
/// and the surface solved on.
pub fn solve(
    loaded: &LoadedInput,
    window: Option<&str>,
    pressures: &[f64],
    e_star: f64,
) -> anyhow::Result<(ExactCurve, Surface)> {
    let surface = windowed(surface_of(loaded, "exact contact")?, window)?;
    let curve = exact_curve(&surface, e_star, pressures).with_context(|| loaded.name.clone())?;
    Ok((curve, surface))
}

/// The `--json` object of a curve on the surface solved on: the one the command prints.
pub fn json_of(name: &str, curve: &ExactCurve, surface: &Surface) -> serde_json::Value {
    json!({
        "input": name,
        "pressures": points_json(curve),
        "grid": [curve.nx, curve.ny],
        "dx": curve.dx,
        "dy": curve.dy,
        "e_star": curve.e_star,
        "window": [surface.nx() as f64 * surface.dx, surface.ny() as f64 * surface.dy],
        "full_contact_pressure": curve.full_contact_pressure,
    })
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let tyre = match &args.tyre {
        Some(p) => super::pressure::read_tyre(p)?,
        None => contact_mech::TyreParams::default(),
    };
    tyre.validate().context("tyre parameters")?;
    let pressures = parse_pressures(&args.pressures)?;
    let loaded = args.input.load()?;
    let (curve, surface) = solve(&loaded, args.window.as_deref(), &pressures, tyre.e_star())?;
    if args.json {
        let out = json_of(&loaded.name, &curve, &surface);
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let (lx, ly) = (
        surface.nx() as f64 * surface.dx,
        surface.ny() as f64 * surface.dy,
    );
    println!("input: {} ({})", loaded.name, loaded.describe());
    println!(
        "exact contact on {} x {} cells ({:.1} x {:.1} mm, periodic), E* = {:.4e} Pa, full-contact limit {:.4e} Pa",
        curve.nx,
        curve.ny,
        lx * 1e3,
        ly * 1e3,
        curve.e_star,
        curve.full_contact_pressure.unwrap_or(f64::NAN)
    );
    print!("{}", table(&curve));
    println!(
        "approach: rigid-body displacement of the rubber's mean plane from first contact (the highest point)"
    );
    Ok(())
}

/// The human-readable table of an exact curve.
pub fn table(curve: &ExactCurve) -> String {
    let mut out = format!(
        "{:>11} {:>13} {:>13} {:>9} {:>8} {:>6} {:>10}\n",
        "p (Pa)", "approach (mm)", "mean gap (mm)", "contact %", "islands", "iter", "residual"
    );
    for p in &curve.points {
        out += &format!(
            "{:>11.4e} {:>13.5} {:>13.5} {:>9.3} {:>8} {:>6} {:>10.2e}\n",
            p.pressure,
            p.approach * 1e3,
            p.mean_gap * 1e3,
            p.contact_fraction * 100.0,
            p.islands,
            p.iterations,
            p.residual
        );
    }
    out
}
