//! Contact forces of the rolling tyre: long wavelength (eq. 20) and short wavelength
//! (eq. 22, 24b).
//!
//! ## Long wavelength (eq. 20)
//!
//! The patch rides on the long-wavelength profile `w_L` through the contact spring
//! `K_L = b L_s K_d0` in series with the tyre's vertical stiffness `K_tyre`:
//!
//! $$ w = \frac{K_L\ w_L(c_r t)}{K_{tyre} + K_L}, \qquad F_L = K_{tyre}\ w, $$
//!
//! with `w_L` read at the patch centre and taken about its mean (the mean load is the static
//! load; `F_L` is its long-wavelength fluctuation). `K_d0` is eq. 13 at the static envelope of
//! the mean static pressure.
//!
//! ## Short wavelength (eq. 22)
//!
//! At time step `n` (`dt = dx / c_r`, one road sample per step) the belt node `i` of the patch
//! sits on road sample `x_q + n + i`; the penetration is
//! `w_r = max(0, w_NL + w_s)` ([`crate::penetration::penetration`]). Each run of `w_r > 0` is
//! one contact, a particle of the strip (eq. 1):
//!
//! $$ F = E^\ast \int_{run} w_r\ dx, \qquad K = E^\ast \ \ell_{run}, $$
//!
//! summed over the runs of a strip (per-track force) and over the tracks (total force, number
//! of contacts, total contact stiffness).

use profile_core::Parallelism;
use serde::{Deserialize, Serialize};

use crate::penetration::penetration;
use crate::tracks::Tracks;

/// Time series of one track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackSeries {
    /// Contact force per step (N).
    pub force: Vec<f64>,
    /// Number of contacts per step.
    pub contacts: Vec<u32>,
    /// Contact stiffness per step (N/m).
    pub stiffness: Vec<f64>,
}

/// Forces of one track over `steps` time steps.
///
/// `w_s` is the static envelope on the patch nodes (road spacing `dx`), `start` the road
/// sample under the first patch node at step 0. `progress(k)` is called with the number of
/// steps done since its last call.
pub fn track_forces(
    w_nl: &[f64],
    start: usize,
    w_s: &[f64],
    e_star: f64,
    dx: f64,
    steps: usize,
    progress: &(dyn Fn(u64) + Sync),
) -> TrackSeries {
    let mut force = Vec::with_capacity(steps);
    let mut contacts = Vec::with_capacity(steps);
    let mut stiffness = Vec::with_capacity(steps);
    let mut wr = vec![0.0; w_s.len()];
    let n = w_nl.len().max(1);
    const CHUNK: usize = 4096;
    for step in 0..steps {
        penetration(w_nl, (start + step) % n, w_s, &mut wr);
        let (mut area, mut length, mut runs, mut inside) = (0.0, 0usize, 0u32, false);
        for &v in &wr {
            if v > 0.0 {
                area += v;
                length += 1;
                if !inside {
                    runs += 1;
                    inside = true;
                }
            } else {
                inside = false;
            }
        }
        force.push(e_star * area * dx);
        contacts.push(runs);
        stiffness.push(e_star * length as f64 * dx);
        if (step + 1) % CHUNK == 0 {
            progress(CHUNK as u64);
        }
    }
    progress((steps % CHUNK) as u64);
    TrackSeries {
        force,
        contacts,
        stiffness,
    }
}

/// Short-wavelength forces summed over the tracks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShortWave {
    /// Force of each track per step (N).
    pub per_track: Vec<Vec<f64>>,
    /// Total contact force per step (N).
    pub total: Vec<f64>,
    /// Total number of contacts per step.
    pub contacts: Vec<u32>,
    /// Total contact stiffness per step (N/m).
    pub stiffness: Vec<f64>,
}

/// Forces of every track over `steps` steps; tracks run on rayon's pool or serially as `par`
/// says, and the sums are taken in track order either way, so the result is the same bit for
/// bit.
pub fn short_wave_forces(
    tracks: &Tracks,
    w_s: &[f64],
    e_star: f64,
    steps: usize,
    par: Parallelism,
    progress: &(dyn Fn(u64) + Sync),
) -> ShortWave {
    let one = |q: usize| {
        let w_nl = &tracks.w_nl[tracks.profile_of[q]];
        track_forces(
            w_nl,
            tracks.shifts[q],
            w_s,
            e_star,
            tracks.dx,
            steps,
            progress,
        )
    };
    let series: Vec<TrackSeries> = par.map_range(tracks.len(), one);
    let mut total = vec![0.0; steps];
    let mut contacts = vec![0u32; steps];
    let mut stiffness = vec![0.0; steps];
    for s in &series {
        for k in 0..steps {
            total[k] += s.force[k];
            contacts[k] += s.contacts[k];
            stiffness[k] += s.stiffness[k];
        }
    }
    ShortWave {
        per_track: series.into_iter().map(|s| s.force).collect(),
        total,
        contacts,
        stiffness,
    }
}

