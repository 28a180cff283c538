//! [`RecorderStats`]: how much a recorder wrote and dropped.

/// How much the recorder wrote and dropped.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecorderStats {
    /// Records handed to Rerun.
    pub written_records: u64,
    /// Records dropped because the queue was full, the sink failed or the cap was hit.
    pub dropped_records: u64,
    /// Rows those dropped records would have produced.
    pub dropped_rows: u64,
    /// The sink's failure, if it failed.
    pub sink_error: Option<String>,
}
