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
//! `dx`, `samples`, `segments` and `tyre`; SI units. `operating_point` and
//! `secant_stiffness` are those of the level table (eq. 14), as before. `model` names the
//! pressure law of `--model` (default `bearing`, `docs/method.md` section 12), `curve` is its
//! pressure-displacement points `[{"pressure", "displacement"}, ...]` (the fine depth grid of
//! the bearing law, or the monotone levels of the paper's), and `law` its `operating_point`,
//! `secant_stiffness` and `tangent_stiffness` at `--operating-pressure` (with the bearing
//! law also `first_contact_offset`, `tail_depth`, `max_pressure`, `full_contact`: the approach where the law ends in full contact, or null). On a surface the bearing
//! law reads full strips tiling it (every row), first contact at its highest point. A profile longer than 2 m is cut into
//! 1 m segments (as `tyre-contact envelope`): the curve is then the per-level mean of the
//! segment curves.

use std::path::Path;

use crate::input::InputArgs;
use anyhow::Context;
use contact_mech::exact::{ExactCurve, VariantComparison, compare, model_curve};
use contact_mech::{
    BearingCurve, BearingParams, ContactCurve, DEFAULT_OPERATING_PRESSURE, Eq13Fit, Eq15Fit,
    PressureLaw, PressureModel, Reference, TyreParams, bearing_curve, compare_law, contact_curve,
    mean_curve, surface_bearing_curve,
};
use envelope::{EnvelopeParams, LevelSpec, SegmentSpec, decompose_segmented};
use profile_core::read::SurfaceData;
use profile_core::strip::StripVariant;
use serde_json::json;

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
    /// Pressure-displacement law of `curve` and `law`: `bearing` (the default: the bearing
    /// geometry at every depth, `docs/method.md` section 12) or `paper` (eq. 9-14 over the
    /// envelope levels). The level table and the fits are printed for both.
    #[arg(long, value_name = "bearing|paper", default_value = "bearing")]
    pub model: PressureModel,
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
    /// Also solve the exact contact on the surface (`tyre-contact exact`) and compare the
    /// model's displacement of each strip variant (single, triple, full) with the exact
    /// approach: RMS relative difference over the pressures. Needs a surface input.
    #[arg(long)]
    pub compare_exact: bool,
    /// Mean pressures of the comparison (Pa), comma-separated.
    #[arg(long, value_name = "P,P,...", default_value = super::exact::DEFAULT_PRESSURES, requires = "compare_exact")]
    pub pressures: String,
    /// Centred window `LXxLY` (m) of the surface for the comparison (exact and model);
    /// default the whole surface.
    #[arg(long, value_name = "LXxLY", requires = "compare_exact")]
    pub window: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The exact curve of the (windowed) surface and the model of each strip variant against it.
pub fn compare_exact(
    loaded: &crate::input::LoadedInput,
    window: Option<&str>,
    pressures: &str,
    env: &EnvelopeParams,
    tyre: &TyreParams,
) -> anyhow::Result<(ExactCurve, Vec<VariantComparison>, Vec<BearingComparison>)> {
    use super::exact::{exact_curve, parse_pressures, surface_of, windowed};
    let pressures = parse_pressures(pressures)?;
    let surface = windowed(surface_of(loaded, "--compare-exact")?, window)?;
    let exact = exact_curve(&surface, tyre.e_star(), &pressures)
        .with_context(|| format!("{}: exact contact", loaded.name))?;
    let variants = [
        StripVariant::Single,
        StripVariant::Triple,
        StripVariant::Full,
    ];
    // the paper's law over the pressures its levels reach (its last level can stop short)
    let cmp = variants
        .iter()
        .map(|&variant| {
            let curve = model_curve(&surface, variant, env, tyre)?;
            let mut within = exact.clone();
            within.points.retain(|e| e.pressure <= curve.max_pressure());
            let comparison = compare(&curve, &within)?;
            Ok(VariantComparison {
                variant,
                curve,
                comparison,
            })
        })
        .collect::<Result<Vec<_>, contact_mech::ContactError>>()
        .with_context(|| format!("{}: model against exact", loaded.name))?;
    let bearing = variants
        .iter()
        .map(|&variant| {
            let law = surface_bearing_curve(&surface, variant, tyre, &BearingParams::default())?;
            let comparison = compare_law(&law, &exact)?;
            Ok(BearingComparison {
                variant,
                one_profile: false,
                comparison,
            })
        })
        .collect::<Result<Vec<_>, contact_mech::ContactError>>()
        .with_context(|| format!("{}: bearing law against exact", loaded.name))?;
    // what one profile of the window gives alone: the centre full strip and the centre row,
    // first contact at the clearance above their highest sample (where the law reaches
    // every pressure)
    let centre = (surface.ny() as f64 - 1.0) * surface.dy / 2.0;
    let one_profile = [StripVariant::Full, StripVariant::Single]
        .into_iter()
        .filter_map(|variant| {
            let law = contact_mech::strip_bearing_curve(
                &surface,
                centre,
                variant,
                tyre,
                &BearingParams::default(),
            )
            .ok()?;
            let comparison = compare_law(&law, &exact).ok()?;
            Some(BearingComparison {
                variant,
                one_profile: true,
                comparison,
            })
        });
    let bearing = bearing.into_iter().chain(one_profile).collect();
    Ok((exact, cmp, bearing))
}

