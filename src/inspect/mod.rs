//! Reading a recording back: what a frame-audit `.rrd` holds (frames, edges, lookups, hops,
//! findings, evidence rows) and a summary for a person ([`Recording::report`]), decoded
//! with Rerun's own decoder.
//!
//! Any file is safe to hand in. Empty files and random bytes are [`InspectError::NotRrd`];
//! a Rerun recording made by another program is [`InspectError::NotFrameAudit`]; a file
//! cut short (a crashed program, a partial download) is read up to the cut, and
//! [`Recording::truncation`] says where it stops — nothing read before the cut is lost.
//!
//! ```
//! use frame_audit::inspect;
//! use frame_audit::record::{Recorder, RecorderOptions};
//! use frame_audit::tree::FrameTree;
//! use frame_audit::{LengthUnit, Stamp, Transform};
//!
//! let path = std::env::temp_dir().join(format!("inspect-doc-{}.rrd", std::process::id()));
//! {
//!     let recorder = Recorder::to_file(&path, RecorderOptions::default())?;
//!     let tree = FrameTree::new();
//!     // A camera mount typed in millimetres but declared as metres.
//!     recorder.set_static_transform(
//!         &tree,
//!         &Transform::builder("base_link", "camera_link")
//!             .translation([120.0, 0.0, 300.0], LengthUnit::Meter)
//!             .static_edge()
//!             .build()?,
//!     )?;
//!     recorder.lookup(&tree, "base_link", "camera_link", Stamp::ZERO)?;
//! } // dropping the recorder finishes the file
//! let recording = inspect::read_recording(&path)?;
//! assert!(recording.truncation.is_none());
//! assert_eq!(recording.lookups.len(), 1);
//! let report = recording.report();
//! assert!(report.has_problems());
//! assert!(report.findings.iter().any(|g| g.check == "unit_plausibility" && g.count == 1));
//! # std::fs::remove_file(&path)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod arrow_guard;
mod builder;
mod columns;
mod diagnosis;
mod diff_lines;
mod edges;
mod error;
mod evidence;
mod findings;
mod hops;
mod kind;
mod logged;
mod lookups;
mod numbering;
mod recording;
mod stream;
mod summary;

use std::path::Path;

pub use diagnosis::{DiagnosisRow, HypothesisRow};
pub use diff_lines::{
    DIFF_LEFT_FRAMES, DIFF_LINES, DIFF_RIGHT_FRAMES, DIFF_SIDES, DIFF_TIMELINE, DiffLine, DiffRow,
    DiffSideRow,
};
pub use edges::EdgeRow;
pub use error::InspectError;
pub use evidence::{EvidenceRow, read_evidence};
pub use findings::FindingRow;
pub use hops::HopRow;
pub use kind::{BAG_APPLICATION_ID, DIFF_APPLICATION_ID, RecordingKind};
pub use logged::{LoggedFinding, ProgramLine};
pub use lookups::LookupRow;
pub use recording::{Recording, Truncation};
pub use summary::{
    FailingLookup, FaultBasis, FaultyHop, FindingGroup, RESIDUAL_TOLERANCE_M, Report, TimeRef,
    faulty_hop, group_findings,
};

/// Reads the frame-audit recording at `path`.
///
/// # Errors
///
/// [`InspectError::Io`] when the file cannot be read, [`InspectError::NotRrd`] for bytes
/// that are not a Rerun recording (an empty file, random bytes),
/// [`InspectError::NotFrameAudit`] for a Rerun recording another program made, and
/// [`InspectError::Truncated`] for one cut before any frame-audit row. A file cut later is
/// not an error: see [`Recording::truncation`].
///
/// # Examples
///
/// ```
/// let path = std::env::temp_dir().join(format!("inspect-empty-{}.rrd", std::process::id()));
/// std::fs::write(&path, b"")?;
/// let error = frame_audit::inspect::read_recording(&path).unwrap_err();
/// assert!(matches!(error, frame_audit::inspect::InspectError::NotRrd { .. }));
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn read_recording(path: impl AsRef<Path>) -> Result<Recording, InspectError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| InspectError::Io {
        path: path.to_owned(),
        reason: e.to_string(),
    })?;
    read_recording_bytes(path, &bytes)
}

/// [`read_recording`] on bytes already in memory; `path` names them in errors.
///
/// # Errors
///
/// As [`read_recording`], without [`InspectError::Io`].
///
/// # Examples
///
/// ```
/// use std::path::Path;
/// use frame_audit::inspect::{InspectError, read_recording_bytes};
///
/// let bytes = std::fs::read("recordings/demo.rrd")?;
/// let recording = read_recording_bytes(Path::new("demo.rrd"), &bytes).expect("a recording");
/// assert!(recording.truncation.is_none());
/// let not_rrd = read_recording_bytes(Path::new("notes.txt"), b"not a recording");
/// assert!(matches!(not_rrd, Err(InspectError::NotRrd { .. })));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn read_recording_bytes(path: &Path, bytes: &[u8]) -> Result<Recording, InspectError> {
    let total_bytes = bytes.len() as u64;
    let framed =
        stream::walk_frames(bytes).map_err(|stream::NotRrd(reason)| InspectError::NotRrd {
            path: path.to_owned(),
            reason,
        })?;
    let truncation = match &framed.end {
        stream::StreamEnd::Complete => None,
        stream::StreamEnd::Cut(reason) => Some(Truncation {
            read_bytes: framed.read_bytes as u64,
            total_bytes,
            reason: reason.clone(),
        }),
    };
    let decoded = stream::decode(bytes, &framed);
    let mut builder = builder::Builder::new(decoded.application_id.as_deref());
    for chunk in &decoded.chunks {
        builder.add(chunk);
    }
    if builder.frame_audit_chunks == 0 {
        if let Some(truncation) = truncation {
            return Err(InspectError::Truncated {
                path: path.to_owned(),
                read_bytes: truncation.read_bytes,
                total_bytes,
                reason: truncation.reason,
            });
        }
        return Err(InspectError::NotFrameAudit {
            path: path.to_owned(),
            application_id: decoded.application_id.clone(),
            entities: builder.entities.len(),
            // Rerun's own `__properties` says nothing about what the recording is, the
            // root (read as "") little: another entity if there is one.
            example_entity: {
                let own = |e: &&String| !e.starts_with("__");
                let mut named = builder.entities.iter().filter(own);
                let first = named.next();
                named
                    .find(|e| !e.is_empty())
                    .or(first)
                    .map(|e| format!("/{e}"))
            },
        });
    }
    Ok(builder.finish(total_bytes, truncation, &decoded))
}
