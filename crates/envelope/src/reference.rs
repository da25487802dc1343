//! The straightforward implementation of the decomposition, level after level, kept as the
//! independent check of the shared-work one in [`crate::decompose`] (the tests require the two
//! to agree bit for bit).
//!
//! Each level `n` takes the highest sample of every window of `q_n` samples afresh, tests the
//! candidates one by one against the previous level's peaks, merges the two sorted lists, sums
//! the mean envelope in closed form over the peak gaps and counts the contact runs in a pass
//! over the samples: about a dozen passes over the samples a level.
//!
//! The sums are added in the decomposition's order: a profile of more than 2^20 samples is
//! cut into chunks of 2^20 samples (whole level-0 windows, ending at a level-0 peak), each
//! chunk's terms are summed in order and the chunks' sums then added in order; the profile's
//! own sum (the last level) in four lanes a chunk. A profile of one chunk is summed in one
//! piece, term after term.

use profile_core::Profile;

use crate::decompose::{LaneSum, ceil_log2, chunk_windows, finest_level, interpolate_peaks};
use crate::{Decomposition, EnvelopeError, EnvelopeParams, Level, PeakRule};

/// Sum over all samples of the envelope through `peaks`, in closed form per gap, the gaps'
/// terms added in order and a new partial sum started at each of `bounds` (peaks of every
/// level, ascending), the partial sums then added in order: the decomposition's chunks.
fn envelope_sum(z: &[f64], peaks: &[usize], bounds: &[usize]) -> f64 {
    let first = peaks[0];
    let last = peaks[peaks.len() - 1];
    let mut total: Option<f64> = None;
    let mut s = z[first] * first as f64;
    let mut bound = bounds.iter().peekable();
    for pair in peaks.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if bound.peek() == Some(&&a) {
            bound.next();
            total = Some(total.map_or(s, |t| t + s));
            s = 0.0;
        }
        let g = (b - a) as f64;
        s += g * z[a] + (z[b] - z[a]) * (g - 1.0) / 2.0;
    }
    s += z[last] * (z.len() - last) as f64;
    total.map_or(s, |t| t + s)
}

/// Decomposes one profile level by level (`docs/method.md`, section 2): the same result as
/// [`crate::decompose`], bit for bit.
pub fn decompose(
    profile: &Profile,
    params: &EnvelopeParams,
) -> Result<Decomposition, EnvelopeError> {
    let r_len = profile.z.len();
    if r_len < 3 {
        return Err(EnvelopeError::TooShort {
            samples: r_len,
            needed: 3,
        });
    }
    if let Some(index) = profile.z.iter().position(|v| !v.is_finite()) {
        return Err(EnvelopeError::NonFinite { index });
    }
    let mut z = profile.z.clone();
    if params.detrend {
        profile_core::clean::remove_trend(&mut z);
    }
    let big_n = finest_level(params.levels, profile.dx, r_len)?;
    let dx = profile.dx;
    let mut registered_at = vec![u8::MAX; r_len];
    let mut peaks: Vec<usize> = Vec::new();
    let mut added: Vec<usize> = Vec::new();
    let mut merged: Vec<usize> = Vec::with_capacity(r_len);
    let mut levels = Vec::with_capacity(big_n + 1);
    let mut envelopes = params.keep_envelopes.then(Vec::new);
    let mut wbar0 = 0.0;
    let mut wbar_prev = 0.0;
    // The decomposition's chunks: whole level-0 windows, ending at the level-0 peaks in
    // `bounds` (the last window of every chunk but the last), `chunk` samples each.
    let height = big_n.min(ceil_log2(r_len));
    let per_chunk = chunk_windows(height);
    let chunk = per_chunk << height;
    let mut bounds: Vec<usize> = Vec::new();

    for n in 0..=big_n {
        let q = 1usize << (big_n - n);
        added.clear();
        if n == big_n {
            // q_N = 1: every sample is registered; the envelope is the profile.
            added.extend((0..r_len).filter(|&r| registered_at[r] == u8::MAX));
        } else {
            register_level(&z, q, n == 0, &peaks, params.rule, &mut added);
        }
        for &c in &added {
            registered_at[c] = n as u8;
        }
        merge_sorted(&peaks, &added, &mut merged);
        std::mem::swap(&mut peaks, &mut merged);
        if n == 0 {
            // one level-0 peak a window
            bounds = peaks
                .iter()
                .skip(per_chunk - 1)
                .step_by(per_chunk)
                .copied()
                .filter(|&p| p < peaks[peaks.len() - 1])
                .collect();
        }

        // the last envelope is the profile: its sum in the decomposition's lanes and chunks;
        // level 0's in one piece
        let sum = if n == big_n {
            let mut total: Option<f64> = None;
            for piece in z.chunks(chunk) {
                let mut lanes = LaneSum::new();
                lanes.add(piece);
                let t = lanes.total();
                total = Some(total.map_or(t, |s| s + t));
            }
            total.unwrap_or(0.0)
        } else if n == 0 {
            envelope_sum(&z, &peaks, &[])
        } else {
            envelope_sum(&z, &peaks, &bounds)
        };
        let wbar = sum / r_len as f64;
        if n == 0 {
            wbar0 = wbar;
            wbar_prev = wbar;
        }
        levels.push(Level::from_counts(
            n,
            q,
            peaks.len(),
            (dx, r_len),
            [wbar0, wbar_prev, wbar],
            contact_runs(&z, wbar),
        ));
        wbar_prev = wbar;
        if let Some(e) = envelopes.as_mut() {
            e.push(interpolate_peaks(&z, &peaks));
        }
    }
    Ok(Decomposition {
        dx,
        samples: r_len,
        levels,
        z,
        registered_at,
        envelopes,
    })
}

