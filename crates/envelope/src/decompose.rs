use profile_core::Profile;
use serde::{Deserialize, Serialize};

use crate::register::{Registration, Scratch, WindowMaxima};
use crate::{EnvelopeError, positive_finite};

/// How the number of levels is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelSpec {
    /// The smallest `N` with `2^N dx >= L` for the coarsest search length `L` (m), capped so
    /// that `q_0` does not exceed the next power of two above the sample count.
    Coarsest(f64),
    /// The finest level index `N` directly (`q_0 = 2^N`, `N + 1` levels).
    Levels(usize),
}

/// The rule that registers a candidate peak at level `n >= 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PeakRule {
    /// The first reading (`docs/method.md`, eq. 5): the candidate lies in the middle third of
    /// the gap between its registered neighbours. The default.
    #[default]
    MiddleThird,
    /// The middle-third rule, and the candidate must not stand above the previous envelope
    /// `w_{n-1}` at its position. Adding a point on or below a chord keeps the new envelope on
    /// or below the old one, so `w_n <= w_{n-1}` everywhere and every step `W_n >= 0` for
    /// `n < N` (the paper's stated aim: "to ensure that the envelopes are correctly ordered").
    /// The plain rule can register a peak above the chord and give a negative step, which
    /// eq. 14 turns into a pressure that falls as the tyre settles further.
    ///
    /// Not the default: on a real road (the CAPTIF profile, `tests/it/real_profile.rs`) the
    /// ordered envelopes cut through the texture between the refused peaks, fall below the
    /// profile mean at the fine levels, and the last level (where every sample is registered)
    /// then gives one large negative step. The plain rule gives non-negative steps there.
    Ordered,
}

/// Parameters of [`decompose`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeParams {
    /// Level count (default: coarsest search length 0.2 m, twice a 0.1 m contact patch).
    pub levels: LevelSpec,
    /// Remove the least-squares line before decomposing (default true, `docs/method.md`,
    /// section 1).
    pub detrend: bool,
    /// Keep every envelope `w_n` (levels x samples memory; default false).
    pub keep_envelopes: bool,
    /// Registration rule (default: the first reading's [`PeakRule::MiddleThird`]).
    pub rule: PeakRule,
}

impl Default for EnvelopeParams {
    fn default() -> Self {
        Self {
            levels: LevelSpec::Coarsest(0.2),
            detrend: true,
            keep_envelopes: false,
            rule: PeakRule::default(),
        }
    }
}

/// Per-level result of the decomposition (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Level {
    /// Level index `n`.
    pub n: usize,
    /// Search interval `q_n` in samples.
    pub q: usize,
    /// Search length `q_n dx` (m).
    pub search_length: f64,
    /// Number of registered peaks at this level.
    pub peaks: usize,
    /// Mean envelope `wbar_n` (m).
    pub mean_envelope: f64,
    /// Step `W_n = wbar_{n-1} - wbar_n` (m); 0 at `n = 0`.
    pub step: f64,
    /// Mean displacement (eq. 11) `wbar_0 - wbar_n` (m).
    pub displacement: f64,
    /// Number of contact runs `z > wbar_n`.
    pub contacts: usize,
    /// Mean contact diameter `d_n` (m).
    pub contact_diameter: f64,
    /// Mean interval `L_n` (m).
    pub mean_interval: f64,
}

impl Level {
    /// The record of level `n` (windows of `q` samples, `peaks` registered) of a profile of
    /// `samples` at spacing `dx`: `means` holds `wbar_0`, `wbar_{n-1}` and `wbar_n`, and
    /// `runs` the contact runs above `wbar_n` and the samples in them (module doc).
    pub(crate) fn from_counts(
        n: usize,
        q: usize,
        peaks: usize,
        (dx, samples): (f64, usize),
        [wbar0, wbar_prev, wbar]: [f64; 3],
        (contacts, in_runs): (usize, usize),
    ) -> Self {
        let length = samples as f64 * dx;
        let (contact_diameter, mean_interval) = if contacts == 0 {
            (0.0, length)
        } else {
            (
                in_runs as f64 * dx / contacts as f64,
                length / contacts as f64,
            )
        };
        Level {
            n,
            q,
            search_length: q as f64 * dx,
            peaks,
            mean_envelope: wbar,
            step: wbar_prev - wbar,
            displacement: wbar0 - wbar,
            contacts,
            contact_diameter,
            mean_interval,
        }
    }
}

/// The decomposition of one profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decomposition {
    /// Sample spacing (m).
    pub dx: f64,
    /// Number of samples `R`.
    pub samples: usize,
    /// Levels `n = 0..=N`.
    pub levels: Vec<Level>,
    /// The analysed heights (detrended when asked), m.
    pub z: Vec<f64>,
    /// For each sample, the level at which it was registered as a peak.
    pub registered_at: Vec<u8>,
    /// The envelopes `w_n`, when [`EnvelopeParams::keep_envelopes`] was set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub envelopes: Option<Vec<Vec<f64>>>,
}

impl Decomposition {
    /// Index `N` of the finest level.
    pub fn finest(&self) -> usize {
        self.levels.len() - 1
    }

    /// The registered peaks of level `n`, in increasing sample order.
    pub fn peaks(&self, n: usize) -> Vec<usize> {
        let n = n.min(self.finest()) as u8;
        self.registered_at
            .iter()
            .enumerate()
            .filter(|&(_, &l)| l <= n)
            .map(|(r, _)| r)
            .collect()
    }

    /// The envelope `w_n` at every sample (rebuilt from the registered peaks).
    pub fn envelope(&self, n: usize) -> Vec<f64> {
        if let Some(e) = &self.envelopes {
            if let Some(w) = e.get(n) {
                return w.clone();
            }
        }
        interpolate_peaks(&self.z, &self.peaks(n))
    }
}

