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
//! [`decompose`] shares the work across levels:
//! - one pass over the samples copies them into the result, checks that they are finite, takes
//!   the maximum of every block of eight and the extremes, and sums the last envelope (the
//!   profile itself) in the reference's order; [`decompose_owned`] takes the profile by value
//!   and moves its heights into the result instead of copying them;
//! - the coarser window maxima follow by pairwise reduction (`R/4` values);
//! - a level's registration walks the gaps between the previous level's peaks. A gap's middle
//!   third meets a first and a last window, whose candidates are tested, and windows between
//!   them, whose candidates lie inside it. The candidate of a window of 2, 4 or 8 samples is a
//!   fixed tournament over its samples, that of a coarser window a descent of the pyramid
//!   that picks a child by the comparison's value; no branch depends on the data. Every
//!   candidate is written past the end of the merged list and kept by advancing the length,
//!   and the level's mean envelope is summed in closed form per gap in the same walk, in the
//!   reference's order (a dropped candidate adds `-0.0`, which changes no float). The last
//!   registered level keeps no list, only its sum and count;
//! - one last pass counts the contact runs and bearing samples of every level at once.
//!
//! The level-by-level [`reference`](mod@reference) takes about a dozen passes a level. All three give the same
//! numbers bit for bit (`tests/it/same_as_reference.rs`).
//!
//! Measured on the quiet 2-core machine before the shared-work implementation, with
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3`
//! (12 levels: 0.2 m coarsest search at 0.1 mm; the streaming max is
//! `fold(f64::MIN, f64::max)`, which does not vectorise):
//!
//! | samples | reference (quiet) | streaming max (quiet) | ratio |
//! |---|---|---|---|
//! | 10^5 | 15.9 ms | 0.18 ms | 86 |
//! | 10^7 | 1.12 s | 17.5 ms | 64 |
//!
//! The present implementation against the one before it (the one-pass window maximum, the
//! registration scanning each gap's windows with branches, a separate pass for the finiteness
//! check and for the copy), measured in turn on the 2-core machine at load average 5 to 9
//! (`uptime`; other builds running). Criterion's wall times scattered by a factor of two
//! between runs there, so the table gives CPU time (the thread's user + system time, page
//! faults included), from
//! `cargo run --profile bench -p envelope --example cpu_time -- 10000000 10` (and
//! `1000000 100`), two runs each; `vector_max` is the bench's maximum with eight accumulators,
//! the floor of any pass over the samples:
//!
//! | samples | before | `decompose` | `decompose_owned` | copy into fresh memory | `vector_max` | `decompose` / `vector_max` | `decompose_owned` / `vector_max` |
//! |---|---|---|---|---|---|---|---|
//! | 10^6 | 69 to 80 ms | 33 to 52 ms | 32 to 49 ms | 1.6 to 3.0 ms | 0.87 to 1.6 ms | 33 to 38 | 30 to 37 |
//! | 10^7 | 709 to 770 ms | 581 to 636 ms | 466 to 522 ms | 116 to 125 ms | 13.2 to 15.0 ms | 42 to 44 | 35 |
//!
//! Criterion (wall time, the same runs' conditions, medians):
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3 'envelope_search/(decompose|decompose_owned|vector_max|copy)/(1000000|10000000)$'`
//! gave at 10^6 `decompose` 43 ms (the build before: 126 ms in the run just before it, 62 ms
//! half an hour earlier), `decompose_owned` 42 ms, `vector_max` 0.80 ms, `copy` 2.0 ms; at
//! 10^7 `decompose` 0.68 to 1.4 s (the build before: 0.83 to 0.93 s), `decompose_owned`
//! 0.77 s, `vector_max` 22 ms, `copy` 0.18 to 0.20 s.
//!
//! **The goal of 10 vectorised passes is not met**: the decomposition of 10^7 samples costs
//! about 35 (`decompose_owned`) to 43 (`decompose`) of them in CPU time, against 50 to 55
//! before, and about 35 at 10^6 (against some 80 before). The copy that the borrowing
//! [`decompose`] puts in its result alone costs 8 passes here: fresh memory is mapped a page
//! at a time, and a page fault costs some 5 us on this virtual machine.
//!
//! Where the time goes now (10^7 samples, 12 levels, four calls timed per phase, wall time at
//! load average 7): the first scan and the copy 18 %, the registrations 64 % (the finest level,
//! windows of two samples, 15 %; the next 12 %; then 7, 7, 7, 5, 4, 3, 2, 2 %), the contact
//! counter 13 %, the pyramid 3 %, the allocation of `registered_at` 3 %. The registrations of
//! the fine levels each stream through all the samples (the gaps are a few samples long) and
//! write the merged list into fresh memory; the envelope sums are chains of dependent
//! additions that must keep the reference's order to stay bit for bit equal (the profile's
//! own sum alone is `R` additions in a row). What would go further: the levels' walks run
//! together over blocks of the profile that stay in cache (each level consumes the previous
//! level's list as it is written, so no list reaches memory), and the buffers kept from one
//! level to the next.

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
