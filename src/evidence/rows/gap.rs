//! What reading the rows back could not resolve.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::assemble;

/// Something [`assemble`] could not resolve: the record is complete except for it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
#[non_exhaustive]
pub enum EvidenceGap {
    /// A lookup names a sample the recording does not hold (a file cut short, rows
    /// dropped): the lookup is left out.
    MissingSample {
        /// The lookup's seq.
        lookup: i64,
        /// The sample's id.
        sample: u64,
    },
    /// A lookup names a failure label the recording does not hold: the lookup is kept
    /// without it.
    MissingLabel {
        /// The lookup's seq.
        lookup: i64,
        /// The label's id.
        label: u64,
    },
    /// A row that is not valid evidence; it is skipped.
    MalformedRow {
        /// Its entity path.
        entity: String,
        /// Its index among the evidence rows, from 0.
        row: usize,
        /// What the JSON parser expected.
        reason: String,
    },
    /// A second header row; the first one counts.
    ExtraHeader {
        /// Its index among the evidence rows, from 0.
        row: usize,
    },
}
