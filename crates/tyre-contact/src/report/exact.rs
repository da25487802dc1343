//! The pressure laws against the exact contact, for the report (`docs/method.md`, sections
//! 10 and 12).
//!
//! Every comparison is the RMS, over the mean pressures $p_k$, of the relative difference of a
//! law's mean displacement $\bar w$ from the exact approach $\delta$ of
//! [`contact_mech::exact`] (the figure of `tyre-contact pressure --compare-exact`):
//!
//! $$ e_{rms} = \sqrt{\frac1m \sum_{k=1}^{m} \left(\frac{\bar w(p_k) - \delta(p_k)}{\delta(p_k)}\right)^2 } . $$
//!
//! - [`window_comparison`]: where the input is a surface, the exact curve of its centred
//!   square window of side [`ExactOptions::window`] and, on the same window, the paper's law
//!   (eq. 9-14) of the centre strip of each variant and the default bearing law of the strips
//!   of each variant tiling the window: the laws of `tyre-contact pressure --compare-exact
//!   --window`.
//! - [`grading_comparisons`]: seeded particulate surfaces of the stone gradings of
//!   [`ExactOptions::gradings`] (fine, medium, coarse); the paper's law of the centre triple
//!   strip (what `tyre-contact pressure` reads from a surface), the default law of the full
//!   strips tiling the area (its surface input), and the exact curve.
//!
//! On a short window the paper's last level can stop below the highest pressures; the law is
//! then compared over the pressures it reaches, and the report gives their number.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use contact_mech::exact::{ExactCurve, ExactParams, ExactSolver, centred_window, model_curve};
use contact_mech::{
    BearingParams, ContactError, OperatingPoint, PressureLaw, TyreParams, surface_bearing_curve,
};
use envelope::EnvelopeParams;
use profile_core::Surface;
use profile_core::strip::StripVariant;
use profile_core::synth::{ParticulateParams, particulate_surface};

use super::doc::Doc;

/// The mean pressures of the comparisons (Pa), as `tyre-contact exact` by default.
pub const PRESSURES: [f64; 7] = [1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6];

/// Options of the model-against-exact sections of the report (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct ExactOptions {
    /// Side of the centred square window of an areal input that is solved exactly (m),
    /// reduced to the surface's extent where it is smaller. Default 0.1 (400 x 400 cells of
    /// the default surface).
    pub window: f64,
    /// Mean pressures (Pa). Default [`PRESSURES`].
    pub pressures: Vec<f64>,
    /// Stone gradings `(d_min, d_max)` of the seeded surfaces (m); empty skips the section.
    /// Default 2-6, 4-10 and 6-14 mm.
    pub gradings: Vec<(f64, f64)>,
    /// Side of the square seeded surfaces (m). Default 0.064.
    pub grading_side: f64,
    /// Spacing of the seeded surfaces (m). Default 0.25e-3 (256 x 256 cells).
    pub grading_dx: f64,
    /// Seed of the seeded surfaces. Default 1.
    pub grading_seed: u64,
}

impl Default for ExactOptions {
    fn default() -> Self {
        Self {
            window: 0.1,
            pressures: PRESSURES.to_vec(),
            gradings: vec![(2e-3, 6e-3), (4e-3, 10e-3), (6e-3, 14e-3)],
            grading_side: 0.064,
            grading_dx: 0.25e-3,
            grading_seed: 1,
        }
    }
}

/// One law against an exact curve.
#[derive(Debug, Clone, PartialEq)]
pub struct LawComparison {
    /// What the law is and what it reads.
    pub name: String,
    /// The law's displacement at each pressure of the exact curve (m); `None` beyond the law.
    pub displacement: Vec<Option<f64>>,
    /// RMS relative difference from the exact approach over the pressures the law reaches;
    /// `None` when it reaches none or could not be built.
    pub rms: Option<f64>,
    /// The law's points, increasing from the origin (for fig. 9).
    pub points: Vec<OperatingPoint>,
    /// Why the law could not be built.
    pub error: Option<String>,
}

