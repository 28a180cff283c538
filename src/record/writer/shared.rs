//! The counters the callers read while the writer runs, and the sink's first failure.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Counters the callers read while the writer runs.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    pub(crate) written_records: AtomicU64,
    pub(crate) dropped_records: AtomicU64,
    pub(crate) dropped_rows: AtomicU64,
    pub(crate) sink_error: Mutex<Option<String>>,
}

impl Shared {
    pub(crate) fn drop_record(&self, rows: u64) {
        self.dropped_records.fetch_add(1, Ordering::Relaxed);
        self.dropped_rows.fetch_add(rows, Ordering::Relaxed);
    }

    /// Records the first failure and says so once on stderr; later failures are silent.
    pub(crate) fn report_failure(&self, message: String) {
        let mut error = self.sink_error.lock().unwrap_or_else(|e| e.into_inner());
        if error.is_none() {
            log::error!(
                "frame-audit: the recording sink failed ({message}); recording stops, the \
                 program goes on"
            );
            *error = Some(message);
        }
    }

    pub(crate) fn failure(&self) -> Option<String> {
        self.sink_error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}
