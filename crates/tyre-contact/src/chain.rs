//! The chain of the method, written once: input -> strip profile -> envelope -> contact curve
//! -> `K_s0` -> road law -> static patch -> tracks -> force pass -> belt dynamics.
//!
//! A [`Scenario`] holds everything a run needs (strip variant, tyre, load case, speed, tracks,
//! run length, road law, dynamics options); [`run`] takes it through the stages on a loaded
//! input and returns a [`ChainRun`] of typed [`Stage`] results. `tyre-contact rolling`,
//! `tyre-contact report` and the library user build a scenario and print their part of the
//! run, so the same input and options give the same numbers in every command.
//!
//! The stages:
//!
//! 1. **road**: the analysis profile of the strip variant (`LoadedInput::road_profile`), its
//!    envelope decomposition (eq. 5-11) and contact curve (eq. 9-14); a decomposition that
//!    fails is an error of the run, a curve that fails is [`Stage::Failed`].
//! 2. **fits**: eq. 13 and eq. 15 fitted to the curve.
//! 3. **secant**: the curve's secant stiffness at the operating pressure,
//!    $$ K_{s0} = \frac{p_{s0}}{w(p_{s0})} $$
//!    (eq. 19), the first guess of the belt's `K_s0` unless one is given.
//! 4. **prepared**: the static solution, the tracks of the force pass and the road law
//!    (`tyre_fd::rolling::prepare`, eq. 16-19).
//! 5. **force pass**: the contact forces of the tracks over the [`RunLength`] (eq. 20-22,
//!    24b).
//! 6. **dynamics**: the belt dynamics (eq. 23-24) on the road coarsened to the belt grid,
//!    when asked for.
//!
//! A stage whose input stage did not complete is [`Stage::Skipped`] with the reason.

use std::borrow::Cow;
use std::sync::atomic::AtomicBool;

use contact_mech::{ContactCurve, ContactError, Eq13Fit, Eq15Fit, TyreParams, contact_curve};
use envelope::{Decomposition, EnvelopeParams, decompose};
use indicatif::{ProgressBar, ProgressStyle};
use profile_core::read::SurfaceData;
use profile_core::strip::StripVariant;
use profile_core::{Parallelism, Profile};
use tyre_fd::FdError;
use tyre_fd::dynamics::{DynamicsInput, DynamicsParams, DynamicsResult, DynamicsVariant};
use tyre_fd::forces::full_pass_mean_force;
use tyre_fd::road_law::RoadLawKind;
use tyre_fd::rolling::{
    Prepared, RollingParams, RollingResult, StaticStiffness, planned_steps, prepare, run_on_tracks,
};
use tyre_fd::static_patch::{Grid, LoadCase, PatchModel, StaticParams, StaticSolution};
use tyre_fd::tracks::{TrackSource, Tracks, build_tracks};

use crate::input::LoadedInput;

/// The paper's reference values ([`tyre_fd::paper`]).
pub use tyre_fd::paper;

/// How long the force pass and the belt dynamics run, in time steps of `dx / c_r` on the
/// road spacing `dx` of their tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunLength {
    /// The steps during which the whole patch stays on the measured road: the tracks are
    /// never read across the seam of a profile that is not periodic (`samples - patch`).
    NoWrap,
    /// One whole pass: every road sample passes every patch node once (`samples` steps,
    /// wrapping around). Over a whole pass the mean force of the consistent road law is the
    /// wheel load.
    WholePass,
    /// A simulated time (s), rounded to whole steps.
    Seconds(f64),
    /// A number of steps.
    Steps(usize),
}

impl RunLength {
    /// The number of time steps on tracks of `samples` samples at spacing `dx` under a patch
    /// of `patch` road samples at `speed` (m/s), within the budget `max_steps` of steps
    /// times tracks (one track here; the force pass checks its own count).
    pub fn steps(
        self,
        dx: f64,
        speed: f64,
        samples: usize,
        patch: usize,
        max_steps: u64,
    ) -> Result<usize, FdError> {
        let params = RollingParams {
            statics: StaticParams {
                speed,
                ..StaticParams::default()
            },
            duration: match self {
                Self::Seconds(t) => Some(t),
                _ => None,
            },
            max_steps,
            ..RollingParams::default()
        };
        match self {
            Self::NoWrap => Ok(samples.saturating_sub(patch).max(1)),
            Self::WholePass | Self::Seconds(_) => planned_steps(&params, dx, samples),
            Self::Steps(0) => Err(FdError::InvalidParameter {
                name: "steps",
                value: 0.0,
                reason: "at least one time step is needed",
            }),
            Self::Steps(n) => Ok(n),
        }
    }

