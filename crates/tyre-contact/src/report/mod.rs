//! Figures and a report of the whole chain.
//!
//! [`generate`] runs the chain ([`crate::chain::run`] on the [`scenario`] of its options,
//! as `tyre-contact rolling` does) and, on a loaded surface or profile:
//!
//! 1. the strip profiles (single, triple and full of the centre strip of a surface; a profile
//!    is analysed as it is, and the report says so), their envelope decomposition
//!    (`envelope`, eq. 5-11);
//! 2. the contact curve of each (eq. 9-14), the operating point at the operating pressure and
//!    the fits of eq. 13 and eq. 15 (`contact-mech`);
//! 3. the static belt solution under the wheel load, with the road law of
//!    [`ReportOptions::road_law`] and its `K_s0` (eq. 16-19, `tyre_fd::rolling::prepare`:
//!    by default the law the force pass implies on its tracks, so that the mean contact
//!    force is the wheel load);
//! 4. the contact forces of one short pass (eq. 20-22, 24b): the adjacent strips of a surface
//!    across the tyre width, or the one profile repeated on seeded shifted tracks;
//! 5. the belt dynamics (eq. 24a, linear variant) driven by the same tracks, when asked;
//! 6. the pressure laws against the exact contact ([`exact`], [`ReportOptions::exact`]): on
//!    the centred window of a surface (the paper's law and the default law per strip
//!    variant) and on seeded fine, medium and coarse particulate surfaces, with the mean
//!    contact force of the pass over the wheel load;
//!
//! and writes into the output folder the figures ([`figures`], SVG and PNG; the data of
//! fig. 9 also as `fig09_pressure.csv`, the comparisons with the exact contact as
//! `model_vs_exact.csv`), `report.json` (the headline numbers under the names of
//! `rolling --json`) and `report.md` and `report.html` with the parameters, the
//! per-level table, the operating point, the fit constants, the static solution, the force statistics and the comparison with the values
//! the paper quotes. A stage that cannot run on the data (for example an operating pressure
//! beyond what the profile supports) is reported, with its reason, in the report and in
//! [`ReportSummary::missing`]; the figures that need it are left out.

pub mod doc;
pub mod exact;
pub mod figures;
pub mod plot;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use contact_mech::{ContactCurve, Eq13Fit, Eq15Fit, TyreParams, contact_curve};
use envelope::{Decomposition, EnvelopeParams, decompose, long_wave};
use profile_core::Profile;
use profile_core::read::SurfaceData;
use profile_core::spectrum::third_octave;
use profile_core::strip::StripVariant;
use tyre_fd::road_law::RoadLawKind;
use tyre_fd::rolling::RollingResult;
use tyre_fd::static_patch::{LoadCase, StaticSolution};
use tyre_fd::tracks::Tracks;

use crate::chain::{self, ChainError, ChainRun, DynamicsScenario, RunLength, Scenario, paper};

use crate::input::LoadedInput;
use doc::Doc;
use figures::{EnvelopeLine, LevelStats, StaticData, StiffnessData};

/// Options of [`generate`] (SI units). The defaults are the paper's load case.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// Tyre parameters (the paper's car tyre by default).
    pub tyre: TyreParams,
    /// Operating pressure `p_s0` (Pa). Default 2e5.
    pub operating_pressure: f64,
    /// Wheel load (N). Default 2500.
    pub load: f64,
    /// Rolling speed (m/s). Default 50 km/h.
    pub speed: f64,
    /// Simulated time of the force pass (s). Default `None`: one whole pass over the road
    /// ([`RunLength::WholePass`], as `tyre-contact rolling`), over which the consistent road
    /// law's mean contact force is the wheel load.
    pub duration: Option<f64>,
    /// Tracks across the tyre for a single profile (seeded random shifts). Default
    /// `floor(b/D)` = 14.
    pub tracks: usize,
    /// Seed of the track shifts. Default 1.
    pub seed: u64,
    /// The strip variant of a surface that feeds the static solution and the forces.
    pub strip: StripVariant,
    /// Envelope decomposition parameters.
    pub envelope: EnvelopeParams,
    /// Simulated time of the belt dynamics (s); `None` skips them. Default 0.05.
    pub dynamics_duration: Option<f64>,
    /// Coarsest road spacing of the force pass (m). Finer tracks are coarsened to it by the
    /// maximum over bins, which keeps the peak tips that make the contacts; the cost of the
    /// pass grows as `1/dx^2` (steps and patch nodes). Default 0.25e-3.
    pub force_dx: f64,
    /// Coarsest road spacing (and belt grid) of the belt dynamics (m), coarsened likewise.
    /// Default 1e-3 (the grid of the tyre-fd dynamics bench).
    pub dynamics_dx: f64,
    /// The road law of the rolling model: the law the force pass implies on its tracks
    /// (default, [`tyre_fd::road_law::ConsistentRoadLaw`]), the computed table
    /// ([`tyre_fd::road_law::TableRoadLaw`], the paper's construction) or the fits of eq. 15
    /// and eq. 13.
    pub road_law: RoadLawKind,
    /// The sections of the laws against the exact contact ([`exact`]): the centred window of
    /// an areal input and the seeded stone gradings; `None` skips them.
    pub exact: Option<exact::ExactOptions>,
}

impl Default for ReportOptions {
    fn default() -> Self {
        let tyre = TyreParams::default();
        let tracks = (tyre.width / tyre.strip_width + 1e-9).floor() as usize;
        Self {
            tyre,
            operating_pressure: contact_mech::DEFAULT_OPERATING_PRESSURE,
            load: paper::LOAD,
            speed: 50.0 / 3.6,
            duration: None,
            tracks,
            seed: 1,
            strip: StripVariant::Triple,
            envelope: EnvelopeParams::default(),
            dynamics_duration: Some(0.05),
            force_dx: 0.25e-3,
            dynamics_dx: 1e-3,
            road_law: RoadLawKind::Consistent,
            exact: Some(exact::ExactOptions::default()),
        }
    }
}

/// What [`generate`] wrote and the headline numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSummary {
    /// The output folder.
    pub out_dir: PathBuf,
    /// Every file written (figures as SVG and PNG, `report.md`, `report.html`).
    pub files: Vec<PathBuf>,
    /// Figures or stages not produced, each with the reason.
    pub missing: Vec<String>,
    /// Displacement at the operating pressure of the main variant (m), if reached.
    pub operating_displacement: Option<f64>,
    /// Static solution's wheel load (N) and peak pressure (Pa), if solved.
    pub static_load_peak: Option<(f64, f64)>,
    /// Mean and RMS of the total short-wavelength contact force (N), if computed.
    pub force_mean_rms: Option<(f64, f64)>,
    /// Wall-clock seconds of each stage.
    pub timings: Vec<(String, f64)>,
}

/// One analysed profile: a strip variant of a surface, or the input profile.
struct Variant {
    name: String,
    profile: Profile,
    decomposition: Decomposition,
    curve: Result<ContactCurve, String>,
}

impl Variant {
    fn operating(&self, p: f64) -> Result<f64, String> {
        match &self.curve {
            Ok(c) => c.displacement_at_pressure(p).map_err(|e| e.to_string()),
            Err(e) => Err(e.clone()),
        }
    }
}

