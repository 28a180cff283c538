//! The summary: a markdown document per row.

use rerun::RecordingStream;

use super::super::layout;
use super::failed;
use super::times::{StampKind, Times};

/// Markdown documents, one per row.
#[derive(Default)]
pub(crate) struct DocumentRows {
    pub(crate) times: Times,
    pub(crate) text: Vec<String>,
}

pub(super) fn send_summary(
    rec: &RecordingStream,
    kind: StampKind,
    d: DocumentRows,
) -> Result<(), String> {
    if d.times.is_empty() {
        return Ok(());
    }
    let n = d.text.len();
    let documents = rerun::TextDocument::update_fields()
        .with_many_text(d.text)
        .with_many_media_type(std::iter::repeat_n(rerun::MediaType::markdown(), n))
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(layout::SUMMARY, d.times.columns(kind), documents)
        .map_err(failed)
}
