//! The rolling chain: static patch, tracks, long- and short-wavelength forces.
//!
//! [`run_rolling`] solves the static belt ([`crate::static_patch`]), samples its static
//! envelope on the road's spacing over the contact patch, splits every track profile into
//! long and short wavelengths at the computed contact length, and evaluates the force time
//! series at steps `dt = dx / c_r` ([`crate::forces`]), with their mean, RMS and
//! one-third-octave spectrum (`profile_core::spectrum::third_octave`, reference 1 N, Hann
//! window).

use envelope::EnvelopeParams;
use profile_core::spectrum::{Band, third_octave};
use serde::{Deserialize, Serialize};

use crate::error::{FdError, Result};
use crate::forces::{long_wave_force, mean_rms, short_wave_forces};
use crate::road_law::RoadLaw;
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
    /// Run the tracks on rayon's pool (default true); the result does not depend on it.
    pub parallel: bool,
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
            parallel: true,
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
