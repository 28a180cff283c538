//! `inspect` numbers its rows by the evidence record ([`crate::evidence::lookup_number`]:
//! a lookup's 1-based position among the record's lookups), as `replay` and `compare` do.
//!
//! The recording's `lookup` timeline counts audited lookups only, while the evidence
//! record also holds refused inserts and findings a program logged itself: the two agree
//! until the first of those, and the number, not the timeline, is what every output
//! prints.

use std::collections::HashMap;

use crate::evidence::lookup_number;

use super::{FindingRow, HopRow, LookupRow};
use crate::evidence::EvidenceRecord;

/// [`lookup_number`] as a row's number (rows hold timeline values, which are `i64`).
fn row_number(position: usize) -> i64 {
    i64::try_from(lookup_number(position)).unwrap_or(i64::MAX)
}

/// The calls whose refusal the evidence records as an entry of its own.
fn is_insert_call(kind: &str) -> bool {
    matches!(
        kind,
        "set_transform" | "set_static_transform" | "insert" | "insert_batch" | "reparent"
    )
}

/// The number of each entry of a record, found from what a recording's tables know of it:
/// an audited lookup by its `lookup` timeline value and call, a refused insert by the
/// lookups before it and its edge.
pub(super) struct Numbering {
    audited: HashMap<(i64, String), i64>,
    refused: HashMap<(i64, String, String), i64>,
}

impl Numbering {
    pub(super) fn of(record: &EvidenceRecord) -> Numbering {
        let mut audited = HashMap::new();
        let mut refused = HashMap::new();
        for (position, lookup) in record.lookups.iter().enumerate() {
            let number = row_number(position);
            let query = &lookup.query;
            if is_insert_call(&query.kind) {
                refused
                    .entry((lookup.seq, query.target.clone(), query.source.clone()))
                    .or_insert(number);
            } else if query.kind != "findings" {
                audited
                    .entry((lookup.seq, query.kind.clone()))
                    .or_insert(number);
            }
        }
        Numbering { audited, refused }
    }

    /// `lookups`, `hops` and `findings` with their `lookup` set to the number, when the
    /// record numbers every one of them; otherwise (a damaged or cut record) all keep
    /// their timeline values, so one report never mixes the two counts (which could give
    /// two lookups one number and merge their hops). Returns whether it renumbered.
    pub(super) fn apply(
        &self,
        lookups: &mut [LookupRow],
        hops: &mut [HopRow],
        findings: &mut [FindingRow],
    ) -> bool {
        let mut by_seq: HashMap<i64, i64> = HashMap::new();
        for lookup in lookups.iter() {
            match self.audited.get(&(lookup.lookup, lookup.kind.clone())) {
                Some(&number) => by_seq.insert(lookup.lookup, number),
                None => return false,
            };
        }
        let Some(hop_numbers) = hops
            .iter()
            .map(|hop| by_seq.get(&hop.lookup).copied())
            .collect::<Option<Vec<i64>>>()
        else {
            return false;
        };
        let Some(finding_numbers) = findings
            .iter()
            .map(|finding| {
                if finding.is_refusal() {
                    self.refused
                        .get(&(
                            finding.lookup,
                            finding.parent.clone(),
                            finding.child.clone(),
                        ))
                        .copied()
                } else {
                    by_seq.get(&finding.lookup).copied()
                }
            })
            .collect::<Option<Vec<i64>>>()
        else {
            return false;
        };
        for lookup in lookups.iter_mut() {
            if let Some(&number) = by_seq.get(&lookup.lookup) {
                lookup.lookup = number;
            }
        }
        for (hop, number) in hops.iter_mut().zip(hop_numbers) {
            hop.lookup = number;
        }
        for (finding, number) in findings.iter_mut().zip(finding_numbers) {
            finding.lookup = number;
        }
        true
    }
}
