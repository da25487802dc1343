//! Tracks across the tyre width (eq. 24b).
//!
//! The belt of width `b` is cut into `Q` strips of width `D`; strip `q` reads a
//! short-wavelength profile `w_NL,q` (eq. 21) under the patch:
//!
//! $$ w_{r,q}(x, t) = \max\bigl(0,\ w_{NL,q}(x - c_r t + x_q) + w_s(x)\bigr). $$
//!
//! Either each strip has its own profile (the adjacent strip profiles of a measured surface,
//! `x_q = 0`), or one strip profile is repeated with random shifts `x_q`, uniform over the
//! profile length, drawn from `ChaCha8Rng::seed_from_u64(seed)` (the paper's construction for
//! a single measured line). Each distinct profile is decomposed on its own (envelope crate)
//! and split at the level whose peak spacing is nearest the contact length.

use envelope::{EnvelopeParams, decompose, long_wave};
use profile_core::Profile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{FdError, Result};

/// Where the tracks come from.
#[derive(Debug, Clone, Copy)]
pub enum TrackSource<'a> {
    /// One track per strip profile (adjacent strips of a surface), unshifted.
    Strips(&'a [Profile]),
    /// `tracks` copies of one profile with seeded random shifts.
    Shifted {
        /// The strip profile.
        profile: &'a Profile,
        /// Number of tracks `Q`.
        tracks: usize,
        /// RNG seed of the shifts.
        seed: u64,
    },
}

/// The tracks of one run: short-wavelength profiles and shifts, and the long-wavelength
/// profile that drives the whole tyre (eq. 20).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tracks {
    /// Sample spacing of every profile (m).
    pub dx: f64,
    /// Distinct short-wavelength profiles `w_NL` (m).
    pub w_nl: Vec<Vec<f64>>,
    /// For each track, the index of its profile in `w_nl`.
    pub profile_of: Vec<usize>,
    /// For each track, its shift `x_q` in samples.
    pub shifts: Vec<usize>,
    /// Long-wavelength profile `w_L` (m): the mean over the distinct profiles (on the common
    /// length).
    pub w_l: Vec<f64>,
    /// For each distinct profile, the envelope level whose peaks carry `w_L`.
    pub levels: Vec<usize>,
}

impl Tracks {
    /// Number of tracks `Q`.
    pub fn len(&self) -> usize {
        self.profile_of.len()
    }

    /// Whether there is no track.
    pub fn is_empty(&self) -> bool {
        self.profile_of.is_empty()
    }

    /// `len()` copies of track `track` (its profile and shift): the road under a belt whose
    /// whole width stands on that one track, as the 1-D belt of eq. 23 does. Its consistent
    /// road law ([`crate::road_law::ConsistentRoadLaw::from_tracks`]) is then that track's own,
    /// with the same width per track `b / Q`. `None` when `track` is out of range.
    pub fn repeated(&self, track: usize) -> Option<Tracks> {
        let (&p, &s) = (self.profile_of.get(track)?, self.shifts.get(track)?);
        Some(Tracks {
            dx: self.dx,
            w_nl: vec![self.w_nl[p].clone()],
            profile_of: vec![0; self.len()],
            shifts: vec![s; self.len()],
            w_l: self.w_l.clone(),
            levels: vec![self.levels[p]],
        })
    }

    /// Samples of the longest profile.
    pub fn max_samples(&self) -> usize {
        self.w_nl.iter().map(Vec::len).max().unwrap_or(0)
    }
}

/// Level, `w_L` and `w_NL` of one profile.
type Split = (usize, Vec<f64>, Vec<f64>);

/// Decomposes the profiles and lays out the tracks for contact length `contact_length` (m).
pub fn build_tracks(
    source: TrackSource<'_>,
    contact_length: f64,
    envelope: &EnvelopeParams,
) -> Result<Tracks> {
    let count = match source {
        TrackSource::Strips(ps) => ps.len(),
        TrackSource::Shifted { tracks, .. } => tracks,
    };
    crate::limits::check_count(
        "tracks",
        count as f64,
        crate::limits::MAX_TRACKS as f64,
        "use fewer --tracks",
    )?;
    let (profiles, shifts, profile_of): (Vec<&Profile>, Vec<usize>, Vec<usize>) = match source {
        TrackSource::Strips(ps) => (
            ps.iter().collect(),
            vec![0; ps.len()],
            (0..ps.len()).collect(),
        ),
        TrackSource::Shifted {
            profile,
            tracks,
            seed,
        } => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let n = profile.len().max(1);
            let shifts = (0..tracks).map(|_| rng.random_range(0..n)).collect();
            (vec![profile], shifts, vec![0; tracks])
        }
    };
    if profile_of.is_empty() {
        return Err(FdError::InvalidParameter {
            name: "tracks",
            value: 0.0,
            reason: "at least one track is needed",
        });
    }
    let dx0 = profiles[0].dx;
    let needed = (contact_length / dx0).ceil() as usize + 1;
    for (q, p) in profiles.iter().enumerate() {
        if (p.dx - dx0).abs() > 1e-9 * dx0 {
            return Err(FdError::SpacingMismatch {
                track: q,
                dx: p.dx,
                dx0,
            });
        }
        if p.len() < needed {
            return Err(FdError::TrackTooShort {
                track: q,
                samples: p.len(),
                needed,
                reason: "a track must be at least one contact length long",
            });
        }
    }
    let split: Vec<Result<Split>> = profiles
        .par_iter()
        .map(|p| {
            let d = decompose(p, envelope)?;
            let lw = long_wave(&d, contact_length);
            Ok((lw.level, lw.w_l, lw.w_nl))
        })
        .collect();
    let mut levels = Vec::new();
    let mut w_nl = Vec::new();
    let mut w_ls = Vec::new();
    for s in split {
        let (level, wl, wnl) = s?;
        levels.push(level);
        w_ls.push(wl);
        w_nl.push(wnl);
    }
    let common = w_ls.iter().map(Vec::len).min().unwrap_or(0);
    let w_l = (0..common)
        .map(|i| w_ls.iter().map(|w| w[i]).sum::<f64>() / w_ls.len() as f64)
        .collect();
    Ok(Tracks {
        dx: dx0,
        w_nl,
        profile_of,
        shifts,
        w_l,
        levels,
    })
}
