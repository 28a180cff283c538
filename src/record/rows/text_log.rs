//! Text log lines: the program's own, and the grouped finding lines.

use rerun::RecordingStream;

use super::failed;
use super::times::{StampKind, Times};

/// Text lines of the program's own.
#[derive(Default)]
pub(crate) struct EventRows {
    pub(crate) times: Times,
    pub(crate) text: Vec<String>,
    pub(crate) level: Vec<&'static str>,
}

pub(super) fn send_text_log(
    rec: &RecordingStream,
    kind: StampKind,
    entity: &str,
    e: EventRows,
) -> Result<(), String> {
    if e.times.is_empty() {
        return Ok(());
    }
    let logs = rerun::TextLog::update_fields()
        .with_many_text(e.text)
        .with_many_level(e.level)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, e.times.columns(kind), logs)
        .map_err(failed)
}