/// Long-wavelength force `F_L` (eq. 20) over `steps` steps: `w_L` read at road sample
/// `centre + n` (wrapping), about its mean, through `K_L` in series with `K_tyre`.
pub fn long_wave_force(
    w_l: &[f64],
    centre: usize,
    k_l: f64,
    k_tyre: f64,
    steps: usize,
) -> Vec<f64> {
    let n = w_l.len();
    if n == 0 {
        return vec![0.0; steps];
    }
    let mean = w_l.iter().sum::<f64>() / n as f64;
    let gain = if k_tyre + k_l > 0.0 {
        k_tyre * k_l / (k_tyre + k_l)
    } else {
        0.0
    };
    (0..steps)
        .map(|k| gain * (w_l[(centre + k) % n] - mean))
        .collect()
}

/// Mean penetration of a short-wavelength profile pressed uniformly to depth `w` below its
/// tips, $g(w) = \frac1R \sum_r \max(0, w_{NL,r} + w)$ (m): the bearing volume per length of
/// eq. 22 at a flat static envelope.
pub fn mean_penetration(w_nl: &[f64], w: f64) -> f64 {
    if w_nl.is_empty() {
        return 0.0;
    }
    w_nl.iter().map(|&z| (z + w).max(0.0)).sum::<f64>() / w_nl.len() as f64
}

/// How many tracks read each distinct profile of `tracks` (shifted copies share one).
fn tracks_per_profile(tracks: &Tracks) -> Vec<usize> {
    let mut counts = vec![0usize; tracks.w_nl.len()];
    for &p in &tracks.profile_of {
        counts[p] += 1;
    }
    counts
}

/// The pressure-displacement law that eq. 22 implies on a set of tracks, each a strip of
/// width `strip_width` = D: a strip pressed to depth `w` carries $E^\ast g_q(w)$ per length, so
///
/// $$ p_{22}(w) = \frac{E^\ast}{D} \cdot \frac1Q \sum_q g_q(w) \quad (\text{Pa}). $$
///
/// Set beside the envelope law $p(w)$ of eq. 14 it shows how far the two halves of the method
/// agree: at the same displacement, the force pass carries $p_{22}/p$ times the static load.
pub fn penetration_pressure(tracks: &Tracks, w: f64, e_star: f64, strip_width: f64) -> f64 {
    if tracks.is_empty() || strip_width <= 0.0 {
        return 0.0;
    }
    let sum: f64 = tracks_per_profile(tracks)
        .iter()
        .zip(&tracks.w_nl)
        .map(|(&count, w_nl)| count as f64 * mean_penetration(w_nl, w))
        .sum();
    e_star / strip_width * sum / tracks.len() as f64
}

/// Mean total short-wavelength force over whole passes, without time stepping: over a whole
/// number of passes of its (periodic) track every patch node meets every road sample once, so
///
/// $$ \overline{F} = E^\ast \Delta x \sum_q \sum_i g_q\bigl(w_s(x_i)\bigr) \quad (\text{N}), $$
///
/// with `w_s` the static envelope on the patch nodes (road spacing `tracks.dx`). An
/// independent check of [`short_wave_forces`], and equal to $b \int p_{22}(w_s)\ dx$ when the
/// Q strips of width D span the belt width b. Each distinct profile is sorted once, so that
/// every $g(w_s(x_i))$ is a binary search: $O((R + n_p) \log R)$ a profile.
pub fn full_pass_mean_force(tracks: &Tracks, w_s: &[f64], e_star: f64) -> f64 {
    let mut f = 0.0;
    for (&count, w_nl) in tracks_per_profile(tracks).iter().zip(&tracks.w_nl) {
        if count == 0 || w_nl.is_empty() {
            continue;
        }
        // heights in descending order and their running sums: g(w) is the mean of
        // (z + w) over the heights z > -w, a prefix of the sorted list
        let mut z = w_nl.clone();
        z.sort_by(|a, b| b.total_cmp(a));
        let mut prefix = Vec::with_capacity(z.len() + 1);
        prefix.push(0.0);
        for &v in &z {
            prefix.push(prefix[prefix.len() - 1] + v);
        }
        let g = |w: f64| {
            let k = z.partition_point(|&v| v > -w);
            (prefix[k] + k as f64 * w) / z.len() as f64
        };
        f += count as f64 * w_s.iter().map(|&w| g(w)).sum::<f64>();
    }
    e_star * tracks.dx * f
}

/// Mean and RMS of the fluctuation about the mean.
pub fn mean_rms(x: &[f64]) -> (f64, f64) {
    if x.is_empty() {
        return (0.0, 0.0);
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}
