//! `tyre-contact pressure`: stiffness and pressure against displacement (`docs/method.md`,
//! sections 3 and 4; paper sections 2, 4, 5), the operating point and the fits of eq. 13 and
//! 15, for the input profile or the strip profile of a surface (the embedded default surface
//! without `--input`).
//!
//! `--json` prints one object: `levels` (per level `n`, `displacement`, `step`,
//! `contact_diameter`, `mean_interval`, `k_indentation`, `k_tension_shear`, `k_bending`,
//! `k_total`, `pressure`, `w_indentation`, `w_tension_shear`, `w_bending`),
//! `operating_point` (`pressure`, `displacement`), `secant_stiffness` (K_s0 = p / w at the
//! operating point), `k_tread` (E/h), `fit_eq13` (`c1`, `c2`, `w_sat`, `residual`),
//! `fit_eq15` (`c1`, `c2`, `w_sat`, `p_sat`, `n`, `residual`), each with `converged: true`,
//! or `{"converged": false, "reason": ...}` when the fit fails (a warning on stderr; the
//! curve is printed all the same, exit status 0), plus `input`, `source`,
//! `dx`, `samples`, `segments` and `tyre`; SI units. A profile longer than 2 m is cut into
//! 1 m segments (as `tyre-contact envelope`): the curve is then the per-level mean of the
//! segment curves.

use std::path::Path;

use anyhow::Context;
use contact_mech::{
    ContactCurve, DEFAULT_OPERATING_PRESSURE, Eq13Fit, Eq15Fit, TyreParams, contact_curve,
    mean_curve,
};
use envelope::{EnvelopeParams, LevelSpec, SegmentSpec, decompose_segmented};
use profile_core::read::SurfaceData;
use serde_json::json;
use tyre_contact::input::InputArgs;

/// Default of `--strip-width` in the input options; a different value overrides the tyre
/// file's `strip_width`.
const DEFAULT_STRIP_WIDTH: f64 = 0.01;