/// The static solution, the force pass and the dynamics of the chain, as the sections read
/// them.
struct Rolling<'a> {
    statics: &'a StaticSolution,
    /// `K_s0` of the static solution (N/m^3).
    k_s0: f64,
    result: Option<&'a RollingResult>,
    tracks: Option<&'a Tracks>,
    rolling_error: Option<&'a ChainError>,
    dynamics: Result<&'a tyre_fd::dynamics::DynamicsResult, Missing<'a>>,
}

/// Why a stage of the chain has no value, its error borrowed from the run.
type Missing<'a> = chain::StageMissing<&'a ChainError>;

impl<'a> Rolling<'a> {
    /// The stages of `run` after the static solution, or why it is missing.
    fn of(run: &'a ChainRun) -> Result<Self, Missing<'a>> {
        let prepared = run.prepared.as_result()?;
        let force = run.force.done();
        Ok(Self {
            statics: &prepared.statics,
            k_s0: prepared.params.static_contact_stiffness,
            result: force.map(|f| &f.result),
            tracks: force.map(|_| &prepared.tracks),
            rolling_error: run.force.error(),
            dynamics: run.dynamics.as_result().map(|d| &d.result),
        })
    }
}

/// The chain's scenario of the report's options.
pub fn scenario(opts: &ReportOptions) -> Scenario {
    Scenario {
        tyre: opts.tyre.clone(),
        strip: opts.strip,
        load: LoadCase::Load(opts.load),
        speed: opts.speed,
        operating_pressure: opts.operating_pressure,
        road_law: opts.road_law,
        tracks: Some(opts.tracks.max(1)),
        track_seed: opts.seed,
        force_dx: Some(opts.force_dx),
        run: match opts.duration {
            Some(t) => RunLength::Seconds(t),
            None => RunLength::WholePass,
        },
        envelope: opts.envelope.clone(),
        dynamics: opts.dynamics_duration.map(|t| DynamicsScenario {
            variant: tyre_fd::dynamics::DynamicsVariant::Linear,
            params: tyre_fd::dynamics::DynamicsParams::default(),
            dx: opts.dynamics_dx,
            run: RunLength::Seconds(t),
            probes: vec![0.0],
            snapshots: Vec::new(),
        }),
        ..Scenario::default()
    }
}

/// Runs the whole chain on `input` and writes the figures and the report into `out_dir`.
///
/// Errors: the output folder cannot be written, the input is too short to decompose, or a
/// parameter in `opts` is not physical. A later stage that cannot run on these data is
/// reported (see the module doc), not an error.
pub fn generate(
    input: &LoadedInput,
    opts: &ReportOptions,
    out_dir: &Path,
) -> anyhow::Result<ReportSummary> {
    opts.tyre.validate().context("tyre parameters")?;
    for (name, v) in [
        ("operating pressure", opts.operating_pressure),
        ("load", opts.load),
        ("speed", opts.speed),
    ]
    .into_iter()
    .chain(opts.duration.map(|d| ("duration", d)))
    {
        crate::cli::positive_flag(v, || {
            format!("report: {name} = {v} must be positive and finite")
        })?;
    }
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let mut files = Vec::new();
    let mut missing = Vec::new();

    // 1-5. the chain: the main variant's road and curve, fits, K_s0, static solution,
    // forces and dynamics; the exact comparisons beside it.
    let run = chain::run(input, &scenario(opts), chain::Hooks::default())?;
    let mut timings = run.timings.clone();
    for e in [run.force.error(), run.dynamics.error()]
        .into_iter()
        .flatten()
    {
        if e.is_over_budget() {
            match e {
                ChainError::ForcePass(_) => anyhow::bail!("report: force pass: {e}"),
                _ => anyhow::bail!("report: {e}"),
            }
        }
    }
    let t0 = Instant::now();
    let (variants, main_idx) = strip_variants(input, opts, &run.road)?;
    timings.push((
        "decomposition and contact curves of the other strip variants".to_string(),
        t0.elapsed().as_secs_f64(),
    ));
    let main = &variants[main_idx];
    let exact_results = exact_comparisons(input, opts, &mut timings);
    let fits: Result<(Eq13Fit, Eq15Fit), Missing<'_>> = run.fits.as_result().cloned();
    let secant: Result<f64, Missing<'_>> = run.secant.as_result().copied();
    let rolling = Rolling::of(&run);
    if let Err(e) = &rolling {
        missing.push(format!(
            "static solution, forces and dynamics (fig11, fig13, force figures): {e}"
        ));
    }

    // Figures, and the data files written beside them.
    let data_files = write_figures(
        out_dir,
        opts,
        &variants,
        main,
        &fits,
        &rolling,
        &exact_results,
        &mut files,
        &mut missing,
    );
    files.extend(data_files);

    // Report.
    let summary_numbers = (
        main.operating(opts.operating_pressure).ok(),
        rolling
            .as_ref()
            .ok()
            .map(|r| (r.statics.load, r.statics.peak_pressure)),
        rolling
            .as_ref()
            .ok()
            .and_then(|r| r.result.as_ref())
            .map(|r| (r.forces.mean, r.forces.rms)),
    );
    let doc = write_report(&ReportInput {
        input,
        opts,
        variants: &variants,
        main,
        fits: &fits,
        secant: &secant,
        rolling: &rolling,
        exact_results: &exact_results,
        files: &files,
        missing: &missing,
    });
    let numbers = out_dir.join("report.json");
    std::fs::write(&numbers, numbers_json(&run, opts).to_string())
        .with_context(|| format!("writing {}", numbers.display()))?;
    files.push(numbers);
    let md = out_dir.join("report.md");
    std::fs::write(&md, doc.markdown()).with_context(|| format!("writing {}", md.display()))?;
    let html = out_dir.join("report.html");
    std::fs::write(&html, doc.html("tyre-contact report"))
        .with_context(|| format!("writing {}", html.display()))?;
    files.push(md);
    files.push(html);
    Ok(ReportSummary {
        out_dir: out_dir.to_path_buf(),
        files,
        missing,
        operating_displacement: summary_numbers.0,
        static_load_peak: summary_numbers.1,
        force_mean_rms: summary_numbers.2,
        timings,
    })
}

/// Saves a figure's SVG and PNG into `files`, or why it is missing into `missing`.
fn save(
    files: &mut Vec<PathBuf>,
    missing: &mut Vec<String>,
    r: Result<(PathBuf, PathBuf), plot::PlotError>,
    what: &str,
) {
    match r {
        Ok((a, b)) => {
            files.push(a);
            files.push(b);
        }
        Err(e) => missing.push(format!("{what}: {e}")),
    }
}

/// Fig. 13 and the force figures (time series and spectrum) of the force pass `res` on the
/// tracks `tr`, with the belt dynamics of `r` when they ran.
fn force_figures(
    out_dir: &Path,
    opts: &ReportOptions,
    r: &Rolling<'_>,
    res: &RollingResult,
    tr: &Tracks,
    files: &mut Vec<PathBuf>,
    missing: &mut Vec<String>,
) {
    save(files, missing, fig13(out_dir, res, tr), "fig13");
    let mut series = vec![
        (
            "total short-wave contact force".to_string(),
            res.forces.dt,
            res.forces.total.clone(),
        ),
        (
            "long-wave force F_L + mean".to_string(),
            res.forces.dt,
            res.forces
                .long_wave
                .iter()
                .map(|f| f + res.forces.mean)
                .collect(),
        ),
    ];
    if let Ok(d) = &r.dynamics {
        series.push((
            "belt dynamics (eq. 24a, linear)".to_string(),
            d.dt,
            d.force.clone(),
        ));
    }
    save(
        files,
        missing,
        figures::fig_force_time(
            out_dir,
            &series,
            Some(r.statics.load),
            &match opts.duration {
                None => "Contact force against time, one pass".to_string(),
                Some(t) => format!("Contact force against time, {t} s"),
            },
        ),
        "force-time figure",
    );
    let mut spectra = vec![(
        "total short-wave contact force".to_string(),
        res.forces.third_octave.iter().map(|b| b.centre).collect(),
        res.forces.third_octave.iter().map(|b| b.level_db).collect(),
    )];
    let fl = third_octave(&res.forces.long_wave, res.forces.dt, 1.0);
    if !fl.is_empty() {
        spectra.push((
            "long-wave force F_L".to_string(),
            fl.iter().map(|b| b.centre).collect(),
            fl.iter().map(|b| b.level_db).collect(),
        ));
    }
    if let Ok(d) = &r.dynamics {
        spectra.push((
            "belt dynamics (eq. 24a, linear)".to_string(),
            d.third_octave.iter().map(|b| b.centre).collect(),
            d.third_octave.iter().map(|b| b.level_db).collect(),
        ));
    }
    save(
        files,
        missing,
        figures::fig_force_spectrum(out_dir, &spectra, "1 N"),
        "force spectrum figure",
    );
}

/// The figures (SVG and PNG, into `files`; what cannot be drawn into `missing`) and the data
/// files written beside them (returned).
#[allow(clippy::too_many_arguments)]
fn write_figures(
    out_dir: &Path,
    opts: &ReportOptions,
    variants: &[Variant],
    main: &Variant,
    fits: &Result<(Eq13Fit, Eq15Fit), Missing<'_>>,
    rolling: &Result<Rolling<'_>, Missing<'_>>,
    exact_results: &ExactResults,
    files: &mut Vec<PathBuf>,
    missing: &mut Vec<String>,
) -> Vec<PathBuf> {
    let mut data_files = Vec::new();
    let mut save = |r, what: &str, missing: &mut Vec<String>| save(files, missing, r, what);
    save(fig05(out_dir, main), "fig05", missing);
    save(fig06(out_dir, variants), "fig06", missing);
    save(fig07(out_dir, variants), "fig07", missing);
    match &main.curve {
        Ok(c) => {
            save(
                fig08(out_dir, c, &opts.tyre, fits.as_ref().ok().map(|f| &f.0)),
                "fig08",
                missing,
            );
        }
        Err(e) => missing.push(format!("fig08: contact curve: {e}")),
    }
    match fig09(out_dir, variants, fits, opts, exact_results.window.as_ref()) {
        Ok((figure, csv)) => {
            save(figure, "fig09", missing);
            data_files.push(csv);
        }
        Err(e) => missing.push(format!("fig09: {e}")),
    }
    match exact_results.write_csv(out_dir) {
        Ok(Some(path)) => data_files.push(path),
        Ok(None) => {}
        Err(e) => missing.push(format!("model_vs_exact.csv: {e}")),
    }
    let contact_length = rolling
        .as_ref()
        .map(|r| r.statics.contact_length)
        .unwrap_or(opts.tyre.contact_length);
    save(fig12(out_dir, main, contact_length), "fig12", missing);
    if let Ok(r) = rolling {
        let s = &r.statics;
        save(
            figures::fig11_static(
                out_dir,
                &StaticData {
                    x: s.x.clone(),
                    pressure: s.pressure.clone(),
                    static_envelope: s.static_envelope.clone(),
                    k_static: s.k_static.clone(),
                    k_dynamic: s.k_dynamic.clone(),
                    w: Some(s.w.clone()),
                },
            ),
            "fig11",
            missing,
        );
        match (&r.result, &r.tracks) {
            (Some(res), Some(tr)) => {
                force_figures(out_dir, opts, r, res, tr, files, missing);
            }
            _ => missing.push(format!(
                "fig13 and the force figures: {}",
                r.rolling_error
                    .map_or_else(|| "no rolling result".to_string(), ToString::to_string)
            )),
        }
        if let Err(e) = &r.dynamics {
            missing.push(format!("belt dynamics: {e}"));
        }
    }

    data_files
}

/// The headline numbers of the run, `report.json`, under the names of `rolling --json`:
/// `static` (`load`, `contact_length`, `approach`, `peak_pressure`, `mean_pressure`,
/// `force_factor`, `params.static_contact_stiffness`), `forces` (`dt`, `steps`, `mean`,
/// `mean_over_load`, `rms`, `long_wave_rms`, `k_d0`, `k_l`, `road_law`), `dynamics` (`mean`,
/// `rms`, `steps`), the curve's `secant_stiffness` and `operating_displacement` at the
/// operating pressure; a stage that did not complete is `null`.
fn numbers_json(run: &ChainRun, opts: &ReportOptions) -> serde_json::Value {
    use serde_json::json;
    let prepared = run.prepared.done();
    let force = run.force.done();
    let statics = prepared.map(|p| {
        let s = &p.statics;
        json!({
            "load": s.load,
            "contact_length": s.contact_length,
            "approach": s.approach,
            "peak_pressure": s.peak_pressure,
            "mean_pressure": s.mean_pressure,
            "force_factor": force.map(|f| f.force_factor),
            "params": { "static_contact_stiffness": p.params.static_contact_stiffness },
        })
    });
    let forces = force.map(|f| {
        let r = &f.result;
        json!({
            "dt": r.forces.dt,
            "steps": r.forces.total.len(),
            "mean": r.forces.mean,
            "mean_over_load": r.forces.mean / r.statics.load,
            "rms": r.forces.rms,
            "long_wave_rms": r.forces.long_wave_mean_rms.1,
            "k_d0": r.k_d0,
            "k_l": r.k_l,
            "road_law": opts.road_law.to_string(),
        })
    });
    let dynamics = run.dynamics.done().map(|d| {
        let (mean, rms) = d.result.mean_rms();
        json!({ "mean": mean, "rms": rms, "steps": d.result.steps })
    });
    let operating = run
        .road
        .curve
        .done()
        .and_then(|c| c.displacement_at_pressure(opts.operating_pressure).ok());
    json!({
        "input": run.input,
        "static": statics,
        "forces": forces,
        "dynamics": dynamics,
        "secant_stiffness": run.secant.done(),
        "operating_displacement": operating,
    })
}

/// The strip variants of the report: single, triple and full of a surface's centre strip
/// (the chain's `road` is the one of [`ReportOptions::strip`]), or the one profile; and the
/// index of the chain's.
fn strip_variants(
    input: &LoadedInput,
    opts: &ReportOptions,
    road: &chain::Road,
) -> anyhow::Result<(Vec<Variant>, usize)> {
    let d_strip = opts.tyre.strip_width;
    // The other strip variants of a surface, for the figures.
    let is_surface = matches!(input.data, SurfaceData::Surface(_));
    let variant_list: Vec<StripVariant> = if is_surface {
        vec![
            StripVariant::Single,
            StripVariant::Triple,
            StripVariant::Full,
        ]
    } else {
        vec![opts.strip]
    };
    let mut variants = Vec::new();
    for v in &variant_list {
        let name = if is_surface {
            v.to_string()
        } else {
            "profile".to_string()
        };
        if *v == opts.strip {
            variants.push(Variant {
                name,
                profile: road.profile.clone(),
                decomposition: road.decomposition.clone(),
                curve: road.curve.as_result().cloned().map_err(|e| e.to_string()),
            });
            continue;
        }
        let profile = input.road_profile(*v, d_strip)?;
        let decomposition = decompose(&profile, &opts.envelope)
            .with_context(|| format!("{}: envelope decomposition", input.name))?;
        let curve = contact_curve(&decomposition.levels, &opts.tyre).map_err(|e| e.to_string());
        variants.push(Variant {
            name,
            profile,
            decomposition,
            curve,
        });
    }
    let main_idx = variant_list
        .iter()
        .position(|v| *v == opts.strip)
        .unwrap_or(0);
    Ok((variants, main_idx))
}

/// The laws against the exact contact ([`exact`]): the window of an areal input (`None`
/// for a profile or when not asked for) and the seeded gradings.
struct ExactResults {
    window: Option<Result<exact::WindowComparison, String>>,
    gradings: Vec<Result<exact::GradingComparison, String>>,
}

/// Runs the comparisons of [`ReportOptions::exact`].
fn exact_comparisons(
    input: &LoadedInput,
    opts: &ReportOptions,
    timings: &mut Vec<(String, f64)>,
) -> ExactResults {
    let Some(eo) = &opts.exact else {
        return ExactResults {
            window: None,
            gradings: Vec::new(),
        };
    };
    let t = Instant::now();
    let window = match &input.data {
        SurfaceData::Surface(s) => {
            let w = exact::window_comparison(s, eo, &opts.envelope, &opts.tyre);
            timings.push((
                "exact contact of the surface window".into(),
                t.elapsed().as_secs_f64(),
            ));
            Some(w)
        }
        SurfaceData::Profile(_) => None,
    };
    let t = Instant::now();
    let gradings = exact::grading_comparisons(eo, &opts.envelope, &opts.tyre);
    if !eo.gradings.is_empty() {
        timings.push((
            "exact contact of the stone gradings".into(),
            t.elapsed().as_secs_f64(),
        ));
    }
    ExactResults { window, gradings }
}

impl ExactResults {
    /// Writes `model_vs_exact.csv` when there is a comparison.
    fn write_csv(&self, dir: &Path) -> std::io::Result<Option<PathBuf>> {
        let window = self.window.as_ref().and_then(|w| w.as_ref().ok());
        let gradings: Vec<&exact::GradingComparison> = self
            .gradings
            .iter()
            .filter_map(|g| g.as_ref().ok())
            .collect();
        if window.is_none() && gradings.is_empty() {
            return Ok(None);
        }
        exact::write_csv(dir, window, &gradings).map(Some)
    }