/// The candidates level `n` (windows of `q` samples) adds to the registered `peaks`: every
/// window's highest sample at level 0, else those in the middle third of the gap between
/// the neighbouring registered peaks (eq. 5; [`PeakRule::Ordered`] also asks them not to
/// stand above the previous envelope).
fn register_level(
    z: &[f64],
    q: usize,
    first: bool,
    peaks: &[usize],
    rule: PeakRule,
    added: &mut Vec<usize>,
) {
    let r_len = z.len();
    let mut j = 0usize; // first index of `peaks` with peaks[j] >= c
    let mut start = 0usize;
    while start < r_len {
        let end = (start + q).min(r_len);
        let c = start + window_argmax(&z[start..end]);
        start = end;
        if first {
            added.push(c);
            continue;
        }
        while j < peaks.len() && peaks[j] < c {
            j += 1;
        }
        if j < peaks.len() && peaks[j] == c {
            continue;
        }
        let a = if j > 0 { peaks[j - 1] } else { 0 };
        let b = if j < peaks.len() { peaks[j] } else { r_len - 1 };
        let (ca, ba) = (3 * (c - a), b - a);
        if c > a && c < b && ca >= ba && ca <= 2 * ba {
            if rule == PeakRule::Ordered {
                // previous envelope at c: the chord a-b, or flat beyond the end peaks
                let w_prev = match (j > 0, j < peaks.len()) {
                    (true, true) => z[a] + (z[b] - z[a]) * (c - a) as f64 / (b - a) as f64,
                    (false, _) => z[b],
                    (true, false) => z[a],
                };
                if z[c] > w_prev {
                    continue;
                }
            }
            added.push(c);
        }
    }
}

/// Merges two sorted index lists into `out`.
fn merge_sorted(peaks: &[usize], added: &[usize], out: &mut Vec<usize>) {
    out.clear();
    let (mut i, mut k) = (0, 0);
    while i < peaks.len() || k < added.len() {
        if k >= added.len() || (i < peaks.len() && peaks[i] < added[k]) {
            out.push(peaks[i]);
            i += 1;
        } else {
            out.push(added[k]);
            k += 1;
        }
    }
}

/// Index of the highest sample of a window, the lowest index on ties. The maximum is found
/// by a branch-free fold (vectorised), then its first position: two passes over a window that
/// sits in cache, cheaper than one branchy pass on rough data.
#[inline]
fn window_argmax(w: &[f64]) -> usize {
    let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    w.iter().position(|&v| v == max).unwrap_or(0)
}

/// Number of maximal runs with `z > level` and the number of samples in them (branch-free).
///
/// ```
/// assert_eq!(envelope::reference::contact_runs(&[0., 1., 1., 0., 1., 2.], 0.5), (2, 4));
/// ```
pub fn contact_runs(z: &[f64], level: f64) -> (usize, usize) {
    let mut runs = 0usize;
    let mut inside = 0usize;
    let mut prev = false;
    for &v in z {
        let c = v > level;
        inside += c as usize;
        runs += (c & !prev) as usize;
        prev = c;
    }
    (runs, inside)
}
