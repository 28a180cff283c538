//! What a replay produced: the replay's own evidence, what it skipped, and the comparison
//! with the original.

use crate::evidence::{Comparison, EvidenceRecord};

/// A recorded lookup that was not replayed, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// Its index in the original record's lookups.
    pub index: usize,
    /// Its seq in the original recording.
    pub seq: i64,
    /// Its call (`chain`, `check`, ...).
    pub kind: String,
    /// Why it was not replayed.
    pub reason: String,
}

/// What a replay produced.
#[derive(Debug, Clone)]
pub struct Replayed {
    /// The replay's own evidence: the header of the recorder it ran with, and one lookup
    /// per replayed lookup.
    pub record: EvidenceRecord,
    /// The recorded lookups it did not replay.
    pub skipped: Vec<Skipped>,
    /// The original (without the skipped lookups) compared with the replay: equal when the
    /// case reproduced bit for bit with the same tolerances.
    pub comparison: Comparison,
}