    /// The simulated time that holds exactly `steps` steps of `dt` when it is floored to whole
    /// steps, as the belt dynamics count them (half a step beyond the last, so that rounding
    /// of `steps * dt` cannot drop the last one).
    pub fn duration_of(steps: usize, dt: f64) -> f64 {
        (steps as f64 + 0.5) * dt
    }
}

/// The belt dynamics of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicsScenario {
    /// Which belt equation.
    pub variant: DynamicsVariant,
    /// Solver, time step, axle and budget.
    pub params: DynamicsParams,
    /// Coarsest road spacing and belt grid (m); a finer road is coarsened to it by the
    /// maximum over bins ([`coarsen_max`]).
    pub dx: f64,
    /// How long to run; [`RunLength::NoWrap`] and [`RunLength::WholePass`] count the steps
    /// of the dynamics' own (coarser) tracks.
    pub run: RunLength,
    /// Belt displacement probes, metres from the patch centre.
    pub probes: Vec<f64>,
    /// Times of the snapshots of `w(x, y)` (s).
    pub snapshots: Vec<f64>,
}

/// Everything a run of the chain needs (SI units). The defaults are the paper's load case.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The tyre; its `strip_width` is the strip width `D` of the strip profiles.
    pub tyre: TyreParams,
    /// The strip variant of a surface whose curve and strips feed the run.
    pub strip: StripVariant,
    /// Wheel load or approach.
    pub load: LoadCase,
    /// Rolling speed (m/s).
    pub speed: f64,
    /// Operating pressure `p_s0` (Pa) of the secant stiffness.
    pub operating_pressure: f64,
    /// A given `K_s0` (N/m^3) instead of the road law's secant at `p_s0`.
    pub static_contact_stiffness: Option<f64>,
    /// The road law of the rolling model.
    pub road_law: RoadLawKind,
    /// Contact patch found from the pressure, or the paper's fixed patch.
    pub patch: PatchModel,
    /// Grid spacing of the static belt solution (m).
    pub grid_spacing: f64,
    /// Tracks across the tyre; `None`: `floor(b/D)`.
    pub tracks: Option<usize>,
    /// Seed of the shifts of a single profile's tracks.
    pub track_seed: u64,
    /// Coarsest road spacing of the force pass (m); a finer road is coarsened to it by the
    /// maximum over bins ([`coarsen_max`]), which keeps the peak tips that make the contacts
    /// (the cost of the pass grows as `1/dx^2`). `None`: the road's own spacing.
    pub force_dx: Option<f64>,
    /// How long the force pass runs.
    pub run: RunLength,
    /// Envelope decomposition parameters.
    pub envelope: EnvelopeParams,
    /// Budget of time steps times tracks of the force pass.
    pub max_steps: u64,
    /// The belt dynamics; `None` skips them.
    pub dynamics: Option<DynamicsScenario>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            tyre: TyreParams::default(),
            strip: StripVariant::Triple,
            load: LoadCase::Load(paper::LOAD),
            speed: 50.0 / 3.6,
            operating_pressure: contact_mech::DEFAULT_OPERATING_PRESSURE,
            static_contact_stiffness: None,
            road_law: RoadLawKind::Consistent,
            patch: PatchModel::Contact,
            grid_spacing: Grid::default().spacing,
            tracks: None,
            track_seed: 1,
            force_dx: None,
            run: RunLength::WholePass,
            envelope: EnvelopeParams::default(),
            max_steps: tyre_fd::limits::DEFAULT_MAX_STEPS,
            dynamics: None,
        }
    }
}