/// The finest level index for a profile of `samples` at `dx`.
pub(crate) fn finest_level(
    spec: LevelSpec,
    dx: f64,
    samples: usize,
) -> Result<usize, EnvelopeError> {
    match spec {
        LevelSpec::Levels(n) => {
            if n > 40 {
                return Err(EnvelopeError::InvalidParameter {
                    name: "levels",
                    value: n as f64,
                    reason: "at most 40 levels (q_0 = 2^N samples)",
                });
            }
            Ok(n)
        }
        LevelSpec::Coarsest(len) => {
            positive_finite(
                "coarsest",
                len,
                "the coarsest search length must be positive and finite",
            )?;
            let want = (len / dx).max(1.0);
            let mut n = 0usize;
            while ((1u64 << n) as f64) < want * (1.0 - 1e-12) && n < 40 {
                n += 1;
            }
            let mut cap = 0usize;
            while (1usize << cap) < samples && cap < 40 {
                cap += 1;
            }
            Ok(n.min(cap))
        }
    }
}

/// The envelope through `peaks` (sorted, non-empty): straight lines between them, flat
/// beyond the first and the last.
pub(crate) fn interpolate_peaks(z: &[f64], peaks: &[usize]) -> Vec<f64> {
    let mut w = vec![0.0; z.len()];
    let Some((&first, &last)) = peaks.first().zip(peaks.last()) else {
        return z.to_vec();
    };
    for v in &mut w[..first] {
        *v = z[first];
    }
    for pair in peaks.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (za, zb) = (z[a], z[b]);
        let span = (b - a) as f64;
        for r in a..b {
            w[r] = za + (zb - za) * (r - a) as f64 / span;
        }
    }
    for v in &mut w[last..] {
        *v = z[last];
    }
    w
}

/// Decomposes one profile (`docs/method.md`, section 2).
///
/// The work is shared across levels (the result is bit for bit that of the level-by-level
/// [`crate::reference::decompose`]):
/// - one pass over the profile, level-0 window after level-0 window, checks the samples,
///   sums the last envelope (the profile itself), builds the window's maxima of every level
///   by pairwise reduction and runs the region up to the window's level-0 peak through every
///   level's registration while it is in cache: the windows that meet a gap's middle third,
///   without data-dependent branches, into the merged peak list in a small buffer, then the
///   level's mean envelope summed over that list in closed form per gap, carried from region
///   to region in the reference's order;
/// - a second pass counts the contact runs and the samples above every level's mean
///   envelope at once (the contact counter).
///
/// Both passes run in parallel (rayon) over chunks of 2^20 samples, with the same result
/// whatever the number of threads: the chunks' sums are added in chunk order, as the
/// reference adds them. The crate docs' "Cost" section gives the measured figures.
///
/// ```
/// use envelope::{decompose, EnvelopeParams, LevelSpec};
/// use profile_core::Profile;
/// let z: Vec<f64> = (0..64).map(|r| (r as f64 * 0.7).sin() * 1e-3).collect();
/// let p = Profile::new(1e-3, z).unwrap();
/// let params = EnvelopeParams { levels: LevelSpec::Levels(6), ..Default::default() };
/// let d = decompose(&p, &params).unwrap();
/// assert_eq!(d.levels.len(), 7);
/// assert_eq!(d.levels[6].q, 1);
/// assert!(d.levels[6].displacement >= d.levels[1].displacement);
/// ```
pub fn decompose(
    profile: &Profile,
    params: &EnvelopeParams,
) -> Result<Decomposition, EnvelopeError> {
    decompose_heights(Heights::Borrowed(&profile.z), profile.dx, params)
}

/// [`decompose`] of a profile given away: its heights become [`Decomposition::z`] (detrended
/// in place when asked) instead of being copied, which saves a pass over the samples and the
/// memory of a second copy. The result is the same, bit for bit.
///
/// ```
/// use envelope::{decompose, decompose_owned, EnvelopeParams};
/// use profile_core::Profile;
/// let z: Vec<f64> = (0..500).map(|r| (r as f64 * 0.37).sin() * 1e-3).collect();
/// let p = Profile::new(1e-4, z).unwrap();
/// let params = EnvelopeParams::default();
/// assert_eq!(decompose(&p, &params).unwrap(), decompose_owned(p, &params).unwrap());
/// ```
pub fn decompose_owned(
    profile: Profile,
    params: &EnvelopeParams,
) -> Result<Decomposition, EnvelopeError> {
    decompose_heights(Heights::Owned(profile.z), profile.dx, params)
}

/// The heights to decompose: borrowed (copied into the result) or owned (moved into it).
enum Heights<'a> {
    Borrowed(&'a [f64]),
    Owned(Vec<f64>),
}