/// Options of `tyre-contact pressure`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data.
    #[command(flatten)]
    pub input: InputArgs,
    /// Tyre parameters, TOML or JSON (by extension, else both are tried); fields not named
    /// keep the paper's car-tyre defaults.
    #[arg(long, value_name = "FILE")]
    pub tyre: Option<std::path::PathBuf>,
    /// Operating pressure p_s0 (Pa).
    #[arg(long, value_name = "P", default_value_t = DEFAULT_OPERATING_PRESSURE)]
    pub operating_pressure: f64,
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
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Reads tyre parameters from a TOML or JSON file.
pub fn read_tyre(path: &Path) -> anyhow::Result<TyreParams> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read tyre file {}", path.display()))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let parsed = match ext.as_deref() {
        Some("toml") => TyreParams::from_toml_str(&text),
        Some("json") => TyreParams::from_json_str(&text),
        _ => TyreParams::from_toml_str(&text).or_else(|e| match e {
            contact_mech::ContactError::Parse { .. } => TyreParams::from_json_str(&text),
            other => Err(other),
        }),
    };
    parsed.with_context(|| format!("tyre file {}", path.display()))
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut tyre = match &args.tyre {
        Some(p) => read_tyre(p)?,
        None => TyreParams::default(),
    };
    if args.input.strip_width != DEFAULT_STRIP_WIDTH {
        tyre.strip_width = args.input.strip_width;
    }
    tyre.validate().context("tyre parameters")?;
    let p_op = args.operating_pressure;
    if !(p_op.is_finite() && p_op > 0.0) {
        anyhow::bail!("invalid --operating-pressure {p_op}: must be positive and finite (Pa)");
    }
    let loaded = args.input.load()?;
    let profile = loaded.road_profile(args.input.strip, tyre.strip_width)?;
    let params = EnvelopeParams {
        levels: match args.levels {
            Some(n) => LevelSpec::Levels(n),
            None => LevelSpec::Coarsest(args.coarsest),
        },
        ..EnvelopeParams::default()
    };
    let d = decompose_segmented(&profile, &params, SegmentSpec::Auto)
        .map_err(|e| anyhow::anyhow!("{}: {e}", loaded.name))?;
    let curves = d
        .segments
        .iter()
        .map(|s| contact_curve(&s.levels, &tyre))
        .collect::<Result<Vec<_>, _>>()?;
    let curve: ContactCurve = if curves.len() == 1 {
        curves.into_iter().next().expect("one curve")
    } else {
        mean_curve(&curves)?
    };
    let op = curve
        .operating_point(p_op)
        .with_context(|| format!("{}: operating point", loaded.name))?;
    let ks0 = p_op / op.displacement;
    // The fits are auxiliary: one that fails is reported beside the complete curve.
    let f13 = auxiliary(&loaded.name, Eq13Fit::fit(&curve, None));
    let f15 = auxiliary(&loaded.name, Eq15Fit::fit(&curve, None, None));
    let source = match &loaded.data {
        SurfaceData::Profile(_) => "profile".to_string(),
        SurfaceData::Surface(_) => format!(
            "{} strip profile of width {} m",
            args.input.strip, tyre.strip_width
        ),
    };
    if args.json {
        let out = json!({
            "input": loaded.name,
            "source": source,
            "dx": profile.dx,
            "samples": profile.len(),
            "segments": d.segments.len(),
            "tyre": tyre,
            "k_tread": tyre.tread_stiffness(),
            "levels": curve.levels,
            "operating_point": op,
            "secant_stiffness": ks0,
            "fit_eq13": fit_json(&f13),
            "fit_eq15": fit_json(&f15),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!("input: {} ({}; {})", loaded.name, source, loaded.describe());
    if d.segments.len() > 1 {
        println!(
            "{} segments of {:.3} m: per-level mean of the segment curves",
            d.segments.len(),
            d.segment_length
        );
    }
    println!(
        "{:>3} {:>10} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "n", "disp (mm)", "d (mm)", "L (mm)", "K_i", "K_ts", "K_b", "K", "p (Pa)"
    );
    for l in &curve.levels {
        println!(
            "{:>3} {:>10.4} {:>8.3} {:>8.3} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.4e}",
            l.n,
            l.displacement * 1e3,
            l.contact_diameter * 1e3,
            l.mean_interval * 1e3,
            l.k_indentation,
            l.k_tension_shear,
            l.k_bending,
            l.k_total,
            l.pressure
        );
    }
    println!(
        "stiffness per area per displacement in N/m^3; tread blocks E/h = {:.3e}",
        tyre.tread_stiffness()
    );
    println!(
        "operating point: p_s0 = {:.4e} Pa, displacement {:.4} mm, K_s0 = p/w = {:.4e} N/m^3",
        op.pressure,
        op.displacement * 1e3,
        ks0
    );
    match &f13 {
        Ok(f13) => println!(
            "eq. 13 fit: C1 = {:.4e}, C2 = {:.4e} N/m^3, w_sat = {:.4} mm, residual {:.3} (RMS log10)",
            f13.c1,
            f13.c2,
            f13.w_sat * 1e3,
            f13.residual
        ),
        Err(reason) => println!("eq. 13 fit: none ({reason})"),
    }
    match &f15 {
        Ok(f15) => println!(
            "eq. 15 fit: C1 = {:.4}, C2 = {:.4}, w_sat = {:.4} mm, p_sat = {:.4e} Pa, n = {}, residual {:.3} (RMS log10)",
            f15.c1,
            f15.c2,
            f15.w_sat * 1e3,
            f15.p_sat,
            f15.n,
            f15.residual
        ),
        Err(reason) => println!("eq. 15 fit: none ({reason})"),
    }
    Ok(())
}

/// A fit, or the reason it failed (warned about on stderr once).
fn auxiliary<T>(name: &str, fit: Result<T, contact_mech::ContactError>) -> Result<T, String> {
    fit.map_err(|e| {
        eprintln!("warning: {name}: {e}; the curve is complete without it");
        e.to_string()
    })
}

/// The JSON of a fit: its fields and `"converged": true`, or `{"converged": false,
/// "reason": ...}`.
fn fit_json<T: serde::Serialize>(fit: &Result<T, String>) -> serde_json::Value {
    match fit {
        Ok(f) => {
            let mut v = serde_json::to_value(f).unwrap_or_default();
            if let Some(o) = v.as_object_mut() {
                o.insert("converged".into(), true.into());
            }
            v
        }
        Err(reason) => json!({"converged": false, "reason": reason}),
    }
}
