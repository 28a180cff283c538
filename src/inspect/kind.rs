//! Which of frame-audit's recordings a file is: a recorder's (lookups, checks, the demo),
//! a bag audit's, a diagnosis, or a diff's. Each holds different rows, and only a
//! recorder's holds lookups that `replay` and `compare` can work from.

use serde::Serialize;

/// The application id `record::record_bag` gives a bag audit's recording (`bag --rrd`).
pub const BAG_APPLICATION_ID: &str = "frame_audit_bag";

/// The application id a diff's recording (`diff --rrd`) is written with.
pub const DIFF_APPLICATION_ID: &str = "frame_audit_diff";

/// What wrote a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum RecordingKind {
    /// A [`crate::record::Recorder`]'s: tree calls, audited lookups with their hops and
    /// findings, and the evidence record (`lookup`, `check`, `trace`, `tree`, the demo, a
    /// program's own recorder).
    Recorder,
    /// A bag audit's (`bag --rrd`): the bag's tree over its log time, rate and delay per
    /// edge, and the audit's findings as lines of the findings log. No lookups, no
    /// evidence record.
    BagAudit,
    /// A diagnosis (`diagnose --rrd`): the known points, the chain as stored and as
    /// corrected, the ranked hypotheses and the findings line naming the edge and the
    /// mistake, beside the recorder's rows of the tree it was run on.
    Diagnosis,
    /// A diff's (`diff --rrd`): both trees in one view, the changed edges labelled, and
    /// the difference lines. No lookups, no evidence record.
    Diff,
}

impl RecordingKind {
    /// What the recording is, in words, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            RecordingKind::Recorder => "a recording of tree lookups and checks",
            RecordingKind::BagAudit => {
                "a bag audit's recording (`bag --rrd`: the bag's tree over time, rate and \
                 delay per edge, the audit's findings)"
            }
            RecordingKind::Diagnosis => {
                "a diagnosis recording (`diagnose --rrd`: the known points, the hypotheses \
                 and the findings line)"
            }
            RecordingKind::Diff => {
                "a diff's recording (`diff --rrd`: both trees in one view and the \
                 difference lines)"
            }
        }
    }
}
