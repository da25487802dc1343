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
//! [`decompose`] shares the work across levels: one pass over the samples gives the maxima of
//! blocks of eight (and the last level's mean), the coarser window maxima follow by pairwise
//! reduction (`R/4` values), a level's registration looks only at the windows meeting the
//! middle thirds of the previous level's gaps (`O(peaks + R/q_n)`), the mean envelope is
//! summed in closed form per gap (`O(peaks)`), and one last pass counts the contact runs and
//! bearing samples of every level at once. The level-by-level [`reference`] takes about a
//! dozen passes a level. Both give the same numbers bit for bit (`tests/it/same_as_reference.rs`).
//!
//! Measured with
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3`
//! (12 levels: 0.2 m coarsest search at 0.1 mm; `vector_max` is a maximum with eight
//! accumulators, one pass at memory speed). The first table was measured on the quiet 2-core
//! machine before this implementation; the second while the machine ran about 15 other
//! jobs (load average 15 on 2 cores), so only its ratios mean something:
//!
//! | samples | reference (quiet) | streaming max (quiet) | ratio |
//! |---|---|---|---|
//! | 10^5 | 15.9 ms | 0.18 ms | 86 |
//! | 10^7 | 1.12 s | 17.5 ms | 64 |
//!
//! | samples, loaded machine | decompose | reference | vector_max | decompose / vector_max |
//! |---|---|---|---|---|
//! | 10^5 | 59.9 ms | 145 ms | 0.34 ms | 178 |
//! | 10^7 | 9.5 s | (19 s, estimate from warm-up) | not measured | |
//!
//! Measured again with
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3 'envelope_search/(decompose|vector_max)/(1000000|10000000)$'`,
//! with the machine at load average 12 to 14 on its 2 cores (`uptime`; four other helpers
//! building), so again only the ratios mean something, and those only to a factor of about 2:
//!
//! | samples | decompose | vector_max | decompose / vector_max |
//! |---|---|---|---|
//! | 10^6, before the one-pass window maximum | 330 ms | 5.4 ms | 61 |
//! | 10^7, before | 6.99 s | 112 ms | 62 |
//! | 10^6, after | 223 ms | 9.1 ms | 24 (vector_max noisy) |
//! | 10^7, after | 2.68 s | 47.7 ms | 56 |
//!
//! Where the time goes (10^6 samples, 12 levels, one loaded run timed per phase): copying the
//! profile 9 %, the first scan (block maxima and the last level's sum) 6 %, the pyramid 4 %,
//! the registrations of the levels 40 %, the per-level closed-form sums 13 %, the one-pass
//! contact counter 9 %, the rest allocation and page faults. The registration is branchy
//! (whether a window's highest sample lies in a gap's middle third depends on the data), and
//! the closed-form sums are chains of dependent additions that must keep the reference's
//! order to stay bit for bit equal. The goal of 10 vectorised passes is not met.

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