    /// The section "Pressure laws against the exact contact".
    fn section(
        &self,
        d: &mut Doc,
        opts: &ReportOptions,
        rolling: &Result<Rolling<'_>, Missing<'_>>,
    ) {
        let Some(eo) = &opts.exact else {
            return;
        };
        d.h(2, "Pressure laws against the exact contact");
        d.p("The mean displacement of each pressure law against the approach of the exact elastic contact of the tread (a flat half-space) on the rigid road (docs/method.md, sections 10 and 12); the rows are in model_vs_exact.csv.");
        if let Some(w) = &self.window {
            exact::window_section(d, w);
        }
        if !self.gradings.is_empty() {
            let force = rolling.as_ref().ok().and_then(|r| {
                r.result.as_ref().map(|res| exact::ForceBalance {
                    mean_force: res.forces.mean,
                    load: r.statics.load,
                })
            });
            exact::grading_section(d, eo, &self.gradings, force, &opts.road_law.to_string());
        }
    }
}

/// Fig. 9 (the paper's curves of the variants, the eq. 15 fit of the main one, the default
/// law and the exact contact of a surface's window) and its data, `fig09_pressure.csv`.
#[allow(clippy::type_complexity)]
fn fig09(
    dir: &Path,
    variants: &[Variant],
    fits: &Result<(Eq13Fit, Eq15Fit), Missing<'_>>,
    opts: &ReportOptions,
    window: Option<&Result<exact::WindowComparison, String>>,
) -> Result<(Result<(PathBuf, PathBuf), plot::PlotError>, PathBuf), String> {
    let curves: Vec<(String, Vec<f64>, Vec<f64>)> = variants
        .iter()
        .filter_map(|v| v.curve.as_ref().ok().map(|c| (v, c)))
        .map(|(v, c)| {
            (
                format!("{} strip profile", v.name),
                c.levels.iter().map(|l| l.displacement).collect(),
                c.levels.iter().map(|l| l.pressure).collect(),
            )
        })
        .collect();
    if curves.is_empty() {
        return Err("no contact curve".into());
    }
    let fit15 = fits.as_ref().ok().map(|f| {
        let pmax = f.1.p_sat;
        let ps: Vec<f64> = (0..=80)
            .map(|k| pmax * 10f64.powf(-4.0 + 4.0 * k as f64 / 80.0))
            .collect();
        let ws: Vec<f64> = ps.iter().map(|&p| f.1.displacement(p)).collect();
        (ws, ps)
    });
    let mut references: Vec<figures::ReferenceCurve> = Vec::new();
    if let Some(Ok(w)) = window {
        let side = format!(
            "{:.0} x {:.0} mm window",
            w.exact.nx as f64 * w.exact.dx * 1e3,
            w.exact.ny as f64 * w.exact.dy * 1e3
        );
        if let Some(law) = w.default_law().filter(|l| l.error.is_none()) {
            // The law's fine grid thinned to about 100 points, from the first positive one.
            let pts: Vec<_> = law.points.iter().filter(|p| p.pressure > 0.0).collect();
            let step = (pts.len() / 100).max(1);
            let pts: Vec<_> = pts.into_iter().step_by(step).collect();
            references.push((
                format!("default law: full strips of the {side}"),
                pts.iter().map(|p| p.displacement).collect(),
                pts.iter().map(|p| p.pressure).collect(),
                plot::Style::Dashed(2),
            ));
        }
        references.push((
            format!("exact contact: {side}"),
            w.exact.points.iter().map(|p| p.approach).collect(),
            w.exact.points.iter().map(|p| p.pressure).collect(),
            plot::Style::Points(4),
        ));
    }
    let mut data = curves.clone();
    if let Some((w, p)) = &fit15 {
        data.push(("eq. 15 fit".into(), w.clone(), p.clone()));
    }
    data.extend(
        references
            .iter()
            .map(|(n, w, p, _)| (n.clone(), w.clone(), p.clone())),
    );
    let csv = dir.join("fig09_pressure.csv");
    exact::write_series_csv(&csv, "displacement_m", "pressure_pa", &data)
        .map_err(|e| format!("writing {}: {e}", csv.display()))?;
    let figure = figures::fig09_pressure(
        dir,
        &curves,
        opts.operating_pressure,
        fit15.as_ref().map(|(w, p)| (w.as_slice(), p.as_slice())),
        &references,
    );
    Ok((figure, csv))
}

pub use crate::chain::coarsen_max;

/// Levels of fig. 5: those whose search length is nearest 51.2, 12.8, 3.2 and 0.8 mm.
fn fig05_levels(d: &Decomposition) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    for target in [0.0512, 0.0128, 0.0032, 0.0008] {
        if let Some(l) = d.levels.iter().min_by(|a, b| {
            (a.search_length / target)
                .ln()
                .abs()
                .total_cmp(&(b.search_length / target).ln().abs())
        }) {
            if !out.contains(&l.n) {
                out.push(l.n);
            }
        }
    }
    out
}

