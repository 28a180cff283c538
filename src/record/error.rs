//! [`RecordError`]: why a recorder could not be opened or flushed.

use thiserror::Error;

/// Why a recorder could not be opened or flushed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum RecordError {
    /// Rerun refused to open the sink (an unwritable path, a bad address).
    #[error("cannot open the recording sink {target}: {reason}")]
    Open {
        /// The path or address.
        target: String,
        /// Rerun's reason.
        reason: String,
    },
    /// The sink failed while recording (disk full, viewer gone).
    #[error("the recording sink failed: {reason}")]
    SinkFailed {
        /// What failed.
        reason: String,
    },
    /// The writer thread is gone.
    #[error("the recorder's writer thread has stopped")]
    WriterGone,
    /// The sink did not take the data in time (a stalled viewer, say).
    #[error("the recording sink did not take the data within {waited_ms} ms")]
    Timeout {
        /// How long the flush waited.
        waited_ms: u64,
    },
}
