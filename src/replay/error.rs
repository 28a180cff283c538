//! Why a replay could not run.

use thiserror::Error;

use crate::record::RecordError;

/// Why a replay could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The tolerances file could not be read.
    #[error("{file}: {reason}")]
    ToleranceFile {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The tolerances file is not a YAML/JSON map.
    #[error("{file}: not a tolerances file: {reason}")]
    ToleranceSyntax {
        /// The file.
        file: String,
        /// What the parser expected.
        reason: String,
    },
    /// The tolerances file names a field `Tolerances` does not have.
    #[error("{file}: unknown tolerance `{field}`; the tolerances are: {known}")]
    UnknownTolerance {
        /// The file.
        file: String,
        /// The field it names.
        field: String,
        /// The fields there are.
        known: String,
    },
    /// A tolerance has a value of the wrong type.
    #[error("{file}: tolerance `{field}`: {reason}")]
    ToleranceValue {
        /// The file.
        file: String,
        /// The field.
        field: String,
        /// What was expected.
        reason: String,
    },
    /// The new recording could not be flushed.
    #[error("the replay's recording failed: {0}")]
    Recording(#[from] RecordError),
}
