//! An evidence record read from a file for `compare` and `replay`: an evidence JSON file,
//! or a recording (.rrd) that carries the evidence rows, with what makes it incomplete.

use std::path::Path;

use anyhow::Context as _;
use frame_audit::evidence::EvidenceRecord;

/// A record, and why it is incomplete, if it is.
pub struct EvidenceFile {
    pub record: EvidenceRecord,
    /// Every reason the record holds less than the run wrote: a recording cut short, a
    /// message that did not decode, evidence rows that did not resolve.
    pub incomplete: Vec<String>,
}

/// A recording by its extension, or by Rerun's magic bytes.
fn is_recording(path: &Path) -> bool {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("rrd"))
    {
        return true;
    }
    let mut magic = [0_u8; 4];
    std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
        .is_ok_and(|()| &magic == b"RRF2")
}

#[cfg(feature = "rerun")]
fn read_recording(path: &Path) -> anyhow::Result<EvidenceFile> {
    let recording = super::inspect::read_recording_quietly(path)?;
    let mut incomplete = Vec::new();
    if let Some(t) = &recording.truncation {
        incomplete.push(format!(
            "{} is truncated: {} ({} of {} bytes read)",
            path.display(),
            t.reason,
            t.read_bytes,
            t.total_bytes
        ));
    }
    if recording.skipped_messages > 0 {
        let (messages, were) = if recording.skipped_messages == 1 {
            ("message", "was")
        } else {
            ("messages", "were")
        };
        incomplete.push(format!(
            "{}: {} {messages} did not decode and {were} skipped ({})",
            path.display(),
            recording.skipped_messages,
            recording
                .first_skip_reason
                .as_deref()
                .unwrap_or("no reason given")
        ));
    }
    // A damaged or cut file can lose the rows the record is built from (its header among
    // them); then the damage is the reason to give, not only the missing row.
    let record = recording.evidence_record(path).map_err(|error| {
        let error = anyhow::Error::new(error);
        if incomplete.is_empty() {
            return error;
        }
        error.context(format!(
            "the evidence record cannot be rebuilt from a damaged recording: {}",
            incomplete.join("; ")
        ))
    })?;
    Ok(EvidenceFile {
        incomplete: with_gaps(path, &record, incomplete),
        record,
    })
}

#[cfg(not(feature = "rerun"))]
fn read_recording(path: &Path) -> anyhow::Result<EvidenceFile> {
    anyhow::bail!(
        "{}: reading a recording needs frame-audit built with the `rerun` feature; use \
         evidence JSON files instead",
        path.display()
    )
}

/// `incomplete`, and a line for the evidence rows the record could not resolve.
fn with_gaps(path: &Path, record: &EvidenceRecord, mut incomplete: Vec<String>) -> Vec<String> {
    if let Some(first) = record.gaps.first() {
        incomplete.push(format!(
            "{}: {} evidence rows could not be resolved (the first: {})",
            path.display(),
            record.gaps.len(),
            serde_json::to_string(first).unwrap_or_default()
        ));
    }
    incomplete
}

/// The record in `path`, a recording or an evidence JSON file.
pub fn read(path: &Path) -> anyhow::Result<EvidenceFile> {
    if is_recording(path) {
        return read_recording(path);
    }
    let record = EvidenceRecord::read_file(path)
        .with_context(|| format!("{}: not an evidence record", path.display()))?;
    Ok(EvidenceFile {
        incomplete: with_gaps(path, &record, Vec::new()),
        record,
    })
}