/// Why a stage of the chain failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ChainError {
    /// The input cannot give the strip profiles or the road profile.
    #[error("{0:#}")]
    Input(anyhow::Error),
    /// The tyre parameters are not physical.
    #[error("tyre parameters: {0}")]
    Tyre(ContactError),
    /// The envelope decomposition of the road profile failed.
    #[error("{input}: envelope decomposition: {source}")]
    Decomposition {
        /// The input's name.
        input: String,
        /// The cause.
        source: envelope::EnvelopeError,
    },
    /// A parameter of the scenario is not physical.
    #[error("{name} = {value}: {reason}")]
    Parameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// More tracks than a surface has strips, or none.
    #[error("--tracks {requested}: {reason}")]
    Tracks {
        /// Tracks asked for.
        requested: usize,
        /// What is wrong.
        reason: String,
    },
    /// The static parameters are refused (speed at or above the wave speed, ...).
    #[error(transparent)]
    Statics(FdError),
    /// The contact curve of the road profile.
    #[error("{input}: contact curve: {source}")]
    Curve {
        /// The input's name.
        input: String,
        /// The cause.
        source: ContactError,
    },
    /// A fit of eq. 13 or eq. 15.
    #[error("fits: {0}")]
    Fits(ContactError),
    /// The secant stiffness of the curve at the operating pressure.
    #[error("{input}: secant stiffness at {pressure} Pa: {source}")]
    Secant {
        /// The input's name.
        input: String,
        /// The operating pressure (Pa).
        pressure: f64,
        /// The cause.
        source: ContactError,
    },
    /// The static solution, the tracks or the road law.
    #[error("{input}: static solution and road law ({law}): {source}")]
    Prepare {
        /// The input's name.
        input: String,
        /// The road law.
        law: RoadLawKind,
        /// The cause.
        source: FdError,
    },
    /// The force pass.
    #[error(transparent)]
    ForcePass(FdError),
    /// The belt dynamics.
    #[error("belt dynamics: {0}")]
    Dynamics(FdError),
}

impl ChainError {
    /// True when the run was refused by its step budget: the options ask for more than the
    /// run allows (an input error of the command, not a missing result).
    pub fn is_over_budget(&self) -> bool {
        matches!(
            self,
            Self::ForcePass(FdError::OverBudget { .. })
                | Self::Dynamics(FdError::OverBudget { .. })
        )
    }
}

/// Why a stage did not run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Skip {
    /// The scenario does not ask for it.
    #[error("not asked for")]
    NotAsked,
    /// A stage it needs did not complete.
    #[error("needs the {0}, which did not complete")]
    Needs(&'static str),
}

/// The result of one stage.
#[derive(Debug)]
pub enum Stage<T> {
    /// Computed.
    Done(T),
    /// Not run, and why.
    Skipped(Skip),
    /// Run, and failed.
    Failed(ChainError),
}

impl<T> Stage<T> {
    /// The value, if computed.
    pub fn done(&self) -> Option<&T> {
        match self {
            Self::Done(v) => Some(v),
            _ => None,
        }
    }

    /// The value, or why there is none (for a command whose output needs it).
    pub fn require(self) -> Result<T, StageMissing> {
        match self {
            Self::Done(v) => Ok(v),
            Self::Skipped(s) => Err(StageMissing::Skipped(s)),
            Self::Failed(e) => Err(StageMissing::Failed(e)),
        }
    }

    /// The value by reference, or why there is none (the stage's own error, borrowed).
    pub fn as_result(&self) -> Result<&T, StageMissing<&ChainError>> {
        match self {
            Self::Done(v) => Ok(v),
            Self::Skipped(s) => Err(StageMissing::Skipped(s.clone())),
            Self::Failed(e) => Err(StageMissing::Failed(e)),
        }
    }

    /// The error of a failed stage.
    pub fn error(&self) -> Option<&ChainError> {
        match self {
            Self::Failed(e) => Some(e),
            _ => None,
        }
    }

    fn of(r: Result<T, ChainError>) -> Self {
        match r {
            Ok(v) => Self::Done(v),
            Err(e) => Self::Failed(e),
        }
    }
}

/// A stage a command needed that did not complete: owned ([`Stage::require`]) or with the
/// error borrowed from the stage ([`Stage::as_result`]).
#[derive(Debug, thiserror::Error)]
pub enum StageMissing<E = ChainError> {
    /// Not run.
    #[error("{0}")]
    Skipped(Skip),
    /// Failed.
    #[error(transparent)]
    Failed(E),
}