/// A stretch of `length` metres from the middle of a profile of `samples`: (start, count).
fn middle_stretch(samples: usize, dx: f64, length: f64) -> (usize, usize) {
    let n = ((length / dx).round() as usize).clamp(1, samples);
    ((samples - n) / 2, n)
}

fn fig05(dir: &Path, v: &Variant) -> Result<(PathBuf, PathBuf), plot::PlotError> {
    let d = &v.decomposition;
    let (start, n) = middle_stretch(d.samples, d.dx, 0.1);
    let lines: Vec<EnvelopeLine> = fig05_levels(d)
        .into_iter()
        .map(|lv| EnvelopeLine {
            n: lv,
            q: d.levels[lv].q,
            w: d.envelope(lv)[start..start + n].to_vec(),
        })
        .collect();
    figures::fig05_envelopes(dir, d.dx, start, &d.z[start..start + n], &lines)
}

fn fig06(dir: &Path, variants: &[Variant]) -> Result<(PathBuf, PathBuf), plot::PlotError> {
    let p0 = &variants[0].profile;
    let (start, n) = middle_stretch(p0.len(), p0.dx, 0.1);
    // Highest first, so the lower lines are drawn on top.
    let strips: Vec<(String, Vec<f64>)> = variants
        .iter()
        .rev()
        .map(|v| {
            (
                format!("{} strip profile", v.name),
                v.profile.z[start..(start + n).min(v.profile.len())].to_vec(),
            )
        })
        .collect();
    figures::fig06_strips(dir, p0.dx, start as f64 * p0.dx, &strips)
}