impl LawComparison {
    /// The law (or the reason it could not be built) against `exact`.
    pub fn of<L: PressureLaw>(
        name: impl Into<String>,
        law: Result<L, ContactError>,
        exact: &ExactCurve,
    ) -> Self {
        let name = name.into();
        let law = match law {
            Ok(l) => l,
            Err(e) => {
                return Self {
                    name,
                    displacement: vec![None; exact.points.len()],
                    rms: None,
                    points: Vec::new(),
                    error: Some(e.to_string()),
                };
            }
        };
        let displacement: Vec<Option<f64>> = exact
            .points
            .iter()
            .map(|e| law.displacement_at_pressure(e.pressure).ok())
            .collect();
        let rel: Vec<f64> = exact
            .points
            .iter()
            .zip(&displacement)
            .filter_map(|(e, w)| w.map(|w| (w - e.approach) / e.approach))
            .collect();
        let rms = (!rel.is_empty())
            .then(|| (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt());
        Self {
            name,
            displacement,
            rms,
            points: law.points(),
            error: None,
        }
    }

    /// Number of pressures the law reaches.
    pub fn compared(&self) -> usize {
        self.displacement.iter().flatten().count()
    }
}

/// The exact curve of a surface's centred window and the laws on the same window.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowComparison {
    /// The exact curve of the window.
    pub exact: ExactCurve,
    /// The paper's law per strip variant, then the default law per strip variant.
    pub laws: Vec<LawComparison>,
}

impl WindowComparison {
    /// The default law on the window's full strips (the law of an areal input).
    pub fn default_law(&self) -> Option<&LawComparison> {
        self.laws
            .iter()
            .find(|l| l.name == bearing_name(StripVariant::Full))
    }
}

/// A seeded surface of one stone grading: the exact curve, the paper's and the default law.
#[derive(Debug, Clone, PartialEq)]
pub struct GradingComparison {
    /// Smallest and largest stone diameter (m).
    pub grading: (f64, f64),
    /// The exact curve of the whole seeded surface.
    pub exact: ExactCurve,
    /// The paper's law (eq. 9-14) of the centre triple strip.
    pub paper: LawComparison,
    /// The default law of the full strips tiling the area.
    pub default: LawComparison,
}

fn paper_name(v: StripVariant) -> String {
    format!("paper (eq. 9-14): centre {v} strip")
}

fn bearing_name(v: StripVariant) -> String {
    format!("default (bearing): {v} strips tiling the area")
}

/// The exact curve of `surface` at the pressures, with the tyre's plane-strain modulus.
fn solve(surface: &Surface, tyre: &TyreParams, pressures: &[f64]) -> Result<ExactCurve, String> {
    let params = ExactParams {
        e_star: tyre.e_star(),
        ..ExactParams::default()
    };
    ExactSolver::new(surface, params)
        .and_then(|mut s| s.curve(pressures))
        .map_err(|e| e.to_string())
}

/// The comparison on the centred square window of `surface` (module doc). Errors: the exact
/// solution fails on the window (e.g. a pressure above its full-contact limit).
pub fn window_comparison(
    surface: &Surface,
    opts: &ExactOptions,
    env: &EnvelopeParams,
    tyre: &TyreParams,
) -> Result<WindowComparison, String> {
    let lx = opts.window.min(surface.nx() as f64 * surface.dx);
    let ly = opts.window.min(surface.ny() as f64 * surface.dy);
    let window = centred_window(surface, lx, ly).map_err(|e| format!("window: {e}"))?;
    let exact = solve(&window, tyre, &opts.pressures)?;
    let variants = [
        StripVariant::Single,
        StripVariant::Triple,
        StripVariant::Full,
    ];
    let mut laws: Vec<LawComparison> = variants
        .iter()
        .map(|&v| LawComparison::of(paper_name(v), model_curve(&window, v, env, tyre), &exact))
        .collect();
    laws.extend(variants.iter().map(|&v| {
        let law = surface_bearing_curve(&window, v, tyre, &BearingParams::default());
        LawComparison::of(bearing_name(v), law, &exact)
    }));
    Ok(WindowComparison { exact, laws })
}

/// The comparison on a seeded surface of each grading (module doc), in order; a grading
/// whose surface or exact curve fails carries the reason.
pub fn grading_comparisons(
    opts: &ExactOptions,
    env: &EnvelopeParams,
    tyre: &TyreParams,
) -> Vec<Result<GradingComparison, String>> {
    opts.gradings
        .iter()
        .map(|&(d_min, d_max)| {
            let surface = particulate_surface(&ParticulateParams {
                length: opts.grading_side,
                width: opts.grading_side,
                dx: opts.grading_dx,
                dy: opts.grading_dx,
                d_min,
                d_max,
                seed: opts.grading_seed,
                ..ParticulateParams::default()
            })
            .map_err(|e| e.to_string())?;
            let exact = solve(&surface, tyre, &opts.pressures)?;
            let paper = LawComparison::of(
                paper_name(StripVariant::Triple),
                model_curve(&surface, StripVariant::Triple, env, tyre),
                &exact,
            );
            let default = LawComparison::of(
                bearing_name(StripVariant::Full),
                surface_bearing_curve(
                    &surface,
                    StripVariant::Full,
                    tyre,
                    &BearingParams::default(),
                ),
                &exact,
            );
            Ok(GradingComparison {
                grading: (d_min, d_max),
                exact,
                paper,
                default,
            })
        })
        .collect()
}

