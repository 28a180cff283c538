//! Everything a frame-audit recording holds, as it was read back.

use serde::Serialize;

use super::{
    DiagnosisRow, DiffRow, EdgeRow, EvidenceRow, FindingRow, HopRow, LoggedFinding, LookupRow,
    ProgramLine, RecordingKind,
};

/// A stream cut short: how far it could be read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Truncation {
    /// Bytes of whole messages read from the start.
    pub read_bytes: u64,
    /// The file's length.
    pub total_bytes: u64,
    /// Where and why the stream stops.
    pub reason: String,
}

/// Everything read back from a frame-audit recording, in file order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recording {
    /// What wrote it: a recorder, a bag audit, a diagnosis.
    pub kind: RecordingKind,
    /// The file's length, bytes.
    pub total_bytes: u64,
    /// `None` when the file is whole; otherwise how far it could be read. The rows below
    /// are those read before the cut.
    pub truncation: Option<Truncation>,
    /// Messages whose bytes were whole but did not decode (skipped, counted here).
    pub skipped_messages: usize,
    /// Why the first skipped message did not decode.
    pub first_skip_reason: Option<String>,
    /// The application id the recording declares.
    pub application_id: Option<String>,
    /// Every frame named, sorted.
    pub frames: Vec<String>,
    /// Every edge, sorted by child then parent.
    pub edges: Vec<EdgeRow>,
    /// The `lookups` table.
    pub lookups: Vec<LookupRow>,
    /// The `lookup/hops` table, one row per hop of each lookup, sorted by lookup and hop.
    /// A writer that leaves out a hop row that did not change since the chain's previous
    /// lookup has it filled in from that row.
    pub hops: Vec<HopRow>,
    /// The `findings/table`.
    pub findings: Vec<FindingRow>,
    /// Rows of the `calls` table (every observed tree call).
    pub calls: usize,
    /// The evidence rows, in file order.
    pub evidence: Vec<EvidenceRow>,
    /// A bag audit's findings, from its findings log (a bag recording has no findings
    /// table); empty for other recordings.
    pub bag_findings: Vec<LoggedFinding>,
    /// The program's own lines (`findings/program`), in file order.
    pub program_lines: Vec<ProgramLine>,
    /// The diagnosis of a diagnosis recording.
    pub diagnosis: Option<DiagnosisRow>,
    /// The sides and difference lines of a diff's recording.
    pub diff: Option<DiffRow>,
    /// The evidence record assembled from `evidence` while reading (the numbering needs
    /// it), kept so [`Recording::evidence_record`] does not assemble it again.
    #[serde(skip)]
    pub(super) record: Option<crate::evidence::EvidenceRecord>,
}