fn decompose_heights(
    heights: Heights<'_>,
    dx: f64,
    params: &EnvelopeParams,
) -> Result<Decomposition, EnvelopeError> {
    let r_len = match &heights {
        Heights::Borrowed(z) => z.len(),
        Heights::Owned(z) => z.len(),
    };
    if r_len < 3 {
        return Err(EnvelopeError::TooShort {
            samples: r_len,
            needed: 3,
        });
    }
    let big_n = finest_level(params.levels, dx, r_len)?;
    // The window maxima are held for two level-0 windows (capped at the profile's length);
    // indices in 32 bits. Beyond either, the level-by-level route.
    let height = big_n.min(ceil_log2(r_len));
    if u32::try_from(r_len).is_err() || height > MAX_BLOCK_LOG2 {
        let profile = match heights {
            Heights::Borrowed(z) => Profile { dx, z: z.to_vec() },
            Heights::Owned(z) => Profile { dx, z },
        };
        return crate::reference::decompose(&profile, params);
    }
    let first_non_finite = |z: &[f64]| z.iter().position(|v| !v.is_finite());
    let mut z = match heights {
        Heights::Borrowed(src) => parallel_copy(src),
        Heights::Owned(z) => z,
    };
    if params.detrend {
        // Detrending spreads a non-finite height over all, so the first one is looked for
        // before.
        if let Some(index) = first_non_finite(&z) {
            return Err(EnvelopeError::NonFinite { index });
        }
        profile_core::clean::remove_trend(&mut z);
    }

    let Walk {
        registered_at,
        means,
        counts,
        min,
        max,
    } = match walk(&z, big_n, height, params.rule) {
        Ok(w) => w,
        Err(()) => {
            let index = first_non_finite(&z).unwrap_or(0);
            return Err(EnvelopeError::NonFinite { index });
        }
    };
    // The envelopes, when asked for, from the registered peaks of every level.
    let envelopes = params.keep_envelopes.then(|| {
        (0..=big_n)
            .map(|n| {
                let peaks: Vec<usize> = (0..r_len)
                    .filter(|&r| registered_at[r] as usize <= n)
                    .collect();
                interpolate_peaks(&z, &peaks)
            })
            .collect::<Vec<_>>()
    });

    let contacts = ContactCounter::new(&means, min, max).count(&z);
    let wbar0 = means[0];
    let mut wbar_prev = wbar0;
    let mut levels = Vec::with_capacity(big_n + 1);
    for n in 0..=big_n {
        let q = 1usize << (big_n - n);
        let wbar = means[n];
        levels.push(Level::from_counts(
            n,
            q,
            counts[n],
            (dx, r_len),
            [wbar0, wbar_prev, wbar],
            contacts[n],
        ));
        wbar_prev = wbar;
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

/// A copy of `src` made in chunks in parallel: fresh memory is mapped a page at a time as it
/// is first written, which costs more than the copy itself, and the threads share that.
fn parallel_copy(src: &[f64]) -> Vec<f64> {
    use rayon::prelude::*;
    if src.len() <= CHUNK_SAMPLES {
        return src.to_vec();
    }
    let mut z = vec![0.0; src.len()];
    z.par_chunks_mut(CHUNK_SAMPLES)
        .zip(src.par_chunks(CHUNK_SAMPLES))
        .for_each(|(to, from)| to.copy_from_slice(from));
    z
}

/// The largest level-0 window (in powers of two) held in the window maxima; its two windows
/// take `24 * 2^MAX_BLOCK_LOG2` bytes.
const MAX_BLOCK_LOG2: usize = 20;

/// The smallest `K` with `2^K >= r`.
pub(crate) fn ceil_log2(r: usize) -> usize {
    let mut k = 0;
    while (1usize << k) < r {
        k += 1;
    }
    k
}

/// What the blocked walk gives: the registration level of every sample, every level's mean
/// envelope and peak count, and the extremes of the heights.
struct Walk {
    registered_at: Vec<u8>,
    means: Vec<f64>,
    counts: Vec<usize>,
    min: f64,
    max: f64,
}

/// Samples of a chunk of the walk: the profile is cut into chunks of `CHUNK_SAMPLES` (whole
/// level-0 windows, at least one), walked in parallel, and the chunks' sums are added in
/// chunk order, so the result does not depend on the number of threads.
pub(crate) const CHUNK_SAMPLES: usize = 1 << 20;

/// Level-0 windows of `2^height` samples in a chunk.
pub(crate) fn chunk_windows(height: usize) -> usize {
    (CHUNK_SAMPLES >> height).max(1)
}

/// Every level's registration in one pass over the profile, level-0 window after level-0
/// window (windows of `2^height` samples, `height = min(N, ceil(log2 R))`: coarser windows
/// all hold the whole profile and add nothing).
///
/// A peak of level 0 stays registered at every level, and a window that holds a registered
/// peak has that peak as its candidate (it is the first highest sample of a window that
/// contains this one), so what any level registers between two consecutive peaks of level 0
/// depends only on the samples between them. So once a window's maxima are built, the
/// region from the previous window's level-0 peak to this one's passes through all the
/// levels while its samples, its maxima and its lists are in cache, and nothing but the
/// heights and `registered_at` is ever as long as the profile.
///
/// For the same reason the profile splits, at the level-0 peaks of every
/// [`chunk_windows`]-th window, into chunks that are walked independently, in parallel
/// ([`walk_chunk`]), each owning the marks from just after its first peak to its last. In a
/// chunk each level's envelope sum is carried from one region to the next in the
/// reference's order, and the chunks' sums are then added in chunk order, as
/// [`crate::reference`] adds its gaps' terms; the profile's own sum (the last level) is taken
/// in the same pass, in four lanes ([`LaneSum`]) a chunk.
///
/// `Err(())` when a height is not finite.
fn walk(z: &[f64], big_n: usize, height: usize, rule: PeakRule) -> Result<Walk, ()> {
    use rayon::prelude::*;
    let r_len = z.len();
    let windows = r_len.div_ceil(1usize << height);
    let per_chunk = chunk_windows(height);
    let chunks = windows.div_ceil(per_chunk);
    // The level-0 peaks that end every chunk but the last (whole windows, found as
    // `WindowMaxima` finds them: the first highest sample).
    let bounds: Vec<usize> = (1..chunks)
        .map(|k| window_top(z, k * per_chunk - 1, height))
        .collect();
    // Zeroed memory is mapped as it is first written, by the chunk that owns it.
    let mut registered_at = vec![0u8; r_len];
    let mut owned: Vec<(usize, &mut [u8])> = Vec::with_capacity(chunks);
    let mut rest: &mut [u8] = &mut registered_at;
    let mut offset = 0;
    for &b in &bounds {
        let (mine, after) = rest.split_at_mut(b + 1 - offset);
        owned.push((offset, mine));
        rest = after;
        offset = b + 1;
    }
    owned.push((offset, rest));
    let parts: Vec<ChunkWalk> = owned
        .into_par_iter()
        .enumerate()
        .map(|(k, (offset, marks))| {
            let first = k * per_chunk;
            let last = ((k + 1) * per_chunk).min(windows);
            pulp::Arch::new().dispatch(ChunkOp {
                z,
                shape: (big_n, height, rule),
                windows: first..last,
                marks: Marks { offset, marks },
            })
        })
        .collect::<Result<_, ()>>()?;

    let mut level0: Vec<u32> = Vec::with_capacity(windows);
    let mut sums = vec![0.0f64; big_n.max(1)];
    let mut peaks = vec![0usize; big_n.max(1)];
    let (mut profile_sum, mut min, mut max) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    for (k, part) in parts.iter().enumerate() {
        level0.extend_from_slice(&part.level0);
        for n in 1..big_n {
            sums[n] = if k == 0 {
                part.sums[n]
            } else {
                sums[n] + part.sums[n]
            };
            peaks[n] += part.peaks[n];
        }
        let (s, lo, hi) = part.stats.finish();
        profile_sum = if k == 0 { s } else { profile_sum + s };
        min = min.min(lo);
        max = max.max(hi);
    }
    let mut means = Vec::with_capacity(big_n + 1);
    let mut counts = Vec::with_capacity(big_n + 1);
    if big_n > 0 {
        means.push(envelope_sum(z, &level0) / r_len as f64);
        counts.push(level0.len());
    }
    for n in 1..big_n {
        means.push(sums[n] / r_len as f64);
        counts.push(peaks[n]);
    }
    means.push(profile_sum / r_len as f64);
    counts.push(r_len);
    Ok(Walk {
        registered_at,
        means,
        counts,
        min,
        max,
    })
}

/// The first highest sample of the whole level-0 window `w` (windows of `2^height`).
fn window_top(z: &[f64], w: usize, height: usize) -> usize {
    let start = w << height;
    let window = &z[start..start + (1usize << height)];
    let highest = window.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    start + window.iter().position(|&v| v == highest).unwrap_or(0)
}

/// The registration marks a chunk owns: `marks[i]` is sample `offset + i`'s.
pub(crate) struct Marks<'a> {
    pub(crate) offset: usize,
    pub(crate) marks: &'a mut [u8],
}

/// What a chunk of the walk gives: its level-0 peaks, every level's envelope sum over its
/// regions and its peaks (each region's last entry left to the next region), and the
/// statistics of its samples.
struct ChunkWalk {
    level0: Vec<u32>,
    sums: Vec<f64>,
    peaks: Vec<usize>,
    stats: Stats,
}

/// [`walk_chunk`] as a [`pulp::WithSimd`] operation, so that the whole chunk's walk is
/// inlined into, and compiled for, the vector extensions the CPU has (the same operations:
/// the same numbers).
struct ChunkOp<'a> {
    z: &'a [f64],
    shape: (usize, usize, PeakRule),
    windows: std::ops::Range<usize>,
    marks: Marks<'a>,
}

