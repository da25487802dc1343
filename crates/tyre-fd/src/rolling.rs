//! The rolling chain: static patch, tracks, long- and short-wavelength forces.
//!
//! [`run_rolling`] solves the static belt ([`crate::static_patch`]), samples its static
//! envelope on the road's spacing over the contact patch, splits every track profile into
//! long and short wavelengths at the computed contact length, and evaluates the force time
//! series at steps `dt = dx / c_r` ([`crate::forces`]), with their mean, RMS and
//! one-third-octave spectrum (`profile_core::spectrum::third_octave`, reference 1 N, Hann
//! window).
//!
//! [`prepare`] sets up the static solution, the tracks and the road law of a run, the one
//! path the command line and the report take. With the consistent road law
//! ([`ConsistentRoadLaw`], the default) the law comes from the tracks, the tracks' split from
//! the contact length, and the contact length from the law's static stiffness `K_s0`; the
//! loop
//!
//! $$ L_s^{(k)} \to \text{tracks}^{(k)} \to p_c^{(k)} \to
//!    K_{s0}^{(k+1)} = \frac{p_{s0}}{w_s^{(k)}(p_{s0})} \to L_s^{(k+1)} $$
//!
//! stops when the tracks split at $L_s^{(k+1)}$ are those of the law (the split level does not
//! change). Whatever the number of rounds, the static envelope comes from the law of the
//! tracks the force pass reads, so the whole-pass mean force equals the static load.

use envelope::EnvelopeParams;
use profile_core::Parallelism;
use profile_core::spectrum::{Band, third_octave};
use serde::{Deserialize, Serialize};

use crate::error::{FdError, Result};
use crate::forces::{long_wave_force, mean_rms, short_wave_forces};
use crate::road_law::{ConsistentRoadLaw, CurveLaw, RoadLaw, RoadLawKind};
use crate::static_patch::{StaticParams, StaticSolution, solve_static};
use crate::tracks::{TrackSource, Tracks, build_tracks};

/// Parameters of [`run_rolling`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RollingParams {
    /// Static problem: tyre, speed, `K_s0`, load case, patch model, grid.
    pub statics: StaticParams,
    /// Simulated time (s). `None` (default): one pass over the longest track,
    /// `R dx / c_r`.
    pub duration: Option<f64>,
    /// Envelope decomposition of the tracks (default: coarsest search length 0.2 m).
    pub envelope: EnvelopeParams,
    /// Run the tracks on rayon's pool (default) or serially; the result does not depend on
    /// it. Serialised as the boolean `parallel` (true: rayon).
    pub parallel: Parallelism,
    /// Budget of time steps times tracks ([`crate::limits::DEFAULT_MAX_STEPS`]); a longer
    /// run is refused before it starts.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
}

fn default_max_steps() -> u64 {
    crate::limits::DEFAULT_MAX_STEPS
}

impl Default for RollingParams {
    fn default() -> Self {
        Self {
            statics: StaticParams::default(),
            duration: None,
            envelope: EnvelopeParams::default(),
            parallel: Parallelism::Rayon,
            max_steps: crate::limits::DEFAULT_MAX_STEPS,
        }
    }
}

/// Force time series and their statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceSeries {
    /// Time step `dx / c_r` (s).
    pub dt: f64,
    /// Total short-wavelength contact force (N).
    pub total: Vec<f64>,
    /// Force of each track (N).
    pub per_track: Vec<Vec<f64>>,
    /// Long-wavelength force fluctuation `F_L` (N).
    pub long_wave: Vec<f64>,
    /// Number of contacts over all tracks.
    pub contacts: Vec<u32>,
    /// Total contact stiffness (N/m).
    pub stiffness: Vec<f64>,
    /// Mean of the total force (N).
    pub mean: f64,
    /// RMS of the total force about its mean (N).
    pub rms: f64,
    /// Mean and RMS of `F_L` (N).
    pub long_wave_mean_rms: (f64, f64),
    /// One-third-octave spectrum of the total force (re 1 N; Hz bands).
    pub third_octave: Vec<Band>,
}

impl ForceSeries {
    /// The band of highest level, if any.
    pub fn dominant_band(&self) -> Option<&Band> {
        self.third_octave
            .iter()
            .max_by(|a, b| a.level_db.total_cmp(&b.level_db))
    }
}

/// Result of [`run_rolling`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RollingResult {
    /// Static belt solution.
    pub statics: StaticSolution,
    /// Patch nodes on the road's spacing (m).
    pub patch_x: Vec<f64>,
    /// Static envelope on the patch nodes (m).
    pub patch_static_envelope: Vec<f64>,
    /// `K_d0`: eq. 13 at the static envelope of the mean pressure (N/m^3).
    pub k_d0: f64,
    /// Long-wavelength contact spring `K_L = b L_s K_d0` (N/m).
    pub k_l: f64,
    /// Envelope level of `w_L` for each distinct profile.
    pub levels: Vec<usize>,
    /// Shift `x_q` of each track (samples).
    pub shifts: Vec<usize>,
    /// Time series.
    pub forces: ForceSeries,
}

