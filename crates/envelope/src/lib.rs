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
//! The candidates of all levels come from one bottom-up pairwise reduction (`O(R)` in all);
//! registration is a merge of the candidates with the previous level's peaks
//! (`O(R / q_n + peaks)`); the mean envelope is summed in closed form per peak gap
//! (`O(peaks)`); the contact runs take one pass over the samples. A level therefore costs one
//! pass over the samples plus lower-order terms, and the whole decomposition
//! `O(R log2 R)` time with `O(R)` memory (the envelopes themselves are rebuilt on request from
//! the per-sample registration level, one byte a sample).
//! The ratio to a plain streaming maximum is measured by
//! `cargo bench -p envelope --bench envelope_search` (12 levels: 0.2 m coarsest search at
//! 0.1 mm). Measured on the 2-core development machine while other builds were running, so
//! the absolute times are pessimistic:
//!
//! | samples | decompose | streaming max | ratio | per level |
//! |---|---|---|---|---|
//! | 10^5 | 15.9 ms | 0.18 ms | 86 | 7 |
//! | 10^6 | 198 ms | 2.6 ms | 76 | 6 |
//! | 10^7 | 3.2 s | 45 ms | 72 | 6 |
//!
//! So a level costs about six streaming passes (the window maxima, the contact runs, the merge
//! of the peak lists); the 10^6 and 10^7 rows were measured before the branch-free window
//! maximum, which took 26 % off the 10^5 row.

mod decompose;
mod long_wave;
pub mod reference;
mod segments;

pub use decompose::{Decomposition, EnvelopeParams, Level, LevelSpec, PeakRule, decompose};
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
