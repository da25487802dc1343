/// Errors of the contact mechanics.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ContactError {
    /// A parameter is out of its physical range.
    #[error("invalid tyre parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Field name as in the parameter file.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A parameter file could not be parsed.
    #[error("tyre parameters ({format}): {message}")]
    Parse {
        /// "TOML" or "JSON".
        format: &'static str,
        /// The parser's message.
        message: String,
    },
    /// The envelope decomposition failed.
    #[error(transparent)]
    Envelope(#[from] envelope::EnvelopeError),
}
