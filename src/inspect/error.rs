//! Why a recording could not be read back.

use std::path::PathBuf;

use thiserror::Error;

/// Why [`super::read_recording`] or [`super::read_evidence`] could not give an answer.
///
/// A recording that is merely cut short is not an error: [`super::Recording::truncation`]
/// says so and the rows read before the cut are kept. [`InspectError::Truncated`] is only
/// for a file cut before any frame-audit row.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InspectError {
    /// The file could not be opened or read.
    #[error("{}: cannot read the file: {reason}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        reason: String,
    },
    /// The bytes are not a Rerun recording at all (empty, random bytes, another format).
    #[error("{}: not a Rerun recording (.rrd): {reason}", path.display())]
    NotRrd {
        /// The file.
        path: PathBuf,
        /// What was wrong with the first bytes.
        reason: String,
    },
    /// A readable Rerun recording that another program made: none of frame-audit's
    /// entities (`lookups`, `lookup/hops`, `findings/table`, `tree/*` with edge metadata,
    /// `calls`, `frame_audit/evidence/*`, `diagnosis/*`).
    #[error(
        "{}: a Rerun recording (application {application}), but not one frame-audit made: \
         none of its {entities} entities is frame-audit's{example}",
        path.display(),
        application = application_id.as_deref().unwrap_or("unknown"),
        example = example_of(example_entity.as_deref(), *entities)
    )]
    NotFrameAudit {
        /// The file.
        path: PathBuf,
        /// The application id the recording declares, if any.
        application_id: Option<String>,
        /// How many entities it holds.
        entities: usize,
        /// One of them besides Rerun's own `__` ones, to show what it is; `None` when it
        /// holds no other.
        example_entity: Option<String>,
    },
    /// A Rerun recording cut short before any frame-audit row could be read.
    #[error(
        "{}: truncated after {read_bytes} of {total_bytes} bytes ({reason}), before any \
         frame-audit row",
        path.display()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes of whole messages read.
        read_bytes: u64,
        /// The file's length.
        total_bytes: u64,
        /// Where the stream stops.
        reason: String,
    },
    /// A frame-audit recording from a run that wrote no evidence rows (older versions).
    #[error(
        "{}: a frame-audit recording without the evidence record (made by a version that \
         did not write it, or cut before it): replay and compare need it. `frame-audit \
         inspect {}` still reads what it holds; record the run again with this version to \
         replay or compare it",
        path.display(),
        path.display()
    )]
    NoEvidence {
        /// The file.
        path: PathBuf,
    },
    /// A frame-audit recording of a kind that holds no evidence record: a bag audit's (it
    /// audits the bag's messages, not lookups), or a diagnosis logged without a recorder.
    #[error(
        "{}: {what}, which holds no evidence record (no lookups were audited): replay and \
         compare need one. Read this file with `frame-audit inspect {}`; to replay or \
         compare, record lookups (`frame-audit --rrd OUT.rrd lookup|check|trace ...` or \
         `frame-audit demo`)",
        path.display(),
        path.display(),
        what = kind.describe()
    )]
    NotReplayable {
        /// The file.
        path: PathBuf,
        /// What the recording is.
        kind: super::RecordingKind,
    },
    /// The evidence rows are there but do not make an evidence record.
    #[error("{}: the evidence record in the recording is unreadable: {source}", path.display())]
    Evidence {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: crate::evidence::EvidenceError,
    },
}

/// The end of [`InspectError::NotFrameAudit`]'s message: an entity of the recording, or
/// that it holds only Rerun's own.
fn example_of(example_entity: Option<&str>, entities: usize) -> String {
    match example_entity {
        Some(entity) => format!(" (for example {entity})"),
        None if entities > 0 => " (it holds only Rerun's own `__` entities)".to_owned(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recording_of_rerun_entities_only_is_named_so() {
        let error = |example: Option<&str>, entities| InspectError::NotFrameAudit {
            path: PathBuf::from("other.rrd"),
            application_id: None,
            entities,
            example_entity: example.map(str::to_owned),
        };
        let only_rerun = error(None, 1).to_string();
        assert!(
            only_rerun.ends_with("(it holds only Rerun's own `__` entities)"),
            "{only_rerun}"
        );
        assert!(!only_rerun.contains("for example"), "{only_rerun}");
        let named = error(Some("/points"), 2).to_string();
        assert!(named.ends_with("(for example /points)"), "{named}");
        let empty = error(None, 0).to_string();
        assert!(empty.ends_with("is frame-audit's"), "{empty}");
    }
}