/// The road profile of the scenario's strip variant, its decomposition and curve.
#[derive(Debug)]
pub struct Road {
    /// The analysis profile.
    pub profile: Profile,
    /// Its envelope decomposition.
    pub decomposition: Decomposition,
    /// Its contact curve.
    pub curve: Stage<ContactCurve>,
}

/// What the tracks are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackKind {
    /// The central `count` adjacent strip profiles of a surface.
    Strips {
        /// Tracks.
        count: usize,
        /// Their strip variant.
        variant: StripVariant,
    },
    /// `count` copies of the one profile with seeded random shifts (eq. 24b).
    Shifted {
        /// Tracks.
        count: usize,
        /// Seed of the shifts.
        seed: u64,
    },
}

impl std::fmt::Display for TrackKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Strips { count, variant } => {
                write!(f, "{count} adjacent {variant} strip profiles")
            }
            Self::Shifted { count, seed } => write!(
                f,
                "{count} copies of the profile, random shifts (seed {seed})"
            ),
        }
    }
}

/// The force pass: the rolling result on the tracks, and what the law implies.
#[derive(Debug)]
pub struct ForcePass {
    /// The parameters of the run.
    pub params: RollingParams,
    /// The static patch and the forces.
    pub result: RollingResult,
    /// Whole-pass mean of the total short-wave force over the static load, from the law
    /// (`full_pass_mean_force`), without time stepping.
    pub force_factor: f64,
}

/// The belt dynamics and the static solution and tracks that drive them.
#[derive(Debug)]
pub struct Dynamics {
    /// The result.
    pub result: DynamicsResult,
    /// The static solution of the law of the road the belt reads.
    pub statics: StaticSolution,
}

/// A run of the chain.
#[derive(Debug)]
pub struct ChainRun {
    /// The input's name.
    pub input: String,
    /// The road profile, its decomposition and curve.
    pub road: Road,
    /// Eq. 13 and eq. 15 fitted to the curve.
    pub fits: Stage<(Eq13Fit, Eq15Fit)>,
    /// The curve's secant stiffness at the operating pressure (N/m^3).
    pub secant: Stage<f64>,
    /// What the tracks are.
    pub track_kind: TrackKind,
    /// The static solution, the tracks of the force pass and the road law.
    pub prepared: Stage<Prepared>,
    /// The force pass.
    pub force: Stage<ForcePass>,
    /// The belt dynamics.
    pub dynamics: Stage<Dynamics>,
    /// Wall-clock seconds of each stage.
    pub timings: Vec<(String, f64)>,
}

impl ChainRun {
    /// Where `K_s0` of the belt comes from.
    pub fn k_s0_source(&self, scenario: &Scenario) -> String {
        let p = scenario.operating_pressure;
        match (scenario.static_contact_stiffness, scenario.road_law) {
            (Some(_), _) => "given".to_string(),
            (None, RoadLawKind::Consistent) => {
                format!("secant of the consistent road law at {p:.0} Pa")
            }
            (None, _) => format!("secant of the road curve at {p:.0} Pa"),
        }
    }
}

/// How a run reports its progress.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hooks<'a> {
    /// Draw progress bars on stderr for a long force pass and for the dynamics.
    pub progress: bool,
    /// Stops the belt dynamics, keeping what was computed (`None`: never).
    pub cancel: Option<&'a AtomicBool>,
}

/// The profile coarsened by the maximum over bins ([`profile_core::clean::coarsen_max`]).
pub use profile_core::clean::coarsen_max;

/// The default number of tracks, `floor(b/D)`.
pub fn default_tracks(tyre: &TyreParams) -> usize {
    ((tyre.width / tyre.strip_width) + 1e-9).floor().max(1.0) as usize
}

/// `value` when it is finite and positive, else [`ChainError::Parameter`] naming it.
fn positive_finite(name: &'static str, value: f64) -> Result<f64, ChainError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ChainError::Parameter {
            name,
            value,
            reason: "must be positive and finite",
        })
    }
}

/// The static parameters of a scenario (`K_s0` the given one, or the paper's until the
/// curve's secant is known).
fn static_params(s: &Scenario) -> StaticParams {
    StaticParams {
        tyre: s.tyre.clone(),
        speed: s.speed,
        static_contact_stiffness: s
            .static_contact_stiffness
            .unwrap_or(paper::STATIC_CONTACT_STIFFNESS),
        load: s.load,
        patch: s.patch,
        grid: Grid {
            spacing: s.grid_spacing,
            ..Grid::default()
        },
        ..StaticParams::default()
    }
}