fn fig07(dir: &Path, variants: &[Variant]) -> Result<(PathBuf, PathBuf), plot::PlotError> {
    let stats: Vec<LevelStats> = variants
        .iter()
        .map(|v| {
            let l = &v.decomposition.levels;
            LevelStats {
                name: v.name.clone(),
                n: l.iter().map(|l| l.n).collect(),
                mean_envelope: l.iter().map(|l| l.mean_envelope).collect(),
                step: l.iter().map(|l| l.step).collect(),
                contact_diameter: l.iter().map(|l| l.contact_diameter).collect(),
                mean_interval: l.iter().map(|l| l.mean_interval).collect(),
            }
        })
        .collect();
    figures::fig07_levels(dir, &stats)
}

fn fig08(
    dir: &Path,
    c: &ContactCurve,
    tyre: &TyreParams,
    fit: Option<&Eq13Fit>,
) -> Result<(PathBuf, PathBuf), plot::PlotError> {
    let l = &c.levels;
    let fit_line = fit.map(|f| {
        let wmin = l
            .iter()
            .map(|l| l.displacement)
            .filter(|w| *w > 0.0)
            .fold(f64::INFINITY, f64::min);
        let wmin = if wmin.is_finite() {
            wmin
        } else {
            f.w_sat * 1e-3
        };
        let ws: Vec<f64> = (0..=100)
            .map(|k| wmin * (f.w_sat * 0.98 / wmin).powf(k as f64 / 100.0))
            .collect();
        let ks = ws.iter().map(|&w| f.eval(w)).collect();
        (ws, ks)
    });
    figures::fig08_stiffness(
        dir,
        &StiffnessData {
            displacement: l.iter().map(|l| l.displacement).collect(),
            k_indentation: l.iter().map(|l| l.k_indentation).collect(),
            k_tension_shear: l.iter().map(|l| l.k_tension_shear).collect(),
            k_bending: l.iter().map(|l| l.k_bending).collect(),
            k_total: l.iter().map(|l| l.k_total).collect(),
            tread: tyre.tread_stiffness(),
            fit: fit_line,
        },
    )
}

fn fig12(
    dir: &Path,
    v: &Variant,
    contact_length: f64,
) -> Result<(PathBuf, PathBuf), plot::PlotError> {
    let d = &v.decomposition;
    let lw = long_wave(d, contact_length);
    let (start, n) = middle_stretch(d.samples, d.dx, 0.4);
    let centre = (start as f64 + n as f64 / 2.0) * d.dx;
    figures::fig12_long_wave(
        dir,
        d.dx,
        start as f64 * d.dx,
        &d.z[start..start + n],
        &lw.w_l[start..start + n],
        centre,
        contact_length,
        lw.level,
    )
}

fn fig13(dir: &Path, r: &RollingResult, t: &Tracks) -> Result<(PathBuf, PathBuf), plot::PlotError> {
    // The instant: half-way through the pass, track 0.
    let steps = r.forces.total.len();
    let k = steps / 2;
    let w = &t.w_nl[t.profile_of[0]];
    let start = t.shifts[0] + k;
    let w_nl: Vec<f64> = (0..r.patch_x.len())
        .map(|i| w[(start + i) % w.len()])
        .collect();
    figures::fig13_penetration(
        dir,
        &r.patch_x,
        &w_nl,
        &r.patch_static_envelope,
        k as f64 * r.forces.dt,
    )
}

fn g(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-2 && v.abs() < 1e5 {
        // four significant digits
        let prec = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.prec$}")
    } else {
        format!("{v:.4e}")
    }
}

fn mm(v: f64) -> String {
    format!("{:.4}", v * 1e3)
}

fn pct(ours: f64, paper: f64) -> String {
    format!("{:+.0} %", (ours / paper - 1.0) * 100.0)
}

#[allow(clippy::too_many_arguments)]
/// One row of the comparison with the paper: quantity, this project's value, the paper's,
/// unit, why they differ, and the scale of the shown values.
type PaperRow<'a> = dyn FnMut(&str, Option<f64>, f64, &str, &str, f64) + 'a;

/// What the sections of the report read.
struct ReportInput<'a> {
    input: &'a LoadedInput,
    opts: &'a ReportOptions,
    variants: &'a [Variant],
    main: &'a Variant,
    fits: &'a Result<(Eq13Fit, Eq15Fit), Missing<'a>>,
    secant: &'a Result<f64, Missing<'a>>,
    rolling: &'a Result<Rolling<'a>, Missing<'a>>,
    exact_results: &'a ExactResults,
    files: &'a [PathBuf],
    missing: &'a [String],
}

/// The report: one section after another.
fn write_report(r: &ReportInput<'_>) -> Doc {
    let mut d = Doc::default();
    r.intro(&mut d);
    r.parameters(&mut d);
    r.levels(&mut d);
    r.operating_point(&mut d);
    r.statics_and_forces(&mut d);
    r.paper_comparison(&mut d);
    r.figures(&mut d);
    d
}

