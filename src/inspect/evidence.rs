//! The evidence a recording carries: its rows as written, and the record rebuilt from them.

use std::path::Path;

use serde::Serialize;

use super::columns::Table;
use super::{InspectError, Recording, RecordingKind, read_recording};
use crate::evidence::EvidenceRecord;
use crate::evidence::rows::assemble;

/// One evidence row as written: the entity it is on and its JSON text.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct EvidenceRow {
    /// The entity path, `frame_audit/evidence/...` (no leading slash).
    pub entity: String,
    /// The row's JSON.
    pub json: String,
}

/// The rows of one chunk on the evidence entity `entity`.
pub(super) fn rows<'t>(
    entity: &'t str,
    t: &'t Table<'_>,
) -> impl Iterator<Item = EvidenceRow> + 't {
    (0..t.rows()).filter_map(move |row| {
        Some(EvidenceRow {
            entity: entity.to_owned(),
            json: t.text("json", row)?,
        })
    })
}

impl Recording {
    /// The evidence record rebuilt from the recording's evidence rows
    /// ([`crate::evidence::rows::assemble`], once, when the file was read). From a file cut short it holds the lookups read
    /// before the cut; [`EvidenceRecord::gaps`] names what could not be resolved.
    ///
    /// # Errors
    ///
    /// [`InspectError::NotReplayable`] for a bag audit's recording, or a diagnosis logged
    /// without a recorder (neither holds lookups),
    /// [`InspectError::NoEvidence`] for another recording without evidence rows (made
    /// before frame-audit wrote them), [`InspectError::Evidence`] for rows that do not make a
    /// record (no header, a header of an unknown schema). `path` names the file in them.
    ///
    /// # Examples
    ///
    /// ```
    /// use std::path::Path;
    /// use frame_audit::inspect;
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let (recorder, storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// tree.attach(&recorder);
    /// tree.set_static_transform(&Transform::builder("base_link", "laser").static_edge().build()?)?;
    /// tree.lookup("base_link", "laser", Stamp::ZERO)?;
    /// recorder.close()?;
    /// let name = Path::new("in memory");
    /// let recording = inspect::read_recording_bytes(name, &storage.drain_as_bytes()?)?;
    /// let record = recording.evidence_record(name)?;
    /// assert_eq!(record.lookups.len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn evidence_record(&self, path: &Path) -> Result<EvidenceRecord, InspectError> {
        if self.evidence.is_empty() && self.kind != RecordingKind::Recorder {
            return Err(InspectError::NotReplayable {
                path: path.to_owned(),
                kind: self.kind,
            });
        }
        if self.evidence.is_empty() {
            return Err(InspectError::NoEvidence {
                path: path.to_owned(),
            });
        }
        if let Some(record) = &self.record {
            return Ok(record.clone());
        }
        assemble(
            self.evidence
                .iter()
                .map(|row| (row.entity.as_str(), row.json.as_str())),
        )
        .map_err(|source| InspectError::Evidence {
            path: path.to_owned(),
            source,
        })
    }
}

/// The evidence record in the recording at `path`: what `frame-audit replay` and
/// `compare` work from.
///
/// # Errors
///
/// The errors of [`read_recording`] and of [`Recording::evidence_record`]. A file cut
/// short is not an error: the record holds what was read (use [`read_recording`] to learn
/// about the cut).
///
/// # Examples
///
/// ```
/// use frame_audit::inspect;
/// use frame_audit::record::{Recorder, RecorderOptions};
/// use frame_audit::tree::FrameTree;
/// use frame_audit::{Stamp, Transform};
///
/// let path = std::env::temp_dir().join(format!("inspect-evidence-{}.rrd", std::process::id()));
/// {
///     let recorder = Recorder::to_file(&path, RecorderOptions::default())?;
///     let tree = FrameTree::new();
///     recorder.set_static_transform(
///         &tree,
///         &Transform::builder("base_link", "camera_link")
///             .translation_m([0.1, 0.0, 0.3])
///             .static_edge()
///             .build()?,
///     )?;
///     recorder.lookup(&tree, "base_link", "camera_link", Stamp::ZERO)?;
/// }
/// let record = inspect::read_evidence(&path)?;
/// assert_eq!(record.lookups.len(), 1);
/// assert_eq!(record.lookups[0].edges[0].child, "camera_link");
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_evidence(path: impl AsRef<Path>) -> Result<EvidenceRecord, InspectError> {
    let path = path.as_ref();
    let mut recording = read_recording(path)?;
    match recording.record.take() {
        Some(record) => Ok(record),
        None => recording.evidence_record(path),
    }
}
