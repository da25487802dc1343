use std::path::PathBuf;

use crate::limits::Num;

/// Result alias of this crate.
pub type Result<T, E = ProfileError> = std::result::Result<T, E>;

/// Everything that can go wrong with surface data. Each variant's message is one line that
/// names the file or parameter and what is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be created or written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A line of a text file is not what the format expects.
    #[error("{path}:{line}: {}", crate::limits::excerpt(.message, crate::limits::MESSAGE_BYTES))]
    Parse {
        /// The file.
        path: PathBuf,
        /// One-based line number.
        line: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// The file is not in the format that was asked for (or none that is known).
    #[error("{path}: {}", crate::limits::excerpt(.message, crate::limits::MESSAGE_BYTES))]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A parameter is out of its physical or numerical range.
    #[error("invalid parameter {name} = {}: {reason}", Num(*.value))]
    InvalidParameter {
        /// Parameter name as the user knows it (CLI flag or field name).
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Too few samples for the operation.
    #[error("profile too short: {samples} samples, at least {needed} needed")]
    TooShort {
        /// Samples available.
        samples: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A height is NaN or infinite where a finite number is needed.
    #[error("non-finite height at sample {index}")]
    NonFinite {
        /// Zero-based sample index.
        index: usize,
    },
    /// Sample positions are not uniformly spaced (and resampling was not asked for).
    #[error(
        "non-uniform spacing at sample {index}: step {} m, expected {} m",
        Num(*.step),
        Num(*.expected)
    )]
    NonUniform {
        /// Zero-based sample index.
        index: usize,
        /// The step found.
        step: f64,
        /// The step expected.
        expected: f64,
    },
    /// A dropout gap is too long to be filled by interpolation.
    #[error(
        "dropout gap of {} m at x = {} m exceeds the limit {} m",
        Num(*.length),
        Num(*.start),
        Num(*.limit)
    )]
    GapTooLong {
        /// Start of the gap (m).
        start: f64,
        /// Gap length (m).
        length: f64,
        /// Configured limit (m).
        limit: f64,
    },
    /// Too many dropouts overall.
    #[error("dropout fraction {fraction:.3} exceeds the limit {limit:.3}")]
    TooManyDropouts {
        /// Fraction of samples that are dropouts.
        fraction: f64,
        /// Configured limit.
        limit: f64,
    },
    /// A value lies outside the plausible range of road data ([`crate::limits`]).
    #[error("{name} = {} {unit} is outside the plausible range {} ..= {} {unit} of road data{hint}", Num(*.value), Num(*.min), Num(*.max))]
    Implausible {
        /// What the value is (`height range`, `dx`, a header field).
        name: &'static str,
        /// The value found.
        value: f64,
        /// Smallest plausible value.
        min: f64,
        /// Largest plausible value.
        max: f64,
        /// Unit of the value and the range.
        unit: &'static str,
        /// What probably went wrong (empty, or a leading space and the hint).
        hint: &'static str,
    },
    /// A size derived from the input exceeds the memory budget ([`crate::limits::MEMORY_BUDGET`]).
    #[error("{what}: {} values ({}) exceed the memory budget of {}; {hint}", Num(*.count), crate::limits::bytes(*.bytes), crate::limits::bytes(*.limit as f64))]
    OverBudget {
        /// What would be allocated.
        what: String,
        /// Number of values asked for.
        count: f64,
        /// Bytes asked for.
        bytes: f64,
        /// The budget (bytes).
        limit: u64,
        /// What to change.
        hint: &'static str,
    },
    /// A profile too short to be analysed as a road ([`crate::limits::check_road_length`]).
    #[error(
        "profile too short to analyse as a road: {samples} samples ({} m), {needed} needed (at least {} samples and {} stones of D = {} m)",
        Num(*.length),
        crate::limits::MIN_ROAD_SAMPLES,
        crate::limits::MIN_ROAD_STONES,
        Num(*.stone)
    )]
    TooShortRoad {
        /// Samples available.
        samples: usize,
        /// Profile length (m).
        length: f64,
        /// Samples needed.
        needed: usize,
        /// Stone size D (m), the strip width.
        stone: f64,
    },
    /// A limit error ([`crate::limits`]) of the data of a file, with the file.
    #[error("{}: {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with its data.
        error: Box<ProfileError>,
    },
    /// Any other inconsistency in the data, described in words.
    #[error("{}", crate::limits::excerpt(.0, crate::limits::MESSAGE_BYTES))]
    Invalid(String),
}

/// The reason of most positivity checks.
pub(crate) const POSITIVE_FINITE: &str = "must be positive and finite";

/// `value` when it is finite and positive, else [`ProfileError::InvalidParameter`] naming it with `reason`.
pub(crate) fn positive_finite(name: &'static str, value: f64, reason: &'static str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ProfileError::InvalidParameter {
            name,
            value,
            reason,
        })
    }
}