impl pulp::WithSimd for ChunkOp<'_> {
    type Output = Result<ChunkWalk, ()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        walk_chunk(self.z, self.shape, self.windows, self.marks)
    }
}

/// The walk ([`walk`]) over the level-0 windows `windows` (a chunk): the regions that end at
/// their peaks, from the peak of the window before (the profile's start for the first
/// chunk), and after the last peak for the last chunk. `marks` holds the samples from just
/// after that first peak to the chunk's last peak (to the profile's end for the last chunk).
#[inline(always)]
fn walk_chunk(
    z: &[f64],
    (big_n, height, rule): (usize, usize, PeakRule),
    windows: std::ops::Range<usize>,
    marks: Marks<'_>,
) -> Result<ChunkWalk, ()> {
    let r_len = z.len();
    let block = 1usize << height;
    let head = windows.start == 0;
    let tail = windows.end == r_len.div_ceil(block);
    let mut maxima = WindowMaxima::new(height);
    let mut level0: Vec<u32> = Vec::with_capacity(windows.len());
    let mut stats = Stats::new();
    let mut sums = vec![0.0f64; big_n.max(1)];
    let mut peaks = vec![0usize; big_n.max(1)];
    // A region spans at most two level-0 windows; its lists, and the candidates written past
    // their ends, fit in a power of two of entries (the registration indexes them masked).
    let list = (2 * block + 4).next_power_of_two();
    let mut cur: Vec<u32> = vec![0; list];
    let mut next: Vec<u32> = vec![0; list];
    // Each level's walk counts the entries of its lists (`Registration::region`), the
    // counts of a region's samples become their registration levels once it is done.
    let mut scratch = Scratch::new(list);
    // The peak before the chunk, from its window's maxima (its samples counted by the chunk
    // before).
    let mut before = None;
    if !head {
        let w = windows.start - 1;
        if !maxima.build(z, w, &mut Stats::new()) {
            return Err(());
        }
        before = Some(maxima.top(w));
    }
    // A region a window, from the peak before to the window's; then, in the last chunk, the
    // region after the last peak. One call site, so that it is inlined.
    for w in windows.start..windows.end + usize::from(tail) {
        // the region's first entries, how many, and whether it holds the profile's start
        // or its end
        let (first, mut len, head, tail) = if w < windows.end {
            if !maxima.build(z, w, &mut stats) {
                return Err(());
            }
            let p = maxima.top(w);
            level0.push(p);
            let region = match before {
                None => ([p, 0], 1, true, false),
                Some(a) => ([a, p], 2, false, false),
            };
            before = Some(p);
            region
        } else {
            ([level0[level0.len() - 1], 0], 1, false, true)
        };
        cur[..len].copy_from_slice(&first[..len]);
        for n in 1..big_n {
            let level = Registration {
                z,
                maxima: maxima.level(big_n - n),
                k: big_n - n,
                rule,
            };
            let done = level.region(
                &cur[..len],
                &mut next,
                &mut sums[n],
                &mut scratch,
                head,
                tail,
            );
            // the region's last entry is the next region's first
            peaks[n] += done - usize::from(!tail);
            std::mem::swap(&mut cur, &mut next);
            len = done;
        }
        // A peak registered at level `n >= 1` is in the lists of the levels `n` to `N - 1`,
        // so `N` less its count is its level; a sample never registered before the last
        // level has the count 0, and the region's level-0 peak (in every list) is set apart.
        // The region's samples: after its first entry (from the profile's start in the head
        // region) to its last (to the profile's end in the tail region).
        let from = if head { 0 } else { first[0] as usize + 1 };
        let to = if tail {
            r_len
        } else {
            cur[len - 1] as usize + 1
        };
        let (from, to) = (from - marks.offset, to - marks.offset);
        scratch.settle(from + marks.offset, &mut marks.marks[from..to], big_n as u8);
        if !tail {
            marks.marks[to - 1] = 0;
        }
    }
    Ok(ChunkWalk {
        level0,
        sums,
        peaks,
        stats,
    })
}