/// Runs the rolling chain on the tracks of `source`. `progress(k)` is told of every `k`
/// track-steps done, out of `tracks * steps` (see [`planned_steps`]).
pub fn run_rolling(
    params: &RollingParams,
    law: &dyn RoadLaw,
    source: TrackSource<'_>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RollingResult> {
    let statics = solve_static(&params.statics, law)?;
    let tracks = build_tracks(source, statics.contact_length, &params.envelope)?;
    run_on_tracks(params, law, statics, &tracks, progress)
}

/// Number of time steps of a run on tracks of spacing `dx` and `samples` samples.
pub fn planned_steps(params: &RollingParams, dx: f64, samples: usize) -> Result<usize> {
    let speed = params.statics.speed;
    crate::limits::check_speed(speed)?;
    let dt = dx / speed;
    let steps = match params.duration {
        None => samples as f64,
        Some(t) if t.is_finite() && t > 0.0 => (t / dt).round().max(1.0),
        Some(t) => {
            return Err(FdError::InvalidParameter {
                name: "duration",
                value: t,
                reason: "must be positive and finite",
            });
        }
    };
    crate::limits::check_steps(steps, 1, params.max_steps)
}

/// [`run_rolling`] with a static solution and tracks already built.
pub fn run_on_tracks(
    params: &RollingParams,
    law: &dyn RoadLaw,
    statics: StaticSolution,
    tracks: &Tracks,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RollingResult> {
    let dx = tracks.dx;
    let steps = planned_steps(params, dx, tracks.max_samples())?;
    crate::limits::check_steps(steps as f64, tracks.len(), params.max_steps)?;
    let (patch_x, patch_ws, _) = statics.sample_patch(dx);
    if patch_x.is_empty() {
        return Err(FdError::InvalidParameter {
            name: "contact_length",
            value: statics.contact_length,
            reason: "the patch holds no road sample",
        });
    }
    let tyre = &params.statics.tyre;
    let e_star = tyre.e_star();
    let sw = short_wave_forces(tracks, &patch_ws, e_star, steps, params.parallel, progress);
    let k_d0 = law.dynamic_stiffness(law.static_envelope(statics.mean_pressure));
    let k_l = tyre.width * statics.contact_length * k_d0;
    let centre = patch_x.iter().position(|&x| x >= 0.0).unwrap_or(0);
    let f_l = long_wave_force(&tracks.w_l, centre, k_l, tyre.tyre_stiffness, steps);
    let (mean, rms) = mean_rms(&sw.total);
    let dt = dx / params.statics.speed;
    let third_octave = third_octave(&sw.total, dt, 1.0);
    Ok(RollingResult {
        patch_x,
        patch_static_envelope: patch_ws,
        k_d0,
        k_l,
        levels: tracks.levels.clone(),
        shifts: tracks.shifts.clone(),
        forces: ForceSeries {
            dt,
            long_wave_mean_rms: mean_rms(&f_l),
            total: sw.total,
            per_track: sw.per_track,
            long_wave: f_l,
            contacts: sw.contacts,
            stiffness: sw.stiffness,
            mean,
            rms,
            third_octave,
        },
        statics,
    })
}

/// The road law of a rolling run: a law of the road's curve, or the consistent law of the
/// tracks.
#[derive(Debug, Clone, PartialEq)]
pub enum RollingLaw {
    /// The table or the fits of the road's curve.
    Curve(CurveLaw),
    /// The law the force pass implies on its tracks.
    Consistent(ConsistentRoadLaw),
}

impl RoadLaw for RollingLaw {
    fn static_envelope(&self, pressure: f64) -> f64 {
        match self {
            Self::Curve(l) => l.static_envelope(pressure),
            Self::Consistent(l) => l.static_envelope(pressure),
        }
    }
    fn dynamic_stiffness(&self, w_s: f64) -> f64 {
        match self {
            Self::Curve(l) => l.dynamic_stiffness(w_s),
            Self::Consistent(l) => l.dynamic_stiffness(w_s),
        }
    }
}

/// How [`prepare`] sets the static contact stiffness `K_s0` of the belt (eq. 18c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StaticStiffness {
    /// The value of the static parameters, kept (a given `K_s0`, or the curve's secant for
    /// the curve laws).
    Given,
    /// The secant `p / w_s(p)` of the consistent law at this operating pressure (Pa); the
    /// value of the static parameters is the first guess. For the curve laws it is the same
    /// as [`StaticStiffness::Given`].
    LawSecant(f64),
}