fn pct(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{:.1}", v * 100.0))
}

fn signed_pct(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{:+.1}", v * 100.0))
}

fn mm(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{:.4}", v * 1e3))
}

fn grading_label(g: (f64, f64)) -> String {
    format!("{:.0}-{:.0} mm", g.0 * 1e3, g.1 * 1e3)
}

/// The header of a table with one column per pressure.
fn header<'a>(first: &[&'a str], pressures: &'a [String], last: &[&'a str]) -> Vec<&'a str> {
    first
        .iter()
        .copied()
        .chain(pressures.iter().map(String::as_str))
        .chain(last.iter().copied())
        .collect()
}

fn pressure_labels(exact: &ExactCurve, unit: &str) -> Vec<String> {
    exact
        .points
        .iter()
        .map(|p| format!("{:.0e} Pa {unit}", p.pressure))
        .collect()
}

/// The rows of a table of laws: the signed difference (%) at each pressure, the RMS (%) and
/// the number of pressures compared.
fn law_rows(exact: &ExactCurve, laws: &[&LawComparison]) -> Vec<Vec<String>> {
    let mut rows = vec![{
        let mut r = vec!["exact approach delta (mm)".to_string()];
        r.extend(exact.points.iter().map(|p| mm(Some(p.approach))));
        r.extend(["-".into(), "-".into()]);
        r
    }];
    for l in laws {
        let mut r = vec![l.name.clone()];
        r.extend(
            exact
                .points
                .iter()
                .zip(&l.displacement)
                .map(|(e, w)| signed_pct(w.map(|w| (w - e.approach) / e.approach))),
        );
        r.push(match &l.error {
            Some(e) => format!("not computed: {e}"),
            None => pct(l.rms),
        });
        r.push(format!("{} of {}", l.compared(), exact.points.len()));
        rows.push(r);
    }
    rows
}

/// The window section of the report.
pub fn window_section(d: &mut Doc, window: &Result<WindowComparison, String>) {
    d.h(3, "This surface");
    let w = match window {
        Ok(w) => w,
        Err(e) => {
            d.p(format!("Exact contact not computed on this surface: {e}"));
            return;
        }
    };
    let e = &w.exact;
    d.p(format!(
        "The exact contact (contact_mech::exact: periodic FFT boundary elements, E* = {:.4e} Pa) of the centred window of {:.1} x {:.1} mm ({} x {} cells), and on the same window the paper's law of the centre strip of each variant and the default law of the strips tiling it: the laws of `tyre-contact pressure --compare-exact --window {:.3}x{:.3}`. Per pressure the signed difference of the law's displacement from the exact approach (%), then the RMS over the pressures the law reaches.",
        e.e_star,
        e.nx as f64 * e.dx * 1e3,
        e.ny as f64 * e.dy * 1e3,
        e.nx,
        e.ny,
        e.nx as f64 * e.dx,
        e.ny as f64 * e.dy,
    ));
    let labels = pressure_labels(e, "(%)");
    let laws: Vec<&LawComparison> = w.laws.iter().collect();
    d.table(
        &header(
            &["law"],
            &labels,
            &["RMS vs exact (%)", "pressures compared"],
        ),
        law_rows(e, &laws),
    );
    let contact: Vec<String> = e
        .points
        .iter()
        .map(|p| {
            format!(
                "{:.0e} Pa: {:.2} % of the area in {} islands",
                p.pressure,
                p.contact_fraction * 100.0,
                p.islands
            )
        })
        .collect();
    d.p(format!("Exact contact area: {}.", contact.join("; ")));
}

/// The mean contact force of the force pass against the wheel load, for the grading section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceBalance {
    /// Mean total short-wave contact force of the pass (N).
    pub mean_force: f64,
    /// Wheel load of the static solution (N).
    pub load: f64,
}