/// The road stage: the analysis profile of the scenario's variant, its decomposition and
/// contact curve.
pub fn road(input: &LoadedInput, s: &Scenario) -> Result<Road, ChainError> {
    let profile = input
        .road_profile(s.strip, s.tyre.strip_width)
        .map_err(ChainError::Input)?;
    let decomposition =
        decompose(&profile, &s.envelope).map_err(|source| ChainError::Decomposition {
            input: input.name.clone(),
            source,
        })?;
    let curve = Stage::of(
        contact_curve(&decomposition.levels, &s.tyre).map_err(|source| ChainError::Curve {
            input: input.name.clone(),
            source,
        }),
    );
    Ok(Road {
        profile,
        decomposition,
        curve,
    })
}

/// Runs the chain of `scenario` on `input`.
///
/// Errors (the run cannot start): a parameter that is not physical, tracks the input cannot
/// give, a road profile that cannot be read or decomposed. A later stage that cannot run on
/// these data is a [`Stage::Failed`] of the run.
pub fn run(
    input: &LoadedInput,
    scenario: &Scenario,
    hooks: Hooks<'_>,
) -> Result<ChainRun, ChainError> {
    let s = scenario;
    s.tyre.validate().map_err(ChainError::Tyre)?;
    positive_finite("operating pressure", s.operating_pressure)?;
    positive_finite("speed", s.speed)?;
    if let Some(dx) = s.force_dx {
        positive_finite("force dx", dx)?;
    }
    let statics = static_params(s);
    // Refuse bad parameters (speed at or above the wave speed) before any heavy work.
    statics.validate().map_err(ChainError::Statics)?;
    tyre_fd::limits::check_speed(statics.speed).map_err(ChainError::Statics)?;

    let is_surface = matches!(input.data, SurfaceData::Surface(_));
    let q = s.tracks.unwrap_or_else(|| default_tracks(&s.tyre));
    if q == 0 {
        return Err(ChainError::Tracks {
            requested: 0,
            reason: "at least one track is needed".into(),
        });
    }
    let t0 = std::time::Instant::now();
    let road = road(input, s)?;
    let (strips, track_kind) = track_profiles(input, s, q, &road)?;
    let (fits, secant) = curve_stages(input, s, &road);
    let mut timings = vec![(
        "decomposition and contact curve".to_string(),
        t0.elapsed().as_secs_f64(),
    )];

    let tracks_of = |profiles: &[Profile], contact_length: f64| {
        let source = if is_surface {
            TrackSource::Strips(profiles)
        } else {
            TrackSource::Shifted {
                profile: &profiles[0],
                tracks: q,
                seed: s.track_seed,
            }
        };
        build_tracks(source, contact_length, &s.envelope)
    };
    let force_strips: Cow<[Profile]> = match s.force_dx {
        Some(dx) => Cow::Owned(strips.iter().map(|p| coarsen_max(p, dx)).collect()),
        None => Cow::Borrowed(&strips),
    };

    let t = std::time::Instant::now();
    let prepared = prepare_stage(input, s, statics, &road, &fits, &secant, &mut |l| {
        tracks_of(&force_strips, l)
    });
    timings.push((
        "static solution and tracks".into(),
        t.elapsed().as_secs_f64(),
    ));

    let t = std::time::Instant::now();
    let force = match prepared.done() {
        Some(p) => Stage::of(force_pass(s, p, hooks)),
        None => Stage::Skipped(Skip::Needs("static solution")),
    };
    timings.push(("force pass".into(), t.elapsed().as_secs_f64()));

    let dynamics = match (&s.dynamics, prepared.done()) {
        (None, _) => Stage::Skipped(Skip::NotAsked),
        (Some(_), None) => Stage::Skipped(Skip::Needs("static solution")),
        (Some(_), Some(_)) if force.error().is_some_and(ChainError::is_over_budget) => {
            Stage::Skipped(Skip::Needs("force pass"))
        }
        (Some(d), Some(p)) => {
            let t = std::time::Instant::now();
            let r = Stage::of(dynamics_stage(s, d, p, &strips, hooks, &|profiles, l| {
                tracks_of(profiles, l)
            }));
            timings.push(("belt dynamics".into(), t.elapsed().as_secs_f64()));
            r
        }
    };
    Ok(ChainRun {
        input: input.name.clone(),
        road,
        fits,
        secant,
        track_kind,
        prepared,
        force,
        dynamics,
        timings,
    })
}