impl ReportInput<'_> {
    /// Whether a figure of this stem was written.
    fn has(&self, stem: &str) -> bool {
        self.files
            .iter()
            .any(|f| f.file_stem().is_some_and(|s| s == stem))
    }

    /// The title and what the input is.
    fn intro(&self, d: &mut Doc) {
        let Self {
            input,
            opts,
            variants,
            main,
            ..
        } = *self;
        d.h(1, "tyre-contact report");
        d.p(format!(
            "Input: {} — {}. Pinnington's particle-envelope method, as read in docs/method.md, run end to end by `tyre-contact report`.",
            input.name,
            input.describe()
        ));
        if variants.len() == 1 {
            d.p(
                "The input is a single profile: it is analysed as it is (no strip variants), and its one curve stands for the strip profile; the forces use it on every track with seeded random shifts (eq. 24b).",
            );
        } else {
            d.p(format!(
                "The input is a surface: the single, triple and full strip profiles of its centre strip (width D = {} m) are analysed; the {} variant feeds the static solution, and the adjacent {} strip profiles across the tyre width are the tracks of the force evaluation.",
                opts.tyre.strip_width, main.name, main.name
            ));
        }
    }

    /// The section "Parameters".
    fn parameters(&self, d: &mut Doc) {
        let Self { opts, .. } = *self;
        d.h(2, "Parameters");
        let t = &opts.tyre;
        d.table(
            &["parameter", "value", "unit"],
            vec![
                vec!["Young's modulus E".into(), g(t.youngs_modulus), "Pa".into()],
                vec!["Poisson ratio nu".into(), g(t.poisson_ratio), "-".into()],
                vec!["belt tension N_x".into(), g(t.tension), "N/m".into()],
                vec!["belt shear S_x".into(), g(t.shear), "N/m".into()],
                vec!["bending stiffness B_x".into(), g(t.bending), "N m".into()],
                vec![
                    "tread depth h (E/h)".into(),
                    format!("{} ({})", g(t.tread_depth), g(t.tread_stiffness())),
                    "m (N/m^3)".into(),
                ],
                vec!["belt mass M".into(), g(t.mass_per_area), "kg/m^2".into()],
                vec![
                    "sidewall stiffness K_w".into(),
                    g(t.sidewall_stiffness),
                    "N/m^3".into(),
                ],
                vec!["belt width b".into(), g(t.width), "m".into()],
                vec!["tyre radius a".into(), g(t.radius), "m".into()],
                vec![
                    "tyre stiffness K_tyre".into(),
                    g(t.tyre_stiffness),
                    "N/m".into(),
                ],
                vec!["strip width D".into(), g(t.strip_width), "m".into()],
                vec![
                    "operating pressure p_s0".into(),
                    g(opts.operating_pressure),
                    "Pa".into(),
                ],
                vec!["wheel load".into(), g(opts.load), "N".into()],
                vec![
                    "road law of the rolling model (consistent: the force pass's own law; table: computed levels; fit: eq. 15 and 13)".into(),
                    opts.road_law.to_string(),
                    "-".into(),
                ],
                vec![
                    "speed c_r".into(),
                    format!("{} ({:.0} km/h)", g(opts.speed), opts.speed * 3.6),
                    "m/s".into(),
                ],
                vec![
                    "force pass duration".into(),
                    opts.duration
                        .map_or_else(|| "one pass over the road".to_string(), g),
                    "s".into(),
                ],
                vec![
                    "coarsest road spacing of the force pass (bin maximum)".into(),
                    mm(opts.force_dx),
                    "mm".into(),
                ],
                vec![
                    "belt dynamics: duration, coarsest road spacing / belt grid".into(),
                    match opts.dynamics_duration {
                        Some(t) => format!("{} s, {} mm", g(t), mm(opts.dynamics_dx)),
                        None => "not run".into(),
                    },
                    "-".into(),
                ],
                vec![
                    "envelope levels".into(),
                    format!(
                        "{:?}, detrend {}",
                        opts.envelope.levels, opts.envelope.detrend
                    ),
                    "-".into(),
                ],
            ],
        );
    }

    /// The section "Per-level results".
    fn levels(&self, d: &mut Doc) {
        let Self { variants, .. } = *self;
        d.h(2, "Per-level results");
        for v in variants {
            d.h(
                3,
                format!(
                    "{} ({} samples at dx = {} mm)",
                    v.name,
                    v.decomposition.samples,
                    mm(v.decomposition.dx)
                ),
            );
            match &v.curve {
                Ok(c) => {
                    let rows = v
                        .decomposition
                        .levels
                        .iter()
                        .zip(&c.levels)
                        .map(|(l, k)| {
                            vec![
                                l.n.to_string(),
                                mm(l.search_length),
                                l.peaks.to_string(),
                                mm(l.mean_envelope),
                                mm(l.step),
                                mm(l.displacement),
                                l.contacts.to_string(),
                                mm(l.contact_diameter),
                                mm(l.mean_interval),
                                g(k.k_indentation),
                                g(k.k_tension_shear),
                                g(k.k_bending),
                                g(k.k_total),
                                g(k.pressure),
                            ]
                        })
                        .collect();
                    d.table(
                        &[
                            "n",
                            "L_sn (mm)",
                            "peaks",
                            "mean env. (mm)",
                            "W_n (mm)",
                            "disp. (mm)",
                            "contacts",
                            "d_n (mm)",
                            "L_n (mm)",
                            "K_i (N/m^3)",
                            "K_ts (N/m^3)",
                            "K_b (N/m^3)",
                            "K_n (N/m^3)",
                            "p_n (Pa)",
                        ],
                        rows,
                    );
                }
                Err(e) => d.p(format!("Contact curve not computed: {e}")),
            }
        }
    }

    /// The section "Operating point and fits".
    fn operating_point(&self, d: &mut Doc) {
        let Self {
            opts,
            variants,
            main,
            fits,
            secant,
            ..
        } = *self;
        d.h(2, "Operating point and fits");
        let mut rows = Vec::new();
        for v in variants {
            rows.push(vec![
                v.name.clone(),
                match v.operating(opts.operating_pressure) {
                    Ok(w) => mm(w),
                    Err(e) => format!("not reached: {e}"),
                },
                match &v.curve {
                    Ok(c) => g(c.max_pressure()),
                    Err(_) => "-".into(),
                },
            ]);
        }
        d.table(
            &[
                "strip profile",
                "displacement at p_s0 (mm)",
                "largest pressure of the curve (Pa)",
            ],
            rows,
        );
        match secant {
            Ok(k) => d.p(format!(
                "Secant stiffness of the {} curve at p_s0 = {} Pa: K_s0 = {} N/m^3 (the static solution's road stiffness).",
                main.name,
                g(opts.operating_pressure),
                g(*k)
            )),
            Err(e) => d.p(format!("Secant stiffness at the operating pressure not available: {e}")),
        }
        match fits {
            Ok((a, b)) => d.table(
                &[
                    "fit",
                    "C1",
                    "C2",
                    "w_sat (mm)",
                    "p_sat (Pa)",
                    "RMS log10 residual",
                ],
                vec![
                    vec![
                        "eq. 13 (K_d, N/m^3)".into(),
                        g(a.c1),
                        g(a.c2),
                        mm(a.w_sat),
                        "-".into(),
                        format!("{:.3}", a.residual),
                    ],
                    vec![
                        "eq. 15 (w / w_sat)".into(),
                        g(b.c1),
                        g(b.c2),
                        mm(b.w_sat),
                        g(b.p_sat),
                        format!("{:.3}", b.residual),
                    ],
                ],
            ),
            Err(e) => d.p(format!("Fits not computed: {e}")),
        }
    }

    /// The sections "Static solution and forces" and "Pressure laws against the exact contact".
    fn statics_and_forces(&self, d: &mut Doc) {
        let Self {
            opts,
            rolling,
            exact_results,
            ..
        } = *self;
        d.h(2, "Static solution and forces");
        match rolling {
            Ok(r) => {
                let s = &r.statics;
                let mut rows = vec![
                    vec![
                        "wheel load b * integral(p dx)".into(),
                        g(s.load),
                        "N".into(),
                    ],
                    vec!["contact length".into(), mm(s.contact_length), "mm".into()],
                    vec!["approach delta".into(), mm(s.approach), "mm".into()],
                    vec!["peak pressure".into(), g(s.peak_pressure), "Pa".into()],
                    vec!["mean pressure".into(), g(s.mean_pressure), "Pa".into()],
                    vec![
                        format!("K_s0 of the belt (road law {})", opts.road_law),
                        g(r.k_s0),
                        "N/m^3".into(),
                    ],
                    vec![
                        "tread-road stiffness K_t".into(),
                        g(s.contact_stiffness),
                        "N/m^3".into(),
                    ],
                    vec![
                        "effective tension N'".into(),
                        g(s.effective_tension),
                        "N/m".into(),
                    ],
                ];
                if let Some(res) = &r.result {
                    self.force_rows(r, res, &mut rows);
                } else if let Some(e) = &r.rolling_error {
                    d.p(format!("Forces not computed: {e}"));
                }
                match &r.dynamics {
                    Ok(dy) => {
                        let n = dy.force.len().max(1) as f64;
                        let mean = dy.force.iter().sum::<f64>() / n;
                        let rms =
                            (dy.force.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / n).sqrt();
                        rows.push(vec![
                            "belt dynamics (eq. 24a, linear): force mean, RMS".into(),
                            format!("{}, {} over {} steps", g(mean), g(rms), dy.steps),
                            "N".into(),
                        ]);
                    }
                    Err(e) => d.p(format!("Belt dynamics: {e}")),
                }
                d.table(&["quantity", "value", "unit"], rows);
                if r.result.is_some() {
                    d.p(
                        "Why the mean short-wave force exceeds the wheel load: over whole passes the force pass equals E* dx sum_q sum_i g_q(w_s(x_i)), g_q(w) the mean penetration of track q pressed to depth w (the time-stepped mean matches this identity to 1e-9 in the tests), i.e. the belt width times the integral of the pressure law that eq. 22 implies, p22(w) = (E*/D) mean_q g_q(w). That law is not eq. 14's: each strip of width D counts its contacts once across, as if they stood D apart, where eq. 10a spaces them L_n apart both ways, and eq. 22 spends the whole static envelope in the rubber where eq. 12 shares it with the belt. The row p22(w_op) / p_s0 gives the factor between the two halves of the method at the operating displacement.",
                    );
                }
            }
            Err(e) => d.p(format!("Not computed: {e}")),
        }

        exact_results.section(d, opts, rolling);
    }

    /// The rows of the force pass `res` of `r`: K_d0, K_L, the tracks, the steps, the mean
    /// and RMS force and the whole-pass identity of eq. 22's pressure law.
    fn force_rows(&self, r: &Rolling<'_>, res: &RollingResult, rows: &mut Vec<Vec<String>>) {
        let Self { opts, main, .. } = *self;
        let s = r.statics;
        let f = &res.forces;
        rows.extend([
            vec![
                format!("K_d0 (road law {} at the mean pressure)", opts.road_law),
                g(res.k_d0),
                "N/m^3".into(),
            ],
            vec!["K_L = b L_s K_d0".into(), g(res.k_l), "N/m".into()],
            vec!["tracks".into(), res.shifts.len().to_string(), "-".into()],
            vec![
                "road spacing of the tracks".into(),
                r.tracks.as_ref().map(|t| mm(t.dx)).unwrap_or_default(),
                "mm".into(),
            ],
            vec!["time step dt".into(), g(f.dt), "s".into()],
            vec!["steps".into(), f.total.len().to_string(), "-".into()],
            vec!["mean total short-wave force".into(), g(f.mean), "N".into()],
            vec!["RMS about the mean".into(), g(f.rms), "N".into()],
            vec![
                "mean force / wheel load".into(),
                format!("{:.3}", f.mean / s.load),
                "-".into(),
            ],
            vec![
                "F_L mean, RMS".into(),
                format!(
                    "{}, {}",
                    g(f.long_wave_mean_rms.0),
                    g(f.long_wave_mean_rms.1)
                ),
                "N".into(),
            ],
        ]);
        // The mean force and the load: eq. 22 carries the static envelope by its own
        // pressure law p22(w) = (E*/D) mean_q g_q(w); the consistent road law is that
        // law, eq. 14's table (the paper's construction) is softer.
        if let Some(t) = &r.tracks {
            let e_star = opts.tyre.e_star();
            let whole =
                tyre_fd::forces::full_pass_mean_force(t, &res.patch_static_envelope, e_star);
            rows.push(vec![
                "whole-pass mean force E* dx sum_q sum_i g_q(w_s(x_i))".into(),
                g(whole),
                "N".into(),
            ]);
            rows.push(vec![
                format!(
                    "whole-pass mean force / wheel load (road law {})",
                    opts.road_law
                ),
                format!("{:.4}", whole / s.load),
                "-".into(),
            ]);
            if let Ok(w_op) = main.operating(opts.operating_pressure) {
                let p22 =
                    tyre_fd::forces::penetration_pressure(t, w_op, e_star, opts.tyre.strip_width);
                rows.push(vec![
                    "eq. 22 law over eq. 14 law at the operating displacement, p22(w_op) / p_s0"
                        .into(),
                    format!("{:.3}", p22 / opts.operating_pressure),
                    "-".into(),
                ]);
            }
        }
        if let Some(b) = f.dominant_band() {
            rows.push(vec![
                "dominant band".into(),
                format!("{:.0} Hz, {:.1} dB re 1 N", b.centre, b.level_db),
                "-".into(),
            ]);
        }
    }

    /// The section "Comparison with the paper".
    fn paper_comparison(&self, d: &mut Doc) {
        let Self {
            opts,
            main,
            secant,
            rolling,
            ..
        } = *self;
        d.h(2, "Comparison with the paper");
        d.p(
            "The paper's road (the B56 near Düren) is not available, so the surface differs: the numbers below are not expected to agree, and the differences say how this surface and the paper's differ, not whether the method is right. The tyre values are the paper's inputs (not fitted).",
        );
        let mut rows: Vec<Vec<String>> = Vec::new();
        let mut row =
            |q: &str, ours: Option<f64>, paper: f64, unit: &str, why: &str, scale: f64| {
                rows.push(vec![
                    q.to_string(),
                    ours.map(|v| g(v * scale))
                        .unwrap_or_else(|| "not computed".into()),
                    g(paper * scale),
                    ours.map(|v| pct(v, paper)).unwrap_or_else(|| "-".into()),
                    unit.to_string(),
                    why.to_string(),
                ]);
            };
        let statics = rolling.as_ref().ok().map(|r| &r.statics);
        let res = rolling.as_ref().ok().and_then(|r| r.result.as_ref());
        row(
            "contact length L_s",
            statics.map(|s| s.contact_length),
            paper::CONTACT_LENGTH,
            "m",
            "An output of the contact solution here (active set), set to 0.1 m in the paper; it depends on K_s0 of this road and on the belt parameters docs/method.md estimates.",
            1.0,
        );
        row(
            "belt width b",
            Some(opts.tyre.width),
            paper::BELT_WIDTH,
            "m",
            "An input, the paper's value.",
            1.0,
        );
        row(
            "wheel load",
            statics.map(|s| s.load),
            paper::LOAD,
            "N",
            "The load case is the paper's; the solver meets it to 1e-6 relative.",
            1.0,
        );
        row(
            "mean static pressure p_s0",
            statics.map(|s| s.mean_pressure),
            paper::MEAN_PRESSURE,
            "Pa",
            "The paper quotes 1.8e5 to 2e5 Pa (1.9e5 used here); load over b L_s, so it follows the contact length.",
            1.0,
        );
        row(
            "K_s0 (secant at p_s0)",
            secant.as_ref().ok().copied(),
            paper::STATIC_CONTACT_STIFFNESS,
            "N/m^3",
            "The secant stiffness of this surface's curve: a surface with more or blunter contacts at p_s0 is stiffer.",
            1.0,
        );
        let kd_why = match opts.road_law {
            RoadLawKind::Consistent => {
                "The tangent of the law the force pass implies on its tracks, (E*/D) times the mean bearing fraction, at the static envelope of the mean pressure (road law: consistent)."
            }
            RoadLawKind::Table => {
                "The tangent stiffness K_n of this surface's own levels at its static envelope of the mean pressure (road law: table)."
            }
            RoadLawKind::Fit => {
                "Eq. 13 fitted to this surface's K_n, evaluated at its own static envelope (road law: fit); the fixed exponents follow the curve loosely."
            }
        };
        row(
            "K_d0",
            res.map(|r| r.k_d0),
            paper::DYNAMIC_CONTACT_STIFFNESS,
            "N/m^3",
            kd_why,
            1.0,
        );
        let k_ratio = res.zip(secant.as_ref().ok()).map(|(r, k)| r.k_d0 / k);
        row(
            "K_d0 / K_s0",
            k_ratio,
            paper::DYNAMIC_CONTACT_STIFFNESS / paper::STATIC_CONTACT_STIFFNESS,
            "-",
            "The paper: K_s0 about a quarter of K_d0 at the operating load. The table law keeps the curve's slope; eq. 13's fit gives a ratio near 1 on real curves (tyre-fd tests/it/road_law.rs).",
            1.0,
        );
        row(
            "w_s0 (displacement at p_s0)",
            main.operating(opts.operating_pressure).ok(),
            paper::OPERATING_DISPLACEMENT,
            "mm",
            "Set by the texture depth and the contact geometry of the surface under the rubber at p_s0.",
            1e3,
        );
        self.paper_curve_rows(&mut row);
        d.table(
            &[
                "quantity",
                "this project",
                "paper",
                "difference",
                "unit",
                "why they differ",
            ],
            rows,
        );
    }

    /// The rows of the comparison with the paper from the curves: `w_sat`, `p_sat` and the
    /// displacement of each strip variant at the operating pressure.
    fn paper_curve_rows(&self, row: &mut PaperRow<'_>) {
        let Self {
            opts,
            variants,
            fits,
            ..
        } = *self;
        let (wsat, psat) = match fits {
            Ok((_, b)) => (Some(b.w_sat), Some(b.p_sat)),
            Err(_) => (None, None),
        };
        row(
            "w_sat",
            wsat,
            paper::SATURATION_DISPLACEMENT,
            "mm",
            "The last level's displacement: the mean depth of this surface below its highest peak envelope.",
            1e3,
        );
        row(
            "p_sat",
            psat,
            paper::SATURATION_PRESSURE,
            "Pa",
            "The last level's pressure: it grows with the contact density of the finest levels, which depend on the sampling dx.",
            1.0,
        );
        let paper_disp = paper::STRIP_DISPLACEMENTS;
        for (name, paper) in paper_disp {
            if variants.len() == 1 && name != "triple" {
                continue;
            }
            let ours = variants
                .iter()
                .find(|v| v.name == name)
                .and_then(|v| v.operating(opts.operating_pressure).ok());
            let ours = if variants.len() == 1 && name == "triple" {
                variants[0].operating(opts.operating_pressure).ok()
            } else {
                ours
            };
            row(
                &if variants.len() == 1 {
                    "displacement at 2e5 Pa, the profile (paper: triple strip)".to_string()
                } else {
                    format!("displacement at 2e5 Pa, {name} strip")
                },
                ours,
                paper,
                "mm",
                if variants.len() == 1 {
                    "A single measured line stands for a strip here (compared with the paper's triple value); the paper's strips are of its own road."
                } else {
                    "Strip profiles of a different surface; the ordering full < triple < single is the method's (more rows give higher peaks)."
                },
                1e3,
            );
        }
    }

    /// The sections "Figures" and "Not produced".
    fn figures(&self, d: &mut Doc) {
        let Self {
            variants,
            exact_results,
            missing,
            ..
        } = *self;
        d.h(2, "Figures");
        let captions = [
            (
                "fig05_envelopes",
                "Fig. 5: a 0.1 m stretch of the profile with the envelopes w_n of four levels; the bars under the profile mark each level's search windows.",
            ),
            (
                "fig06_strips",
                if variants.len() == 1 {
                    "Fig. 6: the input profile over 0.1 m (a single profile: no strip variants)."
                } else {
                    "Fig. 6: single, triple and full strip profiles of the centre strip over 0.1 m."
                },
            ),
            (
                "fig07_levels",
                "Fig. 7: per level n, mean envelope, step W_n, contact diameter d_n and mean interval L_n.",
            ),
            (
                "fig08_stiffness",
                "Fig. 8: stiffness against mean displacement: indentation, tension-shear, bending, combined, the tread blocks E/h and the eq. 13 fit.",
            ),
            (
                "fig09_pressure",
                if exact_results.window.as_ref().is_some_and(|w| w.is_ok()) {
                    "Fig. 9: pressure against mean displacement of the strip variants (the paper's law, eq. 9-14), the operating pressure, the eq. 15 fit, and on the centred window of the exact solution the default law of its full strips and the exact approach (points). The data are in fig09_pressure.csv."
                } else {
                    "Fig. 9: pressure against mean displacement of the strip variants, the operating pressure and the eq. 15 fit. The data are in fig09_pressure.csv."
                },
            ),
            (
                "fig11_static",
                "Fig. 11: normalised static pressure and static envelope, K_s and K_d across the contact patch.",
            ),
            (
                "fig12_long_wave",
                "Fig. 12: the long-wavelength profile w_L through the patch.",
            ),
            (
                "fig13_penetration",
                "Fig. 13: the static envelope pushed into w_NL and the penetration at one instant.",
            ),
            (
                "fig_force_time",
                "Total contact force against time over the force pass (one pass over the road unless a duration is given), with the long-wave force and the belt dynamics.",
            ),
            (
                "fig_force_spectrum",
                "One-third-octave spectrum of the contact force.",
            ),
        ];
        for (stem, cap) in captions {
            if self.has(stem) {
                d.figure(stem, cap);
            }
        }
        if !missing.is_empty() {
            d.h(2, "Not produced");
            d.list(missing.to_vec());
        }
    }
}