/// The default (bearing) law of strips of one variant tiling the window, or of the centre
/// strip of that variant alone, against the exact curve.
pub struct BearingComparison {
    /// The strip variant the law reads.
    pub variant: StripVariant,
    /// The centre strip alone (first contact at the clearance above its highest sample), not
    /// the strips tiling the window.
    pub one_profile: bool,
    /// The law's displacement beside the exact approach.
    pub comparison: contact_mech::exact::Comparison,
}

/// The `compare_exact` JSON object.
fn compare_json(
    exact: &ExactCurve,
    cmp: &[VariantComparison],
    bearing: &[BearingComparison],
) -> serde_json::Value {
    json!({
        "grid": [exact.nx, exact.ny],
        "dx": exact.dx,
        "dy": exact.dy,
        "e_star": exact.e_star,
        "window": [exact.nx as f64 * exact.dx, exact.ny as f64 * exact.dy],
        "full_contact_pressure": exact.full_contact_pressure,
        "pressures": super::exact::points_json(exact),
        "variants": cmp.iter().map(|v| json!({
            "variant": v.variant,
            "rms_relative_difference": v.comparison.rms_relative_difference,
            "points": v.comparison.points,
        })).collect::<Vec<_>>(),
        "bearing": bearing.iter().filter(|v| !v.one_profile).map(|v| json!({
            "variant": v.variant,
            "rms_relative_difference": v.comparison.rms_relative_difference,
            "points": v.comparison.points,
        })).collect::<Vec<_>>(),
        "one_profile": bearing.iter().filter(|v| v.one_profile).map(|v| json!({
            "variant": v.variant,
            "rms_relative_difference": v.comparison.rms_relative_difference,
            "points": v.comparison.points,
        })).collect::<Vec<_>>(),
    })
}

