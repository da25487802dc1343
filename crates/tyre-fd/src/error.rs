//! The error type of the crate.

use profile_core::limits::Num;

/// Errors of the finite-difference tyre model. Every variant names the parameter or input at
/// fault, with the value that was refused.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FdError {
    /// The rolling speed is at or above the free belt wave speed `c = sqrt(N/M)`: the steady
    /// belt equation (eq. 16) has no decaying solution.
    #[error(
        "rolling speed {} m/s is at or above the belt wave speed {} m/s (c = sqrt(N/M)): no steady rolling solution",
        Num(*.speed),
        Num(*.wave_speed)
    )]
    SpeedAtOrAboveWaveSpeed {
        /// Rolling speed c_r (m/s).
        speed: f64,
        /// Free belt wave speed c (m/s).
        wave_speed: f64,
    },
    /// A parameter is out of its physical range.
    #[error("invalid parameter {name} = {}: {reason}", Num(*.value))]
    InvalidParameter {
        /// Parameter name as in the parameter structs (and the CLI flag).
        name: &'static str,
        /// Value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A size derived from the parameters exceeds a run budget ([`crate::limits`]).
    #[error("{what}: {} asked, the limit is {}; {hint}", Num(*.asked), Num(*.limit))]
    OverBudget {
        /// What is counted.
        what: &'static str,
        /// The count the run would need.
        asked: f64,
        /// The limit.
        limit: f64,
        /// What to change.
        hint: &'static str,
    },
    /// The tyre parameters were refused by contact-mech.
    #[error(transparent)]
    Tyre(#[from] contact_mech::ContactError),
    /// The envelope decomposition of a track failed.
    #[error(transparent)]
    Envelope(#[from] envelope::EnvelopeError),
    /// The wheel load cannot be reached within the small-displacement range of the model.
    #[error(
        "wheel load {} N is out of range: an approach of {} m only carries {} N ({reason})",
        Num(*.load),
        Num(*.approach),
        Num(*.reached)
    )]
    LoadOutOfRange {
        /// Requested wheel load (N).
        load: f64,
        /// Largest approach tried (m).
        approach: f64,
        /// Load carried at that approach (N).
        reached: f64,
        /// Why the search stopped.
        reason: &'static str,
    },
    /// The contact active set did not reach a fixed point.
    #[error(
        "contact active set did not settle after {iterations} iterations ({changed} nodes still changing)"
    )]
    ActiveSetNotConverged {
        /// Iterations done.
        iterations: usize,
        /// Nodes that changed state in the last iteration.
        changed: usize,
    },
    /// A solver asked for that does not apply to the problem.
    #[error("solver {solver} does not apply: {reason}")]
    SolverNotApplicable {
        /// The solver asked for.
        solver: &'static str,
        /// Why, and what does apply.
        reason: String,
    },
    /// The sparse factorisation of the belt matrix failed (it should be positive definite).
    #[error("sparse solve of the belt equation failed: {0}")]
    Solver(String),
    /// A road profile (track) is too short or empty for the contact patch.
    #[error("track {track}: {samples} samples, at least {needed} needed ({reason})")]
    TrackTooShort {
        /// Track index.
        track: usize,
        /// Samples given.
        samples: usize,
        /// Samples needed.
        needed: usize,
        /// What needs them.
        reason: &'static str,
    },
    /// Tracks of one run have different sample spacings.
    #[error(
        "track {track} has spacing {} m, track 0 has {} m: all tracks must share the spacing",
        Num(*.dx),
        Num(*.dx0)
    )]
    SpacingMismatch {
        /// Track index.
        track: usize,
        /// Its spacing (m).
        dx: f64,
        /// Spacing of track 0 (m).
        dx0: f64,
    },
    /// A non-finite value in the input.
    #[error("{what}: non-finite value at index {index}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// First offending index.
        index: usize,
    },
}

/// Result with [`FdError`].
pub type Result<T> = std::result::Result<T, FdError>;

/// The reason of most positivity checks.
pub(crate) const POSITIVE_FINITE: &str = "must be positive and finite";

/// `value` when it is finite and positive, else [`FdError::InvalidParameter`] naming it with `reason`.
pub(crate) fn positive_finite(name: &'static str, value: f64, reason: &'static str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FdError::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}
