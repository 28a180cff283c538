//! Why a replay could not run.

use thiserror::Error;

use crate::record::RecordError;

/// Why a replay could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The new recording could not be flushed.
    #[error("the replay's recording failed: {0}")]
    Recording(#[from] RecordError),
}
