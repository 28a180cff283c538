//! The `lookups` table: one row per audited lookup.

use serde::Serialize;

use super::columns::Table;
use crate::record::layout::{TIMELINE_LOOKUP, TIMELINE_STAMP};

/// One audited lookup (or chain, composition): a row of the `lookups` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LookupRow {
    /// Its number, from 1 ([`crate::evidence::lookup_number`]: its 1-based position among the evidence record's lookups).
    /// Without a readable evidence record, its place on the `lookup` timeline (the same
    /// until the first refused insert or a program's own findings).
    pub lookup: i64,
    /// `lookup`, `chain`, `compose`, ...
    pub kind: String,
    /// The frame the answer maps into.
    pub target: String,
    /// The frame the answer maps from.
    pub source: String,
    /// The query time, ns.
    pub query_ns: i64,
    /// How many hops the chain has.
    pub hops: i64,
    /// The residual after the last hop against the reference, metres (none without one).
    pub final_residual_m: Option<f64>,
    /// How many findings the lookup had.
    pub findings: i64,
    /// The worst severity among them: `none`, `info`, `warn` or `error`.
    pub worst: String,
    /// The lookup's error, if it failed.
    pub error: Option<String>,
    /// The first faulty hop as the recorder judged it (its number in application order),
    /// when the recording says (`lookups.faulty_hop`, written by newer versions).
    pub recorded_faulty_hop: Option<i64>,
}

/// The rows of one chunk of the `lookups` table.
pub(super) fn rows<'t>(t: &'t Table<'_>) -> impl Iterator<Item = LookupRow> + 't {
    (0..t.rows()).map(move |row| LookupRow {
        lookup: t.time(TIMELINE_LOOKUP, row).unwrap_or(0),
        kind: t.text("kind", row).unwrap_or_default(),
        target: t.text("target", row).unwrap_or_default(),
        source: t.text("source", row).unwrap_or_default(),
        query_ns: t
            .i64("query_ns", row)
            .or_else(|| t.time(TIMELINE_STAMP, row))
            .unwrap_or(0),
        hops: t.i64("hops", row).unwrap_or(0),
        final_residual_m: t.f64("final_residual_m", row).filter(|r| r.is_finite()),
        findings: t.i64("findings", row).unwrap_or(0),
        worst: t.text("worst", row).unwrap_or_else(|| "none".to_owned()),
        error: t.text("error", row).filter(|e| !e.is_empty()),
        recorded_faulty_hop: t.i64("faulty_hop", row).filter(|h| *h > 0),
    })
}