/// The sum of the last envelope, the profile itself (every sample a peak), in four lanes: the
/// sample of index `r` goes to lane `r mod 4` and the lanes are added pairwise at the end, so
/// the additions do not wait on each other and the sum is the same however the samples
/// arrive ([`crate::reference`] sums in one piece).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneSum {
    lanes: [f64; 4],
    /// Index of the next sample.
    next: usize,
}

impl LaneSum {
    pub(crate) fn new() -> Self {
        Self {
            lanes: [0.0; 4],
            next: 0,
        }
    }

    /// Adds the next samples.
    #[inline(always)]
    pub(crate) fn add(&mut self, piece: &[f64]) {
        let mut piece = piece;
        while self.next % 4 != 0 {
            let Some((&v, rest)) = piece.split_first() else {
                return;
            };
            self.lanes[self.next % 4] += v;
            self.next += 1;
            piece = rest;
        }
        let quads = piece.chunks_exact(4);
        let rest = quads.remainder();
        for q in quads {
            for k in 0..4 {
                self.lanes[k] += q[k];
            }
        }
        for (k, &v) in rest.iter().enumerate() {
            self.lanes[k] += v;
        }
        self.next += piece.len();
    }

    /// The sum of the samples added.
    pub(crate) fn total(&self) -> f64 {
        (self.lanes[0] + self.lanes[1]) + (self.lanes[2] + self.lanes[3])
    }
}

/// The extremes, the finiteness and the sum ([`LaneSum`]) of the heights, gathered piece by
/// piece.
pub(crate) struct Stats {
    lo: [f64; 2],
    hi: [f64; 2],
    sum: LaneSum,
}

impl Stats {
    fn new() -> Self {
        Self {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
            sum: LaneSum::new(),
        }
    }

    /// Adds the samples of `piece`; false when one of them is not finite.
    #[inline(always)]
    pub(crate) fn add(&mut self, piece: &[f64]) -> bool {
        let mut nonfinite = 0.0f64;
        for &v in piece {
            self.lo[0] = if v < self.lo[0] { v } else { self.lo[0] };
            self.hi[0] = if v > self.hi[0] { v } else { self.hi[0] };
            // `v * 0` is a zero for finite `v` and NaN otherwise
            nonfinite += v * 0.0;
        }
        self.sum.add(piece);
        nonfinite == 0.0
    }

    /// [`Self::add`] of `piece` (a multiple of four samples, the first at index `start`, a
    /// multiple of four), and the highest of each of its pairs with its index into `pos` and
    /// `val`, in one pass: two pairs a step, each of the four samples in its own lane of the
    /// sum, of the finiteness check and (with the one two on) of the extremes, so that nothing
    /// waits on the step before.
    #[inline(always)]
    pub(crate) fn add_pairs(
        &mut self,
        piece: &[f64],
        start: u32,
        pos: &mut [u32],
        val: &mut [f64],
    ) -> bool {
        debug_assert!(piece.len() % 4 == 0 && start % 4 == 0 && self.sum.next % 4 == 0);
        let mut lo = [self.lo[0], self.lo[1], self.lo[0], self.lo[1]];
        let mut hi = [self.hi[0], self.hi[1], self.hi[0], self.hi[1]];
        let mut nonfinite = [0.0f64; 4];
        let mut sum = self.sum.lanes;
        let highest = |p: &mut u32, v: &mut f64, index: u32, a: f64, b: f64| {
            let right = b > a;
            *p = index + right as u32;
            *v = if right { b } else { a };
        };
        let mut index = start;
        for ((p, v), q) in pos
            .chunks_exact_mut(2)
            .zip(val.chunks_exact_mut(2))
            .zip(piece.chunks_exact(4))
        {
            highest(&mut p[0], &mut v[0], index, q[0], q[1]);
            highest(&mut p[1], &mut v[1], index + 2, q[2], q[3]);
            for k in 0..4 {
                let x = q[k];
                lo[k] = if x < lo[k] { x } else { lo[k] };
                hi[k] = if x > hi[k] { x } else { hi[k] };
                nonfinite[k] += x * 0.0;
                sum[k] += x;
            }
            index += 4;
        }
        self.lo = [lo[0].min(lo[2]), lo[1].min(lo[3])];
        self.hi = [hi[0].max(hi[2]), hi[1].max(hi[3])];
        self.sum.lanes = sum;
        self.sum.next += piece.len();
        nonfinite == [0.0; 4]
    }