/// The profiles of the `q` tracks: the central `q` strips across a surface, or the road
/// profile of a single one; and what they are.
fn track_profiles(
    input: &LoadedInput,
    s: &Scenario,
    q: usize,
    road: &Road,
) -> Result<(Vec<Profile>, TrackKind), ChainError> {
    let is_surface = matches!(input.data, SurfaceData::Surface(_));
    let strips: Vec<Profile> = if is_surface {
        let all = input
            .strips(s.tyre.width, s.tyre.strip_width, s.strip)
            .map_err(ChainError::Input)?;
        if q > all.len() {
            return Err(ChainError::Tracks {
                requested: q,
                reason: format!(
                    "the surface has only {} strips of {} m across {} m",
                    all.len(),
                    s.tyre.strip_width,
                    s.tyre.width
                ),
            });
        }
        let first = (all.len() - q) / 2;
        all[first..first + q].to_vec()
    } else {
        vec![road.profile.clone()]
    };
    let track_kind = if is_surface {
        TrackKind::Strips {
            count: q,
            variant: s.strip,
        }
    } else {
        TrackKind::Shifted {
            count: q,
            seed: s.track_seed,
        }
    };
    Ok((strips, track_kind))
}

/// The fits of eq. 13 and eq. 15 and the secant stiffness at the operating pressure of the
/// road's curve.
fn curve_stages(
    input: &LoadedInput,
    s: &Scenario,
    road: &Road,
) -> (Stage<(Eq13Fit, Eq15Fit)>, Stage<f64>) {
    let fits = match road.curve.done() {
        Some(c) => Stage::of(
            Eq13Fit::fit(c, None)
                .and_then(|a| Eq15Fit::fit(c, None, None).map(|b| (a, b)))
                .map_err(ChainError::Fits),
        ),
        None => Stage::Skipped(Skip::Needs("contact curve")),
    };
    let secant = match road.curve.done() {
        Some(c) => Stage::of(c.secant_stiffness(s.operating_pressure).map_err(|source| {
            ChainError::Secant {
                input: input.name.clone(),
                pressure: s.operating_pressure,
                source,
            }
        })),
        None => Stage::Skipped(Skip::Needs("contact curve")),
    };
    (fits, secant)
}

/// The static solution, the tracks and the road law (`tyre_fd::rolling::prepare`), with
/// `K_s0` given or the law's secant at the operating pressure from the curve's first guess.
fn prepare_stage(
    input: &LoadedInput,
    s: &Scenario,
    mut statics: StaticParams,
    road: &Road,
    fits: &Stage<(Eq13Fit, Eq15Fit)>,
    secant: &Stage<f64>,
    tracks_for: &mut dyn FnMut(f64) -> tyre_fd::Result<Tracks>,
) -> Stage<Prepared> {
    if s.road_law == RoadLawKind::Fit && fits.done().is_none() {
        return Stage::Skipped(Skip::Needs("fits of eq. 13 and eq. 15"));
    }
    let stiffness = if let Some(k) = s.static_contact_stiffness {
        statics.static_contact_stiffness = k;
        StaticStiffness::Given
    } else {
        match secant {
            Stage::Done(k) => statics.static_contact_stiffness = *k,
            _ => return Stage::Skipped(Skip::Needs("secant stiffness at the operating pressure")),
        }
        StaticStiffness::LawSecant(s.operating_pressure)
    };
    Stage::of(
        prepare(
            s.road_law,
            road.curve.done(),
            &statics,
            stiffness,
            tracks_for,
        )
        .map_err(|source| ChainError::Prepare {
            input: input.name.clone(),
            law: s.road_law,
            source,
        }),
    )
}

/// A progress bar on stderr for `work` units, or none.
fn bar(show: bool, template: &str, work: u64) -> Option<ProgressBar> {
    show.then(|| {
        let b = ProgressBar::new(work);
        b.set_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    })
}