/// The comparison as text.
fn compare_text(
    exact: &ExactCurve,
    cmp: &[VariantComparison],
    bearing: &[BearingComparison],
) -> String {
    let mut out = format!(
        "exact contact on {} x {} cells ({:.1} x {:.1} mm), E* = {:.4e} Pa:\n",
        exact.nx,
        exact.ny,
        exact.nx as f64 * exact.dx * 1e3,
        exact.ny as f64 * exact.dy * 1e3,
        exact.e_star
    );
    out += &super::exact::table(exact);
    out += "displacement (mm): the paper's law on one centred strip of each variant, the\n";
    out += "default bearing law on strips of each variant tiling the window, and on the centre\n";
    out += "full strip and the centre row alone (one profile: first contact at the clearance)\n";
    out += &format!("{:>11} {:>10}", "p (Pa)", "exact");
    let columns = cmp
        .iter()
        .map(|v| (format!("paper {}", v.variant), &v.comparison))
        .chain(bearing.iter().map(|v| match (v.one_profile, v.variant) {
            (false, variant) => (format!("bearing {variant}"), &v.comparison),
            (true, StripVariant::Single) => ("one line".to_string(), &v.comparison),
            (true, variant) => (format!("one {variant} strip"), &v.comparison),
        }))
        .collect::<Vec<_>>();
    for (name, _) in &columns {
        out += &format!(" {name:>15}");
    }
    out += "\n";
    for e in &exact.points {
        out += &format!("{:>11.4e} {:>10.5}", e.pressure, e.approach * 1e3);
        for (_, c) in &columns {
            // a law whose last level stops short of this pressure has no point here
            match c.points.iter().find(|q| q.pressure == e.pressure) {
                Some(q) => out += &format!(" {:>15.5}", q.model_displacement * 1e3),
                None => out += &format!(" {:>15}", "-"),
            }
        }
        out += "\n";
    }
    out += &format!("{:>22}", "RMS relative diff.");
    for (_, c) in &columns {
        out += &format!(" {:>14.1}%", c.rms_relative_difference * 100.0);
    }
    out += "\n";
    out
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

/// The tyre of a run: the file of `--tyre` (or the defaults), its strip width replaced by a
/// `--strip-width` other than the default; validated.
pub fn tyre_of(args: &Args) -> anyhow::Result<TyreParams> {
    let tyre = match &args.tyre {
        Some(p) => read_tyre(p)?,
        None => TyreParams::default(),
    };
    with_strip_width(args, tyre)
}

/// `tyre` with the strip width of `--strip-width` when that is not the default; validated.
pub fn with_strip_width(args: &Args, mut tyre: TyreParams) -> anyhow::Result<TyreParams> {
    if args.input.strip_width != DEFAULT_STRIP_WIDTH {
        tyre.strip_width = args.input.strip_width;
    }
    tyre.validate().context("tyre parameters")?;
    Ok(tyre)
}

/// A computed run: what the table and the `--json` object are made of.
pub struct Computed {
    /// The input's name.
    pub name: String,
    /// What was analysed: `profile`, or the strip of a surface.
    pub source: String,
    /// The profile analysed.
    pub profile: profile_core::Profile,
    /// The segmented decomposition of the profile.
    pub decomposition: envelope::SegmentedDecomposition,
    /// The tyre.
    pub tyre: TyreParams,
    /// The paper's level curve (the per-level mean of the segment curves).
    pub curve: ContactCurve,
    /// Its operating point at the operating pressure.
    pub operating_point: contact_mech::OperatingPoint,
    /// Operating pressure over the operating displacement.
    pub secant_stiffness: f64,
    /// The bearing law of the input.
    pub bearing: BearingCurve,
    /// The law of `--model`: `{"curve": [...], "summary": {...}}`.
    pub law: serde_json::Value,
    /// The numbers of its summary.
    pub law_numbers: LawNumbers,
    /// The pressure law named in the output.
    pub model: PressureModel,
    /// The eq. 13 fit, or why it failed.
    pub fit_eq13: Result<Eq13Fit, String>,
    /// The eq. 15 fit, or why it failed.
    pub fit_eq15: Result<Eq15Fit, String>,
    /// The comparison with the exact solution (`--compare-exact`).
    pub exact: Option<(ExactCurve, Vec<VariantComparison>, Vec<BearingComparison>)>,
}

impl Computed {
    /// The `--json` object: the one the command prints.
    pub fn json(&self) -> serde_json::Value {
        let mut out = json!({
            "input": self.name,
            "source": self.source,
            "dx": self.profile.dx,
            "samples": self.profile.len(),
            "segments": self.decomposition.segments.len(),
            "tyre": self.tyre,
            "k_tread": self.tyre.tread_stiffness(),
            "levels": self.curve.levels,
            "operating_point": self.operating_point,
            "secant_stiffness": self.secant_stiffness,
            "fit_eq13": fit_json(&self.fit_eq13),
            "fit_eq15": fit_json(&self.fit_eq15),
            "model": self.model,
            "curve": self.law["curve"],
            "law": self.law["summary"],
        });
        if let Some((e, c, b)) = &self.exact {
            out["compare_exact"] = compare_json(e, c, b);
        }
        out
    }
}

/// The run of the command on loaded input with the options of `args` (its `input.input`
/// is not read) and a validated `tyre` ([`tyre_of`]).
pub fn compute(
    args: &Args,
    tyre: TyreParams,
    loaded: &crate::input::LoadedInput,
) -> anyhow::Result<Computed> {
    let p_op = args.operating_pressure;
    super::positive_flag(p_op, || {
        format!("invalid --operating-pressure {p_op}: must be positive and finite (Pa)")
    })?;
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
    let ks0 = curve
        .secant_stiffness(p_op)
        .with_context(|| format!("{}: secant stiffness at {p_op} Pa", loaded.name))?;
    let bearing = bearing_of_input(loaded, &profile, &tyre)?;
    let (law, law_numbers) = law_json(args.model, &curve, &bearing, p_op)
        .with_context(|| format!("{}: {} law", loaded.name, args.model))?;
    // The fits are auxiliary: one that fails is reported beside the complete curve.
    let f13 = auxiliary(&loaded.name, Eq13Fit::fit(&curve, None));
    let f15 = auxiliary(&loaded.name, Eq15Fit::fit(&curve, None, None));
    let exact = if args.compare_exact {
        Some(compare_exact(
            loaded,
            args.window.as_deref(),
            &args.pressures,
            &params,
            &tyre,
        )?)
    } else {
        None
    };
    let source = match &loaded.data {
        SurfaceData::Profile(_) => "profile".to_string(),
        SurfaceData::Surface(_) => format!(
            "{} strip profile of width {} m",
            args.input.strip, tyre.strip_width
        ),
    };
    Ok(Computed {
        name: loaded.name.clone(),
        source,
        profile,
        decomposition: d,
        tyre,
        curve,
        operating_point: op,
        secant_stiffness: ks0,
        bearing,
        law,
        law_numbers,
        model: args.model,
        fit_eq13: f13,
        fit_eq15: f15,
        exact,
    })
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let tyre = tyre_of(&args)?;
    let p_op = args.operating_pressure;
    super::positive_flag(p_op, || {
        format!("invalid --operating-pressure {p_op}: must be positive and finite (Pa)")
    })?;
    let loaded = args.input.load()?;
    let c = compute(&args, tyre, &loaded)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&c.json())?);
        return Ok(());
    }
    let Computed {
        name: _,
        source,
        profile: _,
        decomposition: d,
        tyre,
        curve,
        operating_point: op,
        secant_stiffness: ks0,
        bearing,
        law: _,
        law_numbers,
        model: _,
        fit_eq13: f13,
        fit_eq15: f15,
        exact,
    } = c;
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
    println!(
        "{} law: at p_s0 displacement {:.4} mm, K_s0 = {:.4e}, tangent K_d = {:.4e} N/m^3{}",
        args.model,
        law_numbers.displacement * 1e3,
        law_numbers.secant_stiffness,
        law_numbers.tangent_stiffness,
        match args.model {
            PressureModel::Bearing => format!(
                "; first contact {:.4} mm above the highest sample, tail {:.4} mm ({} depths)",
                bearing.first_contact_offset * 1e3,
                bearing.tail_depth * 1e3,
                bearing.points.len()
            ),
            PressureModel::Paper => String::new(),
        }
    );
    if let Some((e, c, b)) = &exact {
        print!("{}", compare_text(e, c, b));
    }
    Ok(())
}

