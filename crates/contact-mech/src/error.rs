use profile_core::limits::Num;

/// Errors of the contact mechanics.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ContactError {
    /// A parameter is out of its physical range.
    #[error("invalid tyre parameter {name} = {}: {reason}", Num(*.value))]
    InvalidParameter {
        /// Field name as in the parameter file.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A tyre parameter lies outside its physical range ([`crate::TYRE_RANGES`]).
    #[error("tyre parameter {name} = {} {unit} is outside its physical range {} ..= {} {unit}", Num(*.value), Num(*.min), Num(*.max))]
    OutOfRange {
        /// Field name as in the parameter file.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Smallest value accepted.
        min: f64,
        /// Largest value accepted.
        max: f64,
        /// Unit of the field.
        unit: &'static str,
    },
    /// A parameter file could not be parsed.
    #[error("tyre parameters ({format}): {}", profile_core::limits::excerpt(.message, profile_core::limits::MESSAGE_BYTES))]
    Parse {
        /// "TOML" or "JSON".
        format: &'static str,
        /// The parser's message.
        message: String,
    },
    /// The envelope decomposition failed.
    #[error(transparent)]
    Envelope(#[from] envelope::EnvelopeError),
    /// A surface operation (strip profile) failed.
    #[error(transparent)]
    Profile(#[from] profile_core::ProfileError),
    /// An argument of a computation (not a tyre parameter) is out of range.
    #[error("invalid argument {name} = {}: {reason}", Num(*.value))]
    InvalidArgument {
        /// Argument name (CLI flag or function argument).
        name: &'static str,
        /// Value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// The envelope result holds no level, or a level holds a non-finite number.
    #[error("envelope levels unusable: {reason}")]
    BadLevels {
        /// What is wrong.
        reason: String,
    },
    /// The operating pressure lies beyond the last level of the pressure-displacement curve.
    #[error(
        "pressure {pressure:.4e} Pa lies beyond the curve: the profile supports at most {max_pressure:.4e} Pa (its last level)"
    )]
    PressureBeyondCurve {
        /// Pressure asked for (Pa).
        pressure: f64,
        /// Largest pressure of the curve (Pa).
        max_pressure: f64,
    },
    /// The displacement lies beyond the last level of the curve.
    #[error(
        "displacement {displacement:.4e} m lies beyond the curve: its last level reaches {max_displacement:.4e} m"
    )]
    DisplacementBeyondCurve {
        /// Displacement asked for (m).
        displacement: f64,
        /// Largest displacement of the curve (m).
        max_displacement: f64,
    },
    /// The curve has no level with positive pressure and displacement.
    #[error("the contact curve has no level with positive pressure and displacement (no contact)")]
    EmptyCurve,
    /// Too few usable levels for a fit.
    #[error("fit of eq. {equation}: {points} usable level(s), at least {needed} needed ({reason})")]
    FitTooFewPoints {
        /// Paper equation number (13 or 15).
        equation: u8,
        /// Usable levels found.
        points: usize,
        /// Levels needed.
        needed: usize,
        /// Which levels count as usable.
        reason: &'static str,
    },
    /// The fit did not converge to finite constants.
    #[error("fit of eq. {equation} did not converge: {reason}")]
    FitFailed {
        /// Paper equation number (13 or 15).
        equation: u8,
        /// What went wrong.
        reason: &'static str,
    },
    /// Inversion of a fitted law at or beyond saturation.
    #[error(
        "displacement {displacement:.4e} m is at or beyond the saturation displacement {w_sat:.4e} m of the eq. 15 fit: no finite pressure"
    )]
    BeyondSaturation {
        /// Displacement asked for (m).
        displacement: f64,
        /// Saturation displacement (m).
        w_sat: f64,
    },
    /// Strip curves with different level counts cannot be averaged.
    #[error("strip {strip} has {levels} levels, strip 0 has {expected}: cannot average per level")]
    LevelMismatch {
        /// Index of the offending strip.
        strip: usize,
        /// Its level count.
        levels: usize,
        /// Level count of strip 0.
        expected: usize,
    },
    /// A height of the exact solver's grid is not finite.
    #[error("exact contact: the height at row {row}, column {column} is not finite ({value})")]
    NonFiniteHeight {
        /// Row (index along y).
        row: usize,
        /// Column (index along x).
        column: usize,
        /// The value found.
        value: f64,
    },
    /// The exact solver's grid has fewer cells along a side than it needs.
    #[error("exact contact: a grid of {nx} x {ny} cells is too small (at least {min} x {min})")]
    GridTooSmall {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
        /// Smallest side accepted.
        min: usize,
    },
    /// The exact solver's transform grid would exceed its memory bound.
    #[error(
        "exact contact: a grid of {nx} x {ny} cells needs a transform of {cells} cells, more than {max_cells}; use a smaller window"
    )]
    GridTooLarge {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
        /// Cells of the transform grid (with the zero padding of an isolated grid).
        cells: usize,
        /// Largest transform grid accepted.
        max_cells: usize,
    },
    /// The height array does not hold `nx * ny` values.
    #[error("exact contact: {len} heights given for a grid of {nx} x {ny} cells")]
    GridShape {
        /// Heights given.
        len: usize,
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// Every height of the grid is the same: full contact at any pressure, nothing to solve.
    #[error("exact contact: the surface is flat (every height is {height} m)")]
    FlatSurface {
        /// The common height (m).
        height: f64,
    },
    /// The mean pressure asked of the exact solver is not positive.
    #[error("exact contact: the mean pressure {pressure} Pa must be positive and finite")]
    NonPositivePressure {
        /// Pressure asked for (Pa).
        pressure: f64,
    },
    /// The mean pressure is above the full-contact limit of a periodic grid.
    #[error(
        "exact contact: the mean pressure {pressure:.4e} Pa is above the full-contact limit {limit:.4e} Pa of the grid (every cell touches from there on)"
    )]
    AboveFullContact {
        /// Pressure asked for (Pa).
        pressure: f64,
        /// Full-contact limit of the grid (Pa).
        limit: f64,
    },
    /// The constrained conjugate gradient did not reach the tolerance.
    #[error(
        "exact contact at {pressure:.4e} Pa did not converge: residual {residual:.3e} after {iterations} iterations (tolerance {tolerance:.1e})"
    )]
    NotConverged {
        /// Mean pressure (Pa).
        pressure: f64,
        /// Iterations done.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
        /// Tolerance asked for.
        tolerance: f64,
    },
}

/// The reason of most positivity checks.
pub(crate) const POSITIVE_FINITE: &str = "must be positive and finite";

/// `value` when it is finite and positive, else [`ContactError::InvalidArgument`] naming it with `reason`.
pub(crate) fn positive_finite(
    name: &'static str,
    value: f64,
    reason: &'static str,
) -> Result<f64, ContactError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ContactError::InvalidArgument {
            name,
            value,
            reason,
        })
    }
}