/// The grading section of the report: the laws against the exact contact per stone grading.
pub fn grading_section(
    d: &mut Doc,
    opts: &ExactOptions,
    gradings: &[Result<GradingComparison, String>],
    force: Option<ForceBalance>,
    road_law: &str,
) {
    d.h(3, "Stone gradings");
    d.p(format!(
        "Seeded particulate surfaces (profile_core::synth::particulate_surface, seed {}, {:.0} x {:.0} mm at {} mm), one per stone grading: the paper's law of the centre triple strip (what `tyre-contact pressure` reads from a surface), the default law of the full strips tiling the area (its surface input, first contact at the area's highest point) and the exact approach. `cargo test -p contact-mech --test fidelity` checks the same figures over three seeds.",
        opts.grading_seed,
        opts.grading_side * 1e3,
        opts.grading_side * 1e3,
        opts.grading_dx * 1e3,
    ));
    let mut summary = Vec::new();
    let mut detail = Vec::new();
    for g in gradings {
        let g = match g {
            Ok(g) => g,
            Err(e) => {
                summary.push(vec![
                    "-".into(),
                    format!("not computed: {e}"),
                    "-".into(),
                    "-".into(),
                ]);
                continue;
            }
        };
        let label = grading_label(g.grading);
        summary.push(vec![
            label.clone(),
            format!(
                "{} ({} of {})",
                pct(g.paper.rms),
                g.paper.compared(),
                g.exact.points.len()
            ),
            format!(
                "{} ({} of {})",
                pct(g.default.rms),
                g.default.compared(),
                g.exact.points.len()
            ),
            mm(g.exact.points.first().map(|p| p.approach)),
        ]);
        for (k, p) in g.exact.points.iter().enumerate() {
            detail.push(vec![
                label.clone(),
                format!("{:.0e}", p.pressure),
                mm(Some(p.approach)),
                mm(g.paper.displacement[k]),
                mm(g.default.displacement[k]),
            ]);
        }
    }
    d.table(
        &[
            "grading",
            "model (paper): RMS vs exact (%)",
            "model (default): RMS vs exact (%)",
            "exact approach at the first pressure (mm)",
        ],
        summary,
    );
    d.table(
        &[
            "grading",
            "pressure (Pa)",
            "exact approach (mm)",
            "model (paper) (mm)",
            "model (default) (mm)",
        ],
        detail,
    );
    match force {
        Some(f) => d.p(format!(
            "Mean contact force of this report's force pass: {:.1} N for a wheel load of {:.1} N, mean force / wheel load = {:.4} (road law {road_law}; by equilibrium the time-mean of the contact force of a tyre rolling at constant speed is the load).",
            f.mean_force,
            f.load,
            f.mean_force / f.load
        )),
        None => d.p("Mean contact force of the force pass: not computed (see Not produced)."),
    }
}

/// Writes `model_vs_exact.csv`: one row per comparison, law and pressure, with the exact
/// approach, the law's displacement (empty beyond the law) and the relative difference.
pub fn write_csv(
    dir: &Path,
    window: Option<&WindowComparison>,
    gradings: &[&GradingComparison],
) -> std::io::Result<PathBuf> {
    let path = dir.join("model_vs_exact.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
    writeln!(
        f,
        "case,law,pressure_pa,exact_approach_m,model_displacement_m,relative_difference,rms_relative_difference"
    )?;
    let mut cases: Vec<(String, &ExactCurve, Vec<&LawComparison>)> = Vec::new();
    if let Some(w) = window {
        cases.push(("surface window".into(), &w.exact, w.laws.iter().collect()));
    }
    for g in gradings {
        let name = format!("grading {}", grading_label(g.grading));
        cases.push((name, &g.exact, vec![&g.paper, &g.default]));
    }
    for (case, exact, laws) in cases {
        for l in laws {
            let law = l.name.replace(',', ";");
            for (e, w) in exact.points.iter().zip(&l.displacement) {
                let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.9e}"));
                writeln!(
                    f,
                    "{case},{law},{:.6e},{:.9e},{},{},{}",
                    e.pressure,
                    e.approach,
                    opt(*w),
                    opt(w.map(|w| (w - e.approach) / e.approach)),
                    opt(l.rms)
                )?;
            }
        }
    }
    f.flush()?;
    Ok(path)
}

/// Writes the data of a figure as CSV, `series,x,y` (one row per point); a comma in a
/// series name becomes a semicolon, so that every row has three fields.
pub fn write_series_csv(
    path: &Path,
    x_name: &str,
    y_name: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "series,{x_name},{y_name}")?;
    for (name, x, y) in series {
        let name = name.replace(',', ";");
        for (a, b) in x.iter().zip(y) {
            writeln!(f, "{name},{a:.9e},{b:.9e}")?;
        }
    }
    f.flush()
}