/// The force pass on the prepared tracks over the scenario's run length.
fn force_pass(s: &Scenario, p: &Prepared, hooks: Hooks<'_>) -> Result<ForcePass, ChainError> {
    let tracks = &p.tracks;
    let patch = p.statics.sample_patch(tracks.dx).0.len();
    let steps = s
        .run
        .steps(tracks.dx, s.speed, tracks.max_samples(), patch, s.max_steps)
        .map_err(ChainError::ForcePass)?;
    let params = RollingParams {
        statics: p.params.clone(),
        duration: Some(steps as f64 * tracks.dx / s.speed),
        envelope: s.envelope.clone(),
        parallel: Parallelism::Rayon,
        max_steps: s.max_steps,
    };
    let work = steps as u64 * tracks.len() as u64;
    // About 1e9 node updates a second on one core: show a bar beyond a second of work.
    let bar = bar(
        hooks.progress && work * patch as u64 > 5e8 as u64,
        "rolling {bar:40} {percent:>3}% eta {eta}",
        work,
    );
    let progress = |k: u64| {
        if let Some(b) = &bar {
            b.inc(k);
        }
    };
    let result = run_on_tracks(&params, &p.law, p.statics.clone(), tracks, &progress)
        .map_err(ChainError::ForcePass)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let force_factor = full_pass_mean_force(
        tracks,
        &result.patch_static_envelope,
        params.statics.tyre.e_star(),
    ) / result.statics.load;
    Ok(ForcePass {
        params,
        result,
        force_factor,
    })
}