    /// The profile's sum, minimum and maximum.
    fn finish(&self) -> (f64, f64, f64) {
        (
            self.sum.total(),
            self.lo[0].min(self.lo[1]),
            self.hi[0].max(self.hi[1]),
        )
    }
}

/// Sum over all samples of the envelope through `peaks` (sorted, non-empty), in closed form
/// per gap.
fn envelope_sum(z: &[f64], peaks: &[u32]) -> f64 {
    let first = peaks[0] as usize;
    let last = peaks[peaks.len() - 1] as usize;
    let mut s = z[first] * first as f64;
    for pair in peaks.windows(2) {
        let (a, b) = (pair[0] as usize, pair[1] as usize);
        let g = (b - a) as f64;
        s += g * z[a] + (z[b] - z[a]) * (g - 1.0) / 2.0;
    }
    s + z[last] * (z.len() - last) as f64
}

/// Counts, for many thresholds at once, the maximal runs of samples strictly above each and
/// the samples in them, in one pass.
///
/// The distinct thresholds are sorted, `u_0 < u_1 < ...`; a sample's rank is the number of
/// thresholds below it, so `z > u_j` exactly when `j < rank`. A run of threshold `j` starts at
/// sample `r` when `rank(r-1) <= j < rank(r)` (with `rank(-1) = 0`), so a histogram of the
/// pairs `(rank(r-1), rank(r))` gives every threshold's runs and samples above. The rank is
/// found through a table over the height range: a monotone bucket map sends every threshold
/// of a lower bucket below a sample and every one of a higher bucket above it, so a bucket
/// that holds no threshold gives the rank outright, and only in one that holds some (rarely
/// one of a sample's) are they compared.
pub(crate) struct ContactCounter {
    /// Distinct thresholds, ascending.
    sorted: Vec<f64>,
    /// For each input threshold, its index in `sorted`.
    index_of: Vec<usize>,
    /// Bucket map: `bucket(z) = min(floor((z - origin) scale), buckets - 1)`.
    origin: f64,
    scale: f64,
    /// For every bucket: the number of thresholds in the buckets below, with [`SHARED`] set
    /// when the bucket holds thresholds itself.
    rank_at: Box<[u8; BUCKETS]>,
}

const BUCKETS: usize = 4096;

/// The flag of a bucket that holds thresholds, whose samples compare against them.
const SHARED: u8 = 0x80;

/// Bits of a rank in the pair histogram: a pair `(a, b)` at `(a << RANK_BITS) | b`. At most
/// `2^RANK_BITS - 1` distinct thresholds (the decomposition has at most 41 levels).
const RANK_BITS: u32 = 6;

/// Entries of one pair histogram.
const SQUARE: usize = 1 << (2 * RANK_BITS);

/// Interleaved pair histograms, so that repeated pairs do not wait on each other.
const WAYS: usize = 4;

impl ContactCounter {
    /// A counter for `thresholds` (finite, at most `2^RANK_BITS` distinct ones less one) over
    /// samples within `[min, max]` (samples outside stay correct, only slower).
    pub(crate) fn new(thresholds: &[f64], min: f64, max: f64) -> Self {
        let mut sorted = thresholds.to_vec();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup_by(|a, b| a == b);
        debug_assert!(sorted.len() < 1 << RANK_BITS);
        let index_of = thresholds
            .iter()
            .map(|t| sorted.partition_point(|u| u < t))
            .collect();
        let span = max - min;
        let scale = if span > 0.0 && (BUCKETS as f64 / span).is_finite() {
            BUCKETS as f64 / span
        } else {
            0.0
        };
        let mut c = Self {
            sorted,
            index_of,
            origin: min,
            scale,
            rank_at: Box::new([0; BUCKETS]),
        };
        let buckets: Vec<usize> = c.sorted.iter().map(|&u| c.bucket(u)).collect();
        for i in 0..BUCKETS {
            let below = buckets.partition_point(|&b| b < i);
            let shared = buckets.partition_point(|&b| b <= i) > below;
            c.rank_at[i] = below as u8 | if shared { SHARED } else { 0 };
        }
        c
    }

    #[inline(always)]
    fn bucket(&self, v: f64) -> usize {
        // Clamped to [0, BUCKETS - 1] and rounded to the nearest integer by adding 2^52 (the
        // integer is then the low bits of the sum): monotone in v, and cheaper than a
        // saturating float-to-integer cast.
        let x = ((v - self.origin) * self.scale).clamp(0.0, (BUCKETS - 1) as f64);
        ((x + 4_503_599_627_370_496.0).to_bits() as usize) & (BUCKETS - 1)
    }

    /// The rank of `v`, whose bucket is `i`.
    #[inline(always)]
    fn rank_in(&self, i: usize, v: f64) -> usize {
        let at = self.rank_at[i & (BUCKETS - 1)];
        if at & SHARED == 0 {
            return at as usize;
        }
        self.rank_shared(at, v)
    }

    /// The rank of `v` in a bucket that holds thresholds (`at` its [`Self::rank_at`] entry):
    /// the thresholds of the buckets above are above `v`, so the count stops at the first
    /// threshold not below it.
    #[cold]
    #[inline(never)]
    fn rank_shared(&self, at: u8, v: f64) -> usize {
        let mut r = (at & !SHARED) as usize;
        while r < self.sorted.len() && v > self.sorted[r] {
            r += 1;
        }
        r
    }

