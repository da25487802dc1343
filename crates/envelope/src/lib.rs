//! # envelope: peak-envelope decomposition of a road profile
//!
//! Section 3 of Pinnington, "Tyre contact forces on a particulate road surface", as read in
//! `docs/method.md` section 2. A profile `z_r`, `r = 0..R-1`, spacing `dx`, is searched at
//! levels `n = 0..N` with search intervals (eq. 5a,b)
//!
//! $$ q_n = 2^{N-n}, \qquad L_{sn} = q_n\ \delta x, $$
//!
//! so `q_N = 1`. Level `n` cuts the profile into windows `[m q_n, (m+1) q_n)` and takes the
//! highest sample of each (lowest index on ties) as a candidate. Level 0 registers all its
//! candidates; at `n >= 1` a candidate `c` is registered when it lies in the middle third of the
//! gap between its neighbouring peaks `a < c < b` registered at level `n-1`
//! (`a = 0` before the first, `b = R-1` after the last), tested in integers:
//!
//! $$ 3(c-a) \ge b-a \quad\text{and}\quad 3(c-a) \le 2(b-a). $$
//!
//! Peaks stay registered at every finer level, and at `n = N` every sample is registered, so
//! the last envelope is the profile itself. The envelope `w_n(x)` is the straight-line
//! interpolation through the registered peaks, held flat beyond the first and the last.
//! Components (eq. 6) `w~_n = w_n - w_{n-1}`; the mean envelope `wbar_n` is the average of
//! `w_n` over the `R` samples, the step (eq. 7) and the mean displacement (eq. 11) are
//!
//! $$ W_n = \bar w_{n-1} - \bar w_n, \qquad \bar w_n^{disp} = \sum_{k=1}^{n} W_k
//!    = \bar w_0 - \bar w_n . $$
//!
//! The contacts at level `n` are the maximal runs of samples with `z > wbar_n` (strict):
//! `d_n = (samples in runs) dx / runs`, `L_n = R dx / runs`; with no run `d_n = 0` and
//! `L_n = R dx`.
//!
//! ## Cost
//! [`decompose`] shares the work across levels and reads the profile twice:
//! - one pass, level-0 window after level-0 window: the window's samples are checked to be
//!   finite, summed for the last envelope (the profile itself: sample `r` into lane `r mod 4`
//!   of four sums added pairwise at the end, so that the additions do not wait on each other;
//!   the reference sums its last level the same way) and their extremes taken, in the loop
//!   that takes the highest of every pair; the highest
//!   sample of every coarser window follows by pairwise reduction, kept for two level-0
//!   windows (`WindowMaxima`, 24 bytes a sample of a window, so nothing as long as the profile
//!   but the heights and `registered_at`);
//! - in the same pass, the region between the previous level-0 peak and this window's goes
//!   through every level's registration while its samples, its maxima and its lists are in
//!   cache. That is exact: a level-0 peak stays registered at every level, and a window that
//!   holds a registered peak has it as its candidate (the first highest sample of a window
//!   that contains it), so what a level registers between two level-0 peaks depends only on
//!   the samples between them. A region's level walks its gaps; a gap's middle third takes
//!   one multiplication (`f = floor(2d/3)`, the third `[b - f, a + f]`), three windows a gap
//!   meeting it are tested without a branch (more only when the gap is long), each candidate
//!   written past the end of the merged list and kept by advancing its length. Then the kept
//!   list's heights are gathered and its entries counted, every gap's closed-form term is
//!   computed in a loop that vectorises, and the terms are added to the level's envelope sum
//!   one after the other, carried from region to region in the reference's order (the same
//!   operations on the same numbers as one loop), so a dropped candidate costs no
//!   arithmetic. A peak registered at level `n` is in the lists of the levels `n` to `N - 1`,
//!   so once a region's levels are done its samples' counts become their registration
//!   levels, `N` less the count (the level-0 peak, in every list, 0);
//! - a second pass counts the contact runs and bearing samples of every level at once. It
//!   cannot join the first: its thresholds are the mean envelopes of the whole profile. A
//!   sample's rank among the thresholds comes from a table over the height range, one load
//!   (a flag sends the rare bucket that holds a threshold to the comparisons), and one
//!   increment of a pair histogram.
//!
//! Both passes run in parallel (rayon) on a profile of more than 2^20 samples. The first
//! cuts it at the level-0 peaks of every 2^20-th sample's window, since what a level
//! registers between two level-0 peaks depends only on the samples between them: each chunk
//! is walked on its own, owning the registration levels between its first peak and its last,
//! and the chunks' envelope sums are added in chunk order (the reference adds its terms in
//! the same chunks, so the two stay equal bit for bit and the result does not depend on the
//! number of threads; a profile of one chunk is summed term after term). The
//! second counts chunks of samples from the rank of the sample before each, and adds their
//! histograms (integers). Both are compiled for the CPU's vector extensions through `pulp`'s
//! runtime dispatch (AVX2 where there is one: the same operations, the same numbers).
//!
//! A level-0 window longer than 2^20 samples (a profile of more than 2^20 samples searched
//! from more than 2^20 spacings) would make those two windows' maxima larger than a cache,
//! and such a search takes the level-by-level [`reference`](mod@reference), as a profile
//! of 2^32 samples or more does.
//!
//! [`decompose_owned`] takes the profile by value and moves its heights into the result; the
//! borrowing [`decompose`] copies them first. The level-by-level
//! [`reference`](mod@reference) takes about a dozen passes a level. All three give the same
//! numbers bit for bit (`tests/it/same_as_reference.rs`).
//!
//! Measured on a quiet 2-core build machine (AMD EPYC at 2.45 GHz, AVX2), the same command
//! as below run twice: `decompose_owned` 54.5 and 65.8 ms on 10^7 samples against
//! `vector_max` 6.6 and 7.4 ms (8.3 and 8.9 one-core vectorised passes; a third run 64.9
//! against 6.6 ms, 9.8 passes), `vector_max_parallel` 3.6 to 3.9 ms, `decompose` 99 to
//! 120 ms, `copy` 71 to 78 ms, the level-by-level `reference` 0.78 to 0.80 s; the
//! `cpu_time` example below (10^7 samples, 10 calls): `decompose_owned` 43.8 ms wall and
//! 77 ms CPU a call, 7.1 one-core passes. So on this machine the decomposition of 10^7
//! samples takes about 60 ms, the wall time of 7 to 10 one-core vectorised passes, and 14
//! to 17 two-core ones.
//!
//! Measured with criterion on the previous build machine, a 2.0 GHz Xeon shared with other
//! work (load average 1.1 to 2.8; 12 levels: 0.2 m coarsest search at 0.1 mm), this
//! walk's bench binary and the previous one's run alternately, twice each:
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3 'envelope_search/(decompose|decompose_owned|vector_max|vector_max_parallel|copy)/10000000$'`
//! gives, on 10^7 samples, `decompose_owned` 122 and 125 ms (the previous walk 134 ms in the
//! same alternation, after a first run disturbed by a build; 103 to 121 ms when it was measured
//! on a quiet machine), `vector_max` (the maximum with eight accumulators on one core, the
//! floor of any pass over the samples) 13.8 to 14.9 ms and `vector_max_parallel` (the same
//! maximum over chunks of 2^20 samples on every core) 7.8 ms; in an earlier run on the same
//! machine `decompose` 185 ms and `copy` (the samples into fresh memory) 114 ms. So the
//! decomposition of 10^7 samples takes the wall time of about 9 one-core vectorised passes
//! and 16 two-core ones (one core does not saturate the memory, so the two-core maximum is
//! 1.8 times faster): within 10 one-core passes, not within 10 two-core ones. On 10^6 samples (one chunk, one
//! core) `decompose_owned` takes 21.7 and 22.2 ms (the previous walk 23.1 and 25.4 ms). The
//! level-by-level [`reference`](mod@reference) (the bench's `reference`) took 1.12 s on
//! 10^7 samples and 15.9 ms on 10^5.
//!
//! In CPU time (every thread's, rayon's waiting included) and wall time,
//! `cargo run --profile bench -p envelope --example cpu_time -- 10000000 10` (and
//! `1000000 100`), two runs each, one after the other (a second wall time of 10^7 samples,
//! taken while another process held a core, left out):
//!
//! | samples | time | `decompose` | `decompose_owned` | copy into fresh memory | `vector_max` | `vector_max_parallel` | `decompose_owned` / `vector_max` | `decompose_owned` / `vector_max_parallel` |
//! |---|---|---|---|---|---|---|---|---|
//! | 10^6 (one chunk) | CPU | 23.3 ms | 21.6 to 23.3 ms | 1.5 to 2.0 ms | 0.80 to 0.86 ms | 0.56 to 0.61 ms | 27 | 35 to 42 |
//! | 10^7 | CPU | 330 to 338 ms | 218 to 234 ms | 109 to 112 ms | 14.0 to 14.6 ms | 14.3 to 14.8 ms | 16 | 15 to 16 |
//! | 10^7 | wall | 191 ms | 131 ms | 112 ms | 14.8 ms | 9.7 ms | 8.9 | 13.5 |
//!
//! The borrowing [`decompose`] costs more than `decompose_owned`: the copy that its result
//! holds is 8 passes alone (fresh memory is mapped a page at a time, and a page fault costs
//! some 5 us on this virtual machine; the copy is made in parallel chunks too), so
//! `decompose_owned` is the bench's headline case and both stay in the bench.
//!
//! Where the time goes (10^7 samples, 12 levels; `valgrind --tool=callgrind` of the
//! example, 59 instructions a sample, against 78 for the previous walk, and `perf record`):
//! - the gaps' loop 17.7 instructions a sample (0.31 gaps a sample over the levels, half of
//!   them at the finest level, whose gaps are 6 samples long; about 50 instructions a gap);
//! - the kept lists' heights, counts, terms and in-order sums about 7 (0.65 entries a sample
//!   over the levels), the window maxima's pairwise reduction about 4, the first pass's pair
//!   maxima, extremes and lane sum about 7, the regions' own bookkeeping about 4;
//! - the contact counter 13.3 (a bucket computed four samples at a time, then a table load
//!   and a histogram increment a sample; it reads the profile from memory again).
//!
//! A quarter fewer instructions bought less than a tenth of the time: the walk is bound less
//! by its instructions than by waiting on memory. `perf` (this virtual machine has no
//! hardware counters, so by time only) puts a third of the walk's time on the loads that
//! gather a kept list's heights (a region's samples, its windows' maxima and its lists
//! together exceed the first-level cache), and the terms' additions in the reference's order
//! wait on each other (four cycles an entry). Carrying the heights in the lists instead of
//! gathering them was tried and measured no faster, with more instructions.

mod decompose;
mod long_wave;
pub mod reference;
mod register;
mod segments;

pub use decompose::{
    Decomposition, EnvelopeParams, Level, LevelSpec, PeakRule, decompose, decompose_owned,
};
pub use long_wave::{LongWave, long_wave, natural_cubic_spline};
pub use segments::{
    LevelSpread, SegmentSpec, SegmentStream, SegmentedDecomposition, StreamSegment,
    decompose_segmented, summarise,
};

/// Errors of the decomposition.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvelopeError {
    /// The profile is too short to decompose.
    #[error(
        "profile too short for the envelope decomposition: {samples} samples, at least {needed} needed"
    )]
    TooShort {
        /// Samples available.
        samples: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A parameter is out of range.
    #[error("invalid envelope parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name (CLI flag or field).
        name: &'static str,
        /// Value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A height is not finite.
    #[error("non-finite height at sample {index}")]
    NonFinite {
        /// Sample index.
        index: usize,
    },
}

/// `value` when it is finite and positive, else [`EnvelopeError::InvalidParameter`] naming it with `reason`.
pub(crate) fn positive_finite(
    name: &'static str,
    value: f64,
    reason: &'static str,
) -> Result<f64, EnvelopeError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(EnvelopeError::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}
