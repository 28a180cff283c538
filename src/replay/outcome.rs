//! What a replay produced: the replay's own evidence, what it skipped, and the comparison
//! with the original.

use crate::evidence::{Comparison, EvidenceRecord};

/// A recorded lookup that was not replayed, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// Its index in the original record's lookups.
    pub index: usize,
    /// Its number, as every output names it ([`crate::evidence::lookup_number`] of
    /// `index`: #1 is the record's first lookup).
    pub number: usize,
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
    /// The number in the original record ([`crate::evidence::lookup_number`]) of each
    /// replayed lookup: `record.lookups[i]`, and the `i`-th lookup the comparison pairs,
    /// is the original's lookup `numbers[i]`.
    pub numbers: Vec<usize>,
    /// The original (without the skipped lookups) compared with the replay: equal when the
    /// case reproduced bit for bit with the same tolerances. Its differences number the
    /// replayed lookups from 1; [`Replayed::number_of`] gives the original's number to show.
    pub comparison: Comparison,
    /// The record's perturbation test run again from its recorded path and seed, when the
    /// record holds one (`frame-audit perturb`).
    pub perturbation: Option<super::PerturbationReplay>,
}

impl Replayed {
    /// The number in the original record of the comparison's lookup `compared` (the
    /// comparison numbers the replayed lookups from 1, as its differences' `lookup` does);
    /// `None` for 0 or past the end.
    pub fn number_of(&self, compared: usize) -> Option<usize> {
        self.numbers.get(compared.checked_sub(1)?).copied()
    }
}
