//! The `findings/table`: one row per finding per lookup.

use serde::Serialize;

use super::columns::Table;
use crate::record::layout::{TIMELINE_LOOKUP, TIMELINE_STAMP};

/// One finding: a row of the `findings/table`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FindingRow {
    /// The number of the lookup it was found in ([`crate::evidence::lookup_number`]: its 1-based position among the evidence record's lookups; for a refused insert, the
    /// insert's own number). Without a readable evidence record, the `lookup` timeline.
    pub lookup: i64,
    /// Its time on the `stamp` timeline, ns.
    pub stamp_ns: i64,
    /// The check's name (`unit_plausibility`, ...).
    pub check: String,
    /// `info`, `warn` or `error`.
    pub severity: String,
    /// The edge or chain it concerns, as `into_from_from`.
    pub order: String,
    /// The subject's into-frame.
    pub parent: String,
    /// The subject's from-frame.
    pub child: String,
    /// The subject's unit.
    pub unit: Option<String>,
    /// For a finding about one edge of a chain: its index in composition order (0 is the
    /// leftmost factor, the target end).
    pub hop: Option<i64>,
    /// The measured value.
    pub measured: Option<f64>,
    /// The threshold it was compared with.
    pub threshold: Option<f64>,
    /// The finding in words.
    pub message: String,
}

/// Whether a severity, as recordings write it, is a problem: a warning or an error.
pub(super) fn is_problem_severity(severity: &str) -> bool {
    matches!(severity, "warn" | "error")
}

impl FindingRow {
    /// Warnings and errors.
    pub fn is_problem(&self) -> bool {
        is_problem_severity(&self.severity)
    }

    /// A refused insert, not a finding of a lookup.
    pub fn is_refusal(&self) -> bool {
        self.message.starts_with("refused ")
    }
}

/// The rows of one chunk of the `findings/table`.
pub(super) fn rows<'t>(t: &'t Table<'_>) -> impl Iterator<Item = FindingRow> + 't {
    (0..t.rows()).map(move |row| FindingRow {
        lookup: t.time(TIMELINE_LOOKUP, row).unwrap_or(0),
        stamp_ns: t
            .time(TIMELINE_STAMP, row)
            .or_else(|| t.i64("stamp_ns", row))
            .unwrap_or(0),
        check: t.text("check", row).unwrap_or_default(),
        severity: t.text("severity", row).unwrap_or_default(),
        order: t.text("order", row).unwrap_or_default(),
        parent: t.text("parent", row).unwrap_or_default(),
        child: t.text("child", row).unwrap_or_default(),
        unit: t.text("unit", row).filter(|u| !u.is_empty()),
        hop: t.i64("hop", row).filter(|h| *h >= 0),
        measured: t.f64("measured", row).filter(|m| m.is_finite()),
        threshold: t.f64("threshold", row).filter(|m| m.is_finite()),
        message: t.text("message", row).unwrap_or_default(),
    })
}