/// The belt dynamics: the tracks on the road coarsened to the belt grid, the static
/// solution of the law of the road the belt reads (the consistent law of its tracks; the
/// 1-D belt's whole width stands on track 0), so that the time mean of its contact force
/// over a pass is the load; each track stands for `b / Q` of the belt.
fn dynamics_stage(
    s: &Scenario,
    d: &DynamicsScenario,
    p: &Prepared,
    strips: &[Profile],
    hooks: Hooks<'_>,
    tracks_of: &dyn Fn(&[Profile], f64) -> tyre_fd::Result<Tracks>,
) -> Result<Dynamics, ChainError> {
    positive_finite("dynamics dx", d.dx)?;
    let err = ChainError::Dynamics;
    let coarse;
    let tracks = if p.tracks.dx < d.dx * (1.0 - 1e-9) {
        let profiles: Vec<Profile> = strips.iter().map(|q| coarsen_max(q, d.dx)).collect();
        coarse = tracks_of(&profiles, p.statics.contact_length).map_err(err)?;
        &coarse
    } else {
        &p.tracks
    };
    let one_d;
    let law_tracks = if d.variant == DynamicsVariant::OneD {
        one_d = tracks
            .repeated(0)
            .ok_or(ChainError::Dynamics(FdError::InvalidParameter {
                name: "tracks",
                value: 0.0,
                reason: "the force pass has no track",
            }))?;
        &one_d
    } else {
        tracks
    };
    let statics = if std::ptr::eq(law_tracks, &p.tracks) {
        p.statics.clone()
    } else {
        p.statics_for(law_tracks).map_err(err)?
    };
    let tyre = TyreParams {
        strip_width: p.params.tyre.width / tracks.len().max(1) as f64,
        ..p.params.tyre.clone()
    };
    let patch = statics.sample_patch(tracks.dx).0.len();
    let steps = d
        .run
        .steps(
            tracks.dx,
            s.speed,
            tracks.max_samples(),
            patch,
            d.params.max_steps,
        )
        .map_err(err)?;
    let input = DynamicsInput {
        probes: d.probes.clone(),
        snapshots: d.snapshots.clone(),
        ..DynamicsInput::from_tracks(
            tracks,
            &statics,
            s.speed,
            RunLength::duration_of(steps, tracks.dx / s.speed),
        )
    };
    let never = AtomicBool::new(false);
    let cancel = hooks.cancel.unwrap_or(&never);
    let bar = bar(
        hooks.progress,
        "belt dynamics {bar:40} {pos}/{len} steps ({eta} left, Ctrl-C stops and keeps the results)",
        0,
    );
    let result = tyre_fd::dynamics::run_dynamics(
        d.variant,
        &tyre,
        &d.params,
        &input,
        cancel,
        &mut |done, total| {
            if let Some(b) = &bar {
                b.set_length(total as u64);
                b.set_position(done as u64);
            }
        },
    )
    .map_err(err)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    Ok(Dynamics { result, statics })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each run length counts its steps: the patch's samples off the end for `NoWrap`, the
    /// samples for a whole pass, the rounded time, the count given.
    #[test]
    fn run_length_counts_steps() {
        let (dx, speed) = (0.25e-3, 50.0 / 3.6);
        let budget = tyre_fd::limits::DEFAULT_MAX_STEPS;
        let steps = |r: RunLength| r.steps(dx, speed, 4000, 400, budget);
        assert_eq!(steps(RunLength::NoWrap).unwrap(), 3600);
        assert_eq!(steps(RunLength::WholePass).unwrap(), 4000);
        // 0.01 s at 50 km/h is 0.1389 m of road, 555.6 samples of 0.25 mm
        assert_eq!(steps(RunLength::Seconds(0.01)).unwrap(), 556);
        assert_eq!(steps(RunLength::Steps(17)).unwrap(), 17);
        assert!(steps(RunLength::Steps(0)).is_err());
        assert!(steps(RunLength::Seconds(-1.0)).is_err());
        // a patch longer than the road still runs one step
        assert_eq!(
            RunLength::NoWrap
                .steps(dx, speed, 100, 400, budget)
                .unwrap(),
            1
        );
        // the dynamics floor their time to whole steps: the time of n steps holds n of them;
        // the force pass rounds: n dt is n steps
        let dt = dx / speed;
        for n in [1, 2, 555, 4000] {
            let t = RunLength::duration_of(n, dt);
            assert_eq!((t / dt).floor() as usize, n);
            assert_eq!(
                RunLength::Seconds(n as f64 * dt)
                    .steps(dx, speed, 10, 1, budget)
                    .unwrap(),
                n
            );
        }
    }

    /// A run over its step budget fails in the force pass with a typed error, and the
    /// dynamics that would follow are skipped for it; without dynamics they are not asked for.
    #[test]
    fn stages_fail_and_skip_with_their_reasons() {
        let input = crate::input::InputArgs::default().load().unwrap();
        let over = Scenario {
            run: RunLength::Steps(1000),
            max_steps: 10,
            dynamics: Some(DynamicsScenario {
                variant: DynamicsVariant::Linear,
                params: DynamicsParams::default(),
                dx: 1e-3,
                run: RunLength::Steps(10),
                probes: Vec::new(),
                snapshots: Vec::new(),
            }),
            ..Scenario::default()
        };
        let run = run(&input, &over, Hooks::default()).unwrap();
        assert!(run.road.curve.done().is_some());
        let k = *run.secant.done().unwrap();
        assert!(k > 1e8 && k < 3e9, "K_s0 {k}");
        assert!(run.prepared.done().is_some());
        assert!(run.force.error().is_some_and(ChainError::is_over_budget));
        assert!(matches!(
            run.dynamics,
            Stage::Skipped(Skip::Needs("force pass"))
        ));
        assert_eq!(
            run.track_kind,
            TrackKind::Strips {
                count: 14,
                variant: StripVariant::Triple
            }
        );
        // a given K_s0 is kept by a curve law
        let given = Scenario {
            static_contact_stiffness: Some(3e8),
            road_law: RoadLawKind::Table,
            run: RunLength::Steps(5),
            ..Scenario::default()
        };
        let run2 = super::run(&input, &given, Hooks::default()).unwrap();
        let p = run2.prepared.done().unwrap();
        assert_eq!(p.params.static_contact_stiffness, 3e8);
        let f = run2.force.done().unwrap();
        assert_eq!(f.result.forces.total.len(), 5);
        assert!(matches!(run2.dynamics, Stage::Skipped(Skip::NotAsked)));
        // more tracks than strips is an error of the run
        let many = Scenario {
            tracks: Some(99),
            ..Scenario::default()
        };
        let e = super::run(&input, &many, Hooks::default()).unwrap_err();
        assert!(matches!(e, ChainError::Tracks { requested: 99, .. }), "{e}");
    }
}
