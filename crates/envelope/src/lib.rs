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
//!   the samples between them. A region's level walks its gaps; three windows a gap meeting
//!   the middle third are tested without a branch (more only when the gap is long), each
//!   candidate written past the end of the merged list and kept by advancing its length; one
//!   walk over the kept list then adds every gap's closed-form term to the level's envelope
//!   sum, carried from region to region in the reference's order, and marks the new peaks
//!   (a peak keeps the lowest level that registered it), so a dropped candidate costs no
//!   arithmetic;
//! - a second pass counts the contact runs and bearing samples of every level at once. It
//!   cannot join the first: its thresholds are the mean envelopes of the whole profile.
//!
//! Both passes run in parallel (rayon) on a profile of more than 2^20 samples. The first
//! cuts it at the level-0 peaks of every 2^20-th sample's window, since what a level
//! registers between two level-0 peaks depends only on the samples between them: each chunk
//! is walked on its own, owning the registration marks between its first peak and its last,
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
//! Measured with criterion on the quiet 2-core machine (load average 1.1 to 1.2; 12 levels:
//! 0.2 m coarsest search at 0.1 mm):
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3 'envelope_search/(decompose|decompose_owned|vector_max|vector_max_parallel|copy)/10000000$'`
//! gives, on 10^7 samples, `decompose_owned` 121 ms, `decompose` 202 ms, `vector_max` (the
//! maximum with eight accumulators on one core, the floor of any pass over the samples)
//! 12.9 ms, `vector_max_parallel` (the same maximum over chunks of 2^20 samples on every
//! core) 7.8 ms and `copy` (the samples into fresh memory) 98 ms: the decomposition of 10^7
//! samples takes the wall time of 9.4 one-core vectorised passes, and of 15 two-core ones
//! (one core does not saturate the memory, so the two-core maximum is 1.7 times faster).
//! The level-by-level [`reference`](mod@reference) (the bench's `reference`) took 1.12 s on
//! 10^7 samples and 15.9 ms on 10^5.
//!
//! In CPU time (every thread's, rayon's waiting included) and wall time,
//! `cargo run --profile bench -p envelope --example cpu_time -- 10000000 10` (and
//! `1000000 100`), two runs each on the same quiet machine:
//!
//! | samples | time | `decompose` | `decompose_owned` | copy into fresh memory | `vector_max` | `vector_max_parallel` | `decompose_owned` / `vector_max` | `decompose_owned` / `vector_max_parallel` |
//! |---|---|---|---|---|---|---|---|---|
//! | 10^6 (one chunk) | CPU | 25.4 ms | 23.5 ms | 2.3 ms | 0.91 ms | 0.72 ms | 26 | 33 |
//! | 10^7 | CPU | 288 to 342 ms | 197 to 217 ms | 104 to 107 ms | 13.5 to 14.0 ms | 13.8 to 14.8 ms | 15 to 16 | 14 to 15 |
//! | 10^7 | wall | 158 to 188 ms | 103 to 116 ms | 105 to 110 ms | 13.6 to 14.0 ms | 7.4 to 7.8 ms | 7.6 to 8.3 | 14 to 15 |
//!
//! The borrowing [`decompose`] costs more than `decompose_owned`: the copy that its result
//! holds is 8 passes alone (fresh memory is mapped a page at a time, and a page fault costs
//! some 5 us on this virtual machine; the copy is made in parallel chunks too), so
//! `decompose_owned` is the bench's headline case and both stay in the bench.
//!
//! Where the time goes (10^7 samples, 12 levels; `perf record` and `valgrind
//! --tool=callgrind` of the example, about 78 instructions a sample): the registrations
//! about 58 instructions a sample and 7 passes (the fine levels have a gap every six
//! samples; each kept entry's closed-form term joins its level's sum in the reference's
//! order), the contact counter about 18 instructions and 4 passes (a rank through a bucket
//! table and a pair histogram, a sample at a time; it reads the profile from memory again,
//! since its thresholds are the mean envelopes of the whole profile), the first pass's pair
//! maxima, extremes and lane sum about 2.6 passes, the page faults of `registered_at` about 1.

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