    /// `(runs, samples in runs)` of `z > threshold` for every threshold given to [`Self::new`].
    /// The profile's chunks ([`CHUNK_SAMPLES`]) are counted in parallel, each from the rank
    /// of the sample before it, and their histograms added (integers, so exactly).
    pub(crate) fn count(&self, z: &[f64]) -> Vec<(usize, usize)> {
        use rayon::prelude::*;
        let k = self.sorted.len() + 1;
        let pairs = z
            .par_chunks(CHUNK_SAMPLES)
            .enumerate()
            .map(|(i, piece)| {
                let prev = match (i * CHUNK_SAMPLES).checked_sub(1) {
                    Some(r) => self.rank_in(self.bucket(z[r]), z[r]),
                    None => 0,
                };
                pulp::Arch::new().dispatch(PairsOp {
                    counter: self,
                    z: piece,
                    prev,
                })
            })
            .reduce(
                || vec![0usize; k * k],
                |mut a, b| {
                    for (x, y) in a.iter_mut().zip(b) {
                        *x += y;
                    }
                    a
                },
            );
        // runs[j] = sum over a <= j < b, above[j] = sum over b > j
        let distinct: Vec<(usize, usize)> = (0..k - 1)
            .map(|j| {
                let mut runs = 0;
                let mut above = 0;
                for a in 0..k {
                    for b in j + 1..k {
                        let h = pairs[a * k + b];
                        above += h;
                        if a <= j {
                            runs += h;
                        }
                    }
                }
                (runs, above)
            })
            .collect();
        self.index_of.iter().map(|&j| distinct[j]).collect()
    }

    /// The histogram of the rank pairs `(rank(r-1), rank(r))` of the samples of `z` (at most
    /// [`CHUNK_SAMPLES`], so that counts of 32 bits hold them), the rank before the first
    /// being `prev`; pair `(a, b)` at `a k + b`, `k` ranks.
    #[inline(always)]
    fn pairs(&self, z: &[f64], mut prev: usize) -> Vec<usize> {
        debug_assert!(z.len() <= CHUNK_SAMPLES);
        let k = self.sorted.len() + 1;
        // way `w`'s pair `(a, b)` at `w SQUARE + (a << RANK_BITS | b)`: a fixed offset a
        // way, an index that needs no bounds check
        let mut hist: Box<[u32; WAYS * SQUARE]> = Box::new([0; WAYS * SQUARE]);
        let mut step = |w: usize, v: f64, bucket: u16, hist: &mut [u32; WAYS * SQUARE]| {
            let r = self.rank_in(bucket as usize, v);
            hist[w * SQUARE + (((prev << RANK_BITS) | r) & (SQUARE - 1))] += 1;
            prev = r;
        };
        // The buckets of a block first (a loop without branches, which vectorises), then the
        // ranks and the histogram.
        const BLOCK: usize = 256;
        let mut buckets = [0u16; BLOCK];
        for c in z.chunks(BLOCK) {
            for (b, &v) in buckets.iter_mut().zip(c) {
                *b = self.bucket(v) as u16;
            }
            let quads = c.chunks_exact(WAYS).zip(buckets.chunks_exact(WAYS));
            let tail = c.len() - c.len() % WAYS;
            for (vs, bs) in quads {
                for w in 0..WAYS {
                    step(w, vs[w], bs[w], &mut hist);
                }
            }
            for (&v, &b) in c[tail..].iter().zip(&buckets[tail..]) {
                step(0, v, b, &mut hist);
            }
        }
        let mut pairs = vec![0usize; k * k];
        for (a, row) in pairs.chunks_exact_mut(k).enumerate() {
            for (b, p) in row.iter_mut().enumerate() {
                let i = (a << RANK_BITS) | b;
                *p = (0..WAYS).map(|w| hist[w * SQUARE + i] as usize).sum();
            }
        }
        pairs
    }
}
/// [`ContactCounter::pairs`] as a [`pulp::WithSimd`] operation, compiled for the vector
/// extensions the CPU has.
struct PairsOp<'a> {
    counter: &'a ContactCounter,
    z: &'a [f64],
    prev: usize,
}