/// Most static solves of the consistent loop.
pub const MAX_CONSISTENT_ROUNDS: usize = 6;

/// The static solution, the tracks and the road law of a run ([`prepare`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// Which law.
    pub kind: RoadLawKind,
    /// The law.
    pub law: RollingLaw,
    /// The static parameters as solved (`K_s0` as used).
    pub params: StaticParams,
    /// The static solution under `law`.
    pub statics: StaticSolution,
    /// The tracks of the force pass (the consistent law is theirs).
    pub tracks: Tracks,
    /// Static solves of the consistent loop (1 for the curve laws).
    pub rounds: usize,
    /// Whether the tracks are split at the level of the final contact length (false only
    /// when the consistent loop ran out of rounds).
    pub converged: bool,
}

impl Prepared {
    /// The static solution for another set of tracks (e.g. the coarser road of the belt
    /// dynamics): for the consistent law, the same belt (same `K_s0`, so the same pressure
    /// and patch) with the static envelope and `K_d` of the law of `tracks`, so that the
    /// dynamics read the law of the road they are driven by; for the curve laws, the static
    /// solution itself.
    pub fn statics_for(&self, tracks: &Tracks) -> Result<StaticSolution> {
        match self.kind {
            RoadLawKind::Consistent => {
                let law = ConsistentRoadLaw::from_tracks(
                    tracks,
                    self.params.tyre.e_star(),
                    self.params.tyre.width,
                )?;
                solve_static(&self.params, &law)
            }
            _ => Ok(self.statics.clone()),
        }
    }
}

/// Sets up a run: the static solution, the tracks (`tracks_for(contact_length)`) and the road
/// law of `kind`.
///
/// - [`RoadLawKind::Table`], [`RoadLawKind::Fit`]: the law of `curve`, one static solve with
///   the `K_s0` of `params`, the tracks at its contact length.
/// - [`RoadLawKind::Consistent`]: the loop of the module docs, at most
///   [`MAX_CONSISTENT_ROUNDS`] static solves; `K_s0` from the law
///   ([`StaticStiffness::LawSecant`]) or kept.
///
/// Errors: those of [`solve_static`] and `tracks_for`; a curve law without `curve`
/// ([`contact_mech::ContactError::EmptyCurve`]); a consistent law whose static envelope at
/// the operating pressure is not positive ([`FdError::InvalidParameter`]).
pub fn prepare(
    kind: RoadLawKind,
    curve: Option<&contact_mech::ContactCurve>,
    params: &StaticParams,
    stiffness: StaticStiffness,
    tracks_for: &mut dyn FnMut(f64) -> Result<Tracks>,
) -> Result<Prepared> {
    let mut params = params.clone();
    if kind != RoadLawKind::Consistent {
        let curve = curve.ok_or(contact_mech::ContactError::EmptyCurve)?;
        let law = RollingLaw::Curve(CurveLaw::from_curve(kind, curve)?);
        let statics = solve_static(&params, &law)?;
        let tracks = tracks_for(statics.contact_length)?;
        return Ok(Prepared {
            kind,
            law,
            params,
            statics,
            tracks,
            rounds: 1,
            converged: true,
        });
    }
    let (e_star, width) = (params.tyre.e_star(), params.tyre.width);
    // the contact length depends only on K_s0; the law only maps p_s to w_s afterwards
    let first = solve_static(
        &params,
        &crate::road_law::LinearRoadLaw {
            static_stiffness: params.static_contact_stiffness,
            dynamic_stiffness: 0.0,
        },
    )?;
    let mut tracks = tracks_for(first.contact_length)?;
    let mut rounds = 1;
    loop {
        let law = ConsistentRoadLaw::from_tracks(&tracks, e_star, width)?;
        if let StaticStiffness::LawSecant(p) = stiffness {
            params.static_contact_stiffness =
                law.secant_stiffness(p).ok_or(FdError::InvalidParameter {
                    name: "operating_pressure",
                    value: p,
                    reason: "the consistent road law has no positive static envelope there",
                })?;
        }
        let statics = solve_static(&params, &law)?;
        rounds += 1;
        // the tracks are those of the final contact length unless its split level differs
        let converged = match stiffness {
            StaticStiffness::Given => true,
            StaticStiffness::LawSecant(_) => {
                let next = tracks_for(statics.contact_length)?;
                if next.levels != tracks.levels && rounds < MAX_CONSISTENT_ROUNDS {
                    tracks = next;
                    continue;
                }
                next.levels == tracks.levels
            }
        };
        return Ok(Prepared {
            kind,
            law: RollingLaw::Consistent(law),
            params,
            statics,
            tracks,
            rounds,
            converged,
        });
    }
}