/// The bearing law of the input: full strips tiling a surface (every row, first contact at
/// the surface's highest point), or the one profile (detrended, a line, first contact at
/// the clearance above its highest sample).
pub fn bearing_of_input(
    loaded: &crate::input::LoadedInput,
    profile: &profile_core::Profile,
    tyre: &TyreParams,
) -> anyhow::Result<BearingCurve> {
    let params = BearingParams::default();
    let law = match &loaded.data {
        SurfaceData::Surface(s) => surface_bearing_curve(s, StripVariant::Full, tyre, &params),
        SurfaceData::Profile(_) => {
            let mut p = profile.clone();
            profile_core::clean::remove_trend(&mut p.z);
            bearing_curve(&[p], &[0.0], Reference::Clearance, tyre, &params)
        }
    };
    law.with_context(|| format!("{}: bearing law", loaded.name))
}

/// `{"curve": [{pressure, displacement}...], "summary": {...}}` of the chosen law.
/// The operating point of the law of `--model` at the operating pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawNumbers {
    /// Displacement at the operating pressure (m).
    pub displacement: f64,
    /// Secant stiffness there (N/m^3).
    pub secant_stiffness: f64,
    /// Tangent stiffness there (N/m^3).
    pub tangent_stiffness: f64,
}

fn law_json(
    model: PressureModel,
    curve: &ContactCurve,
    bearing: &BearingCurve,
    p_op: f64,
) -> anyhow::Result<(serde_json::Value, LawNumbers)> {
    let (points, op, ks, kd) = match model {
        PressureModel::Paper => {
            let op = curve.operating_point(p_op)?;
            (
                PressureLaw::points(curve),
                op,
                curve.secant_stiffness(p_op)?,
                curve.tangent_stiffness(op.displacement)?,
            )
        }
        PressureModel::Bearing => (
            PressureLaw::points(bearing),
            bearing.operating_point(p_op)?,
            bearing.secant_stiffness(p_op)?,
            bearing.tangent_stiffness_at_pressure(p_op)?,
        ),
    };
    let mut summary = json!({
        "model": model,
        "operating_point": op,
        "secant_stiffness": ks,
        "tangent_stiffness": kd,
    });
    if model == PressureModel::Bearing {
        summary["first_contact_offset"] = json!(bearing.first_contact_offset);
        summary["tail_depth"] = json!(bearing.tail_depth);
        summary["max_pressure"] = json!(bearing.max_pressure());
        summary["full_contact"] = json!(bearing.full_contact);
    }
    let numbers = LawNumbers {
        displacement: op.displacement,
        secant_stiffness: ks,
        tangent_stiffness: kd,
    };
    Ok((json!({ "curve": points, "summary": summary }), numbers))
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