impl pulp::WithSimd for PairsOp<'_> {
    type Output = Vec<usize>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        self.counter.pairs(self.z, self.prev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(n: usize) -> EnvelopeParams {
        EnvelopeParams {
            levels: LevelSpec::Levels(n),
            detrend: false,
            keep_envelopes: true,
            rule: PeakRule::MiddleThird,
        }
    }

    #[test]
    fn hand_worked_thirteen_samples() {
        // Figure 5's layout: 13 samples, q = 4, 2, 1 at N = 2.
        let z = vec![5., 1., 0., 2., 1., 4., 0., 1., 3., 0., 0., 2., 1.];
        let p = Profile::new(1.0, z.clone()).unwrap();
        let d = decompose(&p, &params(2)).unwrap();
        // level 0 (q=4): windows [0,4) [4,8) [8,12) [12,13): maxima 0, 5, 8, 12
        assert_eq!(d.peaks(0), vec![0, 5, 8, 12]);
        // level 1 (q=2): candidates 0,3,5,7,8,11,12; 3 lies in [0,5]: 3*3=9 >= 5, 9 <= 10 -> in;
        // 7 in [5,8]: 3*2=6 >= 3, 6 <= 6 -> in; 11 in [8,12]: 3*3=9 >= 4, 9 <= 8 -> out.
        assert_eq!(d.peaks(1), vec![0, 3, 5, 7, 8, 12]);
        assert_eq!(d.peaks(2).len(), 13);
        assert_eq!(d.envelope(2), z);
        // mean envelope of level 0 by direct summation
        let w0 = d.envelope(0);
        let mean0 = w0.iter().sum::<f64>() / 13.0;
        assert!((d.levels[0].mean_envelope - mean0).abs() < 1e-12);
        assert!((d.levels[2].mean_envelope - z.iter().sum::<f64>() / 13.0).abs() < 1e-12);
        assert!((d.levels[2].displacement - (d.levels[1].step + d.levels[2].step)).abs() < 1e-12);
    }

    /// A non-finite height (the fields are public, so `Profile::new`'s check can be bypassed)
    /// is refused with the index of the first one, detrended or not, as the reference does.
    #[test]
    fn non_finite_heights_are_refused_with_the_first_index() {
        for (bad, at) in [(f64::NAN, 5), (f64::INFINITY, 9), (f64::NEG_INFINITY, 16)] {
            let mut z: Vec<f64> = (0..17).map(|r| (r as f64 * 0.3).sin()).collect();
            z[at] = bad;
            if at < 16 {
                z[16] = f64::NAN;
            }
            let p = Profile { dx: 1e-3, z };
            for detrend in [false, true] {
                let params = EnvelopeParams {
                    detrend,
                    ..params(3)
                };
                for result in [
                    decompose(&p, &params),
                    decompose_owned(p.clone(), &params),
                    crate::reference::decompose(&p, &params),
                ] {
                    match result {
                        Err(EnvelopeError::NonFinite { index }) => assert_eq!(index, at),
                        other => panic!("{bad} at {at}: {other:?}"),
                    }
                }
            }
        }
    }

    /// The lane sum does not depend on how the samples are cut into pieces, and it is the
    /// plain sum to rounding.
    #[test]
    fn lane_sum_is_the_same_in_any_pieces() {
        let z: Vec<f64> = (0..1001)
            .map(|r| (r as f64 * 0.37).sin() * 1e-3 + 2e-3)
            .collect();
        let mut whole = LaneSum::new();
        whole.add(&z);
        for cut in [1usize, 2, 3, 5, 8, 64, 333] {
            let mut pieces = LaneSum::new();
            for piece in z.chunks(cut) {
                pieces.add(piece);
            }
            assert_eq!(
                pieces.total().to_bits(),
                whole.total().to_bits(),
                "pieces of {cut}"
            );
        }
        let plain: f64 = z.iter().sum();
        assert!((whole.total() - plain).abs() <= 1e-15 * plain.abs() * 10.0);
        assert_ne!(whole.total(), 0.0);
    }

    #[test]
    fn contact_runs_are_strict() {
        let z = [0., 1., 1., 0., 1., 2.];
        let c = ContactCounter::new(&[1.0, 0.5, 1.0, 3.0, -1.0], 0.0, 2.0).count(&z);
        assert_eq!(c, vec![(1, 1), (2, 4), (1, 1), (0, 0), (1, 6)]);
        assert_eq!(
            ContactCounter::new(&[0.5], 0.0, 0.0).count(&[0., 0.]),
            vec![(0, 0)]
        );
    }

    /// Many thresholds against one at a time, with thresholds sharing buckets, equal ones, and
    /// samples outside the range the table was built for.
    #[test]
    fn contact_counter_matches_one_threshold_at_a_time() {
        let z: Vec<f64> = (0..5000)
            .map(|r| ((r * 7919) % 1013) as f64 * 1e-3 - 0.3)
            .collect();
        let mut t: Vec<f64> = (0..30).map(|j| 0.02 * j as f64 - 0.2).collect();
        t.extend([0.1000001, 0.1000002, 0.1, 0.1, 0.7, z[17], z[100]]);
        for (lo, hi) in [(-0.3, 0.712), (0.0, 0.5), (0.1, 0.1)] {
            let c = ContactCounter::new(&t, lo, hi).count(&z);
            for (j, &tj) in t.iter().enumerate() {
                assert_eq!(
                    c[j],
                    crate::reference::contact_runs(&z, tj),
                    "threshold {tj}"
                );
            }
        }
    }
}

#[cfg(test)]
mod rule_tests {
    use super::*;

    /// Where the two rules differ. Level 0 (q = 8) registers 0 (z = 0) and 15 (z = 10). At
    /// level 1 (q = 4) the candidate 9 (z = 9) lies in the middle third of (0, 15)
    /// (3*9 = 27 in [15, 30]) but stands above the chord, which is 6 there. The plain rule
    /// registers it and the mean envelope rises: a negative step (-1.40625, summed by hand:
    /// wbar_0 = 80/16, wbar_1 = 102.5/16). The ordered rule refuses it.
    #[test]
    fn ordered_rule_refuses_a_peak_above_the_chord() {
        let mut z = vec![-1.0; 16];
        z[0] = 0.0;
        z[9] = 9.0;
        z[15] = 10.0;
        let p = Profile::new(1.0, z).unwrap();
        let run = |rule| {
            decompose(
                &p,
                &EnvelopeParams {
                    levels: LevelSpec::Levels(3),
                    detrend: false,
                    keep_envelopes: false,
                    rule,
                },
            )
            .unwrap()
        };
        let plain = run(PeakRule::MiddleThird);
        let ordered = run(PeakRule::Ordered);
        assert_eq!(plain.peaks(0), vec![0, 15]);
        assert_eq!(plain.peaks(1), vec![0, 9, 15]);
        assert_eq!(ordered.peaks(1), vec![0, 15]);
        assert!((plain.levels[0].mean_envelope - 5.0).abs() < 1e-12);
        assert!((plain.levels[1].step - (80.0 - 102.5) / 16.0).abs() < 1e-12);
        assert_eq!(ordered.levels[1].step, 0.0);
        for l in &ordered.levels[..ordered.finest()] {
            assert!(l.step >= 0.0, "ordered step {} at level {}", l.step, l.n);
        }
    }
}
