//! What a frame-audit recording holds, row by row, as it was read back.

use serde::Serialize;

use super::columns::Table;
use crate::record::layout::{self, is_under};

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

/// An edge `parent -> child` as the recording shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeRow {
    /// The parent frame.
    pub parent: String,
    /// The child frame.
    pub child: String,
    /// The unit the edge was given in (`m`, `mm`, ...), when recorded.
    pub unit: Option<String>,
    /// Who published it (a file, a node), when recorded.
    pub authority: Option<String>,
    /// `static` or `dynamic`, when recorded.
    pub kind: Option<String>,
    /// Accepted inserts of the edge (from the `calls` table; from the edge's own metadata
    /// rows in recordings without one).
    pub inserts: usize,
    /// Hops of audited lookups that used it.
    pub hop_uses: usize,
    /// The earliest edge stamp seen, ns.
    pub first_stamp_ns: Option<i64>,
    /// The latest edge stamp seen, ns.
    pub last_stamp_ns: Option<i64>,
}

/// One audited lookup (or chain, composition): a row of the `lookups` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LookupRow {
    /// Its place on the `lookup` timeline, from 1.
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

/// One hop of one lookup: a row of the `lookup/hops` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopRow {
    /// The lookup it belongs to.
    pub lookup: i64,
    /// Its number in application order, from 1 at the source end.
    pub hop: i64,
    /// `into_from_from` as the hop was applied.
    pub order: String,
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// The edge's unit.
    pub unit: Option<String>,
    /// The edge's authority.
    pub authority: Option<String>,
    /// `static` or `dynamic`.
    pub kind: Option<String>,
    /// The edge sample's stamp, ns.
    pub edge_stamp_ns: Option<i64>,
    /// The residual after this hop against the reference, metres (none without one).
    pub residual_m: Option<f64>,
}

/// One finding: a row of the `findings/table`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FindingRow {
    /// The lookup it was found in (for a refused insert, the lookups made before it).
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

impl FindingRow {
    /// Warnings and errors.
    pub fn is_problem(&self) -> bool {
        matches!(self.severity.as_str(), "warn" | "error")
    }

    /// A refused insert, not a finding of a lookup.
    pub fn is_refusal(&self) -> bool {
        self.message.starts_with("refused ")
    }
}

/// One evidence row as written: the entity it is on and its JSON text.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct EvidenceRow {
    /// The entity path, `frame_audit/evidence/...` (no leading slash).
    pub entity: String,
    /// The row's JSON.
    pub json: String,
}

/// Everything read back from a frame-audit recording, in file order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recording {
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
}

/// Where each table of the recording is, without the leading slash.
fn entity_of(chunk: &rerun::log::Chunk) -> String {
    let path = chunk.entity_path().to_string();
    path.strip_prefix('/').unwrap_or(&path).to_owned()
}

/// `true` when `entity` (with `table`) is one frame-audit writes.
pub(crate) fn is_frame_audit_entity(entity: &str, table: &Table<'_>) -> bool {
    entity == layout::LOOKUPS
        || entity == layout::HOPS
        || entity == layout::FINDING_TABLE
        || entity == layout::CALLS
        || is_under(entity, layout::EVIDENCE)
        || is_under(entity, layout::diagnosis::SCENE)
        || (is_under(entity, layout::TREE) && table.has("edge_stamp_ns"))
}

#[derive(Default)]
pub(crate) struct Builder {
    frames: std::collections::BTreeSet<String>,
    edges: std::collections::BTreeMap<(String, String), EdgeRow>,
    lookups: Vec<LookupRow>,
    hops: Vec<HopRow>,
    findings: Vec<FindingRow>,
    calls: usize,
    /// Accepted inserts per edge (child, parent) from the `calls` table: count, stamps.
    insert_calls: std::collections::BTreeMap<(String, String), Vec<i64>>,
    evidence: Vec<EvidenceRow>,
    pub(crate) frame_audit_chunks: usize,
    pub(crate) entities: std::collections::BTreeSet<String>,
}

impl Builder {
    pub(crate) fn add(&mut self, chunk: &rerun::log::Chunk) {
        let entity = entity_of(chunk);
        let table = Table::new(chunk);
        if is_frame_audit_entity(&entity, &table) {
            self.frame_audit_chunks += 1;
        }
        self.entities.insert(entity.clone());
        if entity == layout::LOOKUPS {
            self.add_lookups(&table);
        } else if entity == layout::HOPS {
            self.add_hops(&table);
        } else if entity == layout::FINDING_TABLE {
            self.add_findings(&table);
        } else if entity == layout::CALLS {
            self.add_calls(&table);
        } else if is_under(&entity, layout::EVIDENCE) {
            for row in 0..table.rows() {
                if let Some(json) = table.text("json", row) {
                    self.evidence.push(EvidenceRow {
                        entity: entity.clone(),
                        json,
                    });
                }
            }
        } else if is_under(&entity, layout::TREE) {
            self.add_tree(&table);
        } else if is_under(&entity, layout::FRAMES) {
            for row in 0..table.rows() {
                if let Some(frame) = table.text("CoordinateFrame:frame", row) {
                    self.frames.insert(frame);
                }
            }
        }
    }

    fn edge(&mut self, parent: &str, child: &str) -> &mut EdgeRow {
        self.frames.insert(parent.to_owned());
        self.frames.insert(child.to_owned());
        self.edges
            .entry((child.to_owned(), parent.to_owned()))
            .or_insert_with(|| EdgeRow {
                parent: parent.to_owned(),
                child: child.to_owned(),
                unit: None,
                authority: None,
                kind: None,
                inserts: 0,
                hop_uses: 0,
                first_stamp_ns: None,
                last_stamp_ns: None,
            })
    }

    fn add_tree(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            // Insert metadata rows, and Transform3D rows (inserts and hops alike).
            if let (Some(parent), Some(child)) = (t.text("parent", row), t.text("child", row)) {
                let stamp = t.i64("edge_stamp_ns", row);
                let edge = self.edge(&parent, &child);
                edge.inserts += 1;
                fill(&mut edge.unit, t.text("unit", row));
                fill(
                    &mut edge.authority,
                    t.text("authority", row).filter(|a| !a.is_empty()),
                );
                fill(&mut edge.kind, t.text("kind", row));
                note_stamp(edge, stamp);
            }
            if let (Some(parent), Some(child)) = (
                t.text("Transform3D:parent_frame", row),
                t.text("Transform3D:child_frame", row),
            ) {
                self.edge(&parent, &child);
            }
        }
    }

    /// The `calls` table counts every insert, where an edge's metadata rows may be
    /// written only when they change.
    fn add_calls(&mut self, t: &Table<'_>) {
        self.calls += t.rows();
        for row in 0..t.rows() {
            let call = t.text("call", row).unwrap_or_default();
            let is_insert = matches!(
                call.as_str(),
                "set_transform" | "set_static_transform" | "insert" | "reparent"
            );
            if !is_insert || t.text("outcome", row).as_deref() != Some("ok") {
                continue;
            }
            let (Some(parent), Some(child)) = (t.text("parent", row), t.text("child", row)) else {
                continue;
            };
            if parent.is_empty() || child.is_empty() {
                continue;
            }
            // The stamp timeline; older recordings also had a `stamp_ns` column.
            let stamp = t
                .time(layout::TIMELINE_STAMP, row)
                .or_else(|| t.i64("stamp_ns", row))
                .unwrap_or(0);
            self.edge(&parent, &child);
            self.insert_calls
                .entry((child, parent))
                .or_default()
                .push(stamp);
        }
    }

    fn add_lookups(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            self.lookups.push(LookupRow {
                lookup: t.time(layout::TIMELINE_LOOKUP, row).unwrap_or(0),
                kind: t.text("kind", row).unwrap_or_default(),
                target: t.text("target", row).unwrap_or_default(),
                source: t.text("source", row).unwrap_or_default(),
                query_ns: t
                    .i64("query_ns", row)
                    .or_else(|| t.time(layout::TIMELINE_STAMP, row))
                    .unwrap_or(0),
                hops: t.i64("hops", row).unwrap_or(0),
                final_residual_m: t.f64("final_residual_m", row).filter(|r| r.is_finite()),
                findings: t.i64("findings", row).unwrap_or(0),
                worst: t.text("worst", row).unwrap_or_else(|| "none".to_owned()),
                error: t.text("error", row).filter(|e| !e.is_empty()),
                recorded_faulty_hop: t.i64("faulty_hop", row).filter(|h| *h > 0),
            });
        }
    }

    fn add_hops(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            let hop = HopRow {
                lookup: t
                    .i64("lookup", row)
                    .or_else(|| t.time(layout::TIMELINE_LOOKUP, row))
                    .unwrap_or(0),
                hop: t.i64("hop", row).unwrap_or(0),
                order: t.text("order", row).unwrap_or_default(),
                parent: t.text("parent", row).unwrap_or_default(),
                child: t.text("child", row).unwrap_or_default(),
                unit: t.text("unit", row),
                authority: t.text("authority", row).filter(|a| !a.is_empty()),
                kind: t.text("kind", row),
                edge_stamp_ns: t.i64("edge_stamp_ns", row),
                residual_m: t.f64("residual_m", row).filter(|r| r.is_finite()),
            };
            if !hop.parent.is_empty() || !hop.child.is_empty() {
                let edge = self.edge(&hop.parent, &hop.child);
                fill(&mut edge.unit, hop.unit.clone());
                fill(&mut edge.authority, hop.authority.clone());
                fill(&mut edge.kind, hop.kind.clone());
                note_stamp(edge, hop.edge_stamp_ns);
            }
            self.hops.push(hop);
        }
    }

    fn add_findings(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            self.findings.push(FindingRow {
                lookup: t.time(layout::TIMELINE_LOOKUP, row).unwrap_or(0),
                stamp_ns: t
                    .time(layout::TIMELINE_STAMP, row)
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
            });
        }
    }

    pub(crate) fn finish(
        self,
        total_bytes: u64,
        truncation: Option<Truncation>,
        decoded: &super::stream::Decoded,
    ) -> Recording {
        let mut lookups = self.lookups;
        lookups.sort_by_key(|l| l.lookup);
        let mut hops = self.hops;
        hops.sort_by_key(|h| (h.lookup, h.hop));
        let hops = fill_unchanged_hops(&lookups, hops);
        let mut edges = self.edges;
        for (key, stamps) in &self.insert_calls {
            if let Some(edge) = edges.get_mut(key) {
                edge.inserts = stamps.len();
                for stamp in stamps {
                    note_stamp(edge, Some(*stamp));
                }
            }
        }
        for hop in &hops {
            if let Some(edge) = edges.get_mut(&(hop.child.clone(), hop.parent.clone())) {
                edge.hop_uses += 1;
            }
        }
        let mut findings = self.findings;
        findings.sort_by_key(|f| f.lookup);
        Recording {
            total_bytes,
            truncation,
            skipped_messages: decoded.skipped_messages,
            first_skip_reason: decoded.first_skip_reason.clone(),
            application_id: decoded.application_id.clone(),
            frames: self.frames.into_iter().collect(),
            edges: edges.into_values().collect(),
            lookups,
            hops,
            findings,
            calls: self.calls,
            evidence: self.evidence,
        }
    }
}

fn fill(slot: &mut Option<String>, value: Option<String>) {
    if slot.is_none() {
        *slot = value;
    }
}

fn note_stamp(edge: &mut EdgeRow, stamp: Option<i64>) {
    let Some(stamp) = stamp else { return };
    edge.first_stamp_ns = Some(edge.first_stamp_ns.map_or(stamp, |s| s.min(stamp)));
    edge.last_stamp_ns = Some(edge.last_stamp_ns.map_or(stamp, |s| s.max(stamp)));
}

/// The most hops a chain is taken to have: a bound on what a damaged count can allocate.
const MAX_HOPS: usize = 4096;

/// One row per hop of each lookup, in lookup order. A writer may write a hop's row only
/// when it first appears in its chain (same kind, target and source) and when it changes;
/// the lookups in between get the chain's last row for that hop. Rows of lookups the
/// table does not hold (a file cut between the two tables) are kept as they are.
pub(crate) fn fill_unchanged_hops(lookups: &[LookupRow], rows: Vec<HopRow>) -> Vec<HopRow> {
    use std::collections::{BTreeMap, HashMap};
    let mut by_lookup: BTreeMap<i64, Vec<HopRow>> = BTreeMap::new();
    for row in rows {
        by_lookup.entry(row.lookup).or_default().push(row);
    }
    let mut chains: HashMap<(&str, &str, &str), Vec<Option<HopRow>>> = HashMap::new();
    let mut out = Vec::new();
    for lookup in lookups {
        let key = (
            lookup.kind.as_str(),
            lookup.target.as_str(),
            lookup.source.as_str(),
        );
        let state = chains.entry(key).or_default();
        let n = usize::try_from(lookup.hops).unwrap_or(0).min(MAX_HOPS);
        if n == 0 {
            // A failed lookup has no hops, and the writer keeps the chain's rows through
            // it: so does the reader, or the next lookups would lose their unchanged hops.
            continue;
        }
        state.resize(n, None);
        for row in by_lookup.remove(&lookup.lookup).unwrap_or_default() {
            let slot = row
                .hop
                .checked_sub(1)
                .and_then(|k| usize::try_from(k).ok())
                .and_then(|k| state.get_mut(k));
            match slot {
                Some(slot) => *slot = Some(row),
                // A hop the lookup row does not count: keep it rather than lose it.
                None => out.push(row),
            }
        }
        for row in state.iter().flatten() {
            let mut row = row.clone();
            row.lookup = lookup.lookup;
            out.push(row);
        }
    }
    out.extend(by_lookup.into_values().flatten());
    out.sort_by_key(|h| (h.lookup, h.hop));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lookup(n: i64, hops: i64) -> LookupRow {
        LookupRow {
            lookup: n,
            kind: "lookup".into(),
            target: "odom".into(),
            source: "camera".into(),
            query_ns: n,
            hops,
            final_residual_m: None,
            findings: 0,
            worst: "none".into(),
            error: None,
            recorded_faulty_hop: None,
        }
    }

    fn hop(lookup: i64, hop: i64, residual_m: f64) -> HopRow {
        HopRow {
            lookup,
            hop,
            order: format!("h{hop}"),
            parent: format!("p{hop}"),
            child: format!("c{hop}"),
            unit: None,
            authority: None,
            kind: None,
            edge_stamp_ns: None,
            residual_m: Some(residual_m),
        }
    }

    /// `(lookup, hop, residual)` of each row after filling in the unchanged hops.
    fn filled(lookups: &[LookupRow], rows: Vec<HopRow>) -> Vec<(i64, i64, Option<f64>)> {
        fill_unchanged_hops(lookups, rows)
            .iter()
            .map(|h| (h.lookup, h.hop, h.residual_m))
            .collect()
    }

    #[test]
    fn unchanged_hops_are_carried_to_the_next_lookups() {
        let lookups = [lookup(1, 2), lookup(2, 2), lookup(3, 2), lookup(4, 0)];
        // Lookup 1 writes both hops, lookup 3 only the one that changed; lookup 4 failed.
        let rows = vec![hop(1, 1, 0.0), hop(1, 2, 0.5), hop(3, 2, 0.7)];
        assert_eq!(
            filled(&lookups, rows),
            [
                (1, 1, Some(0.0)),
                (1, 2, Some(0.5)),
                (2, 1, Some(0.0)),
                (2, 2, Some(0.5)),
                (3, 1, Some(0.0)),
                (3, 2, Some(0.7)),
            ]
        );
    }

    #[test]
    fn a_failed_lookup_between_two_keeps_the_chains_unchanged_hops() {
        // Lookup 2 failed (no hops); lookup 3 changed nothing, lookup 4 only hop 2.
        let lookups = [lookup(1, 2), lookup(2, 0), lookup(3, 2), lookup(4, 2)];
        let rows = vec![hop(1, 1, 0.0), hop(1, 2, 0.5), hop(4, 2, 0.7)];
        assert_eq!(
            filled(&lookups, rows),
            [
                (1, 1, Some(0.0)),
                (1, 2, Some(0.5)),
                (3, 1, Some(0.0)),
                (3, 2, Some(0.5)),
                (4, 1, Some(0.0)),
                (4, 2, Some(0.7)),
            ]
        );
    }

    #[test]
    fn a_hop_number_at_the_edge_of_i64_is_kept_not_overflowed() {
        let lookups = [lookup(1, 1)];
        let rows = vec![hop(1, i64::MIN, 0.1)];
        let filled = fill_unchanged_hops(&lookups, rows);
        assert_eq!(filled.len(), 1);
        assert_eq!(filled[0].hop, i64::MIN);
    }

    #[test]
    fn every_row_per_lookup_is_kept_as_is_and_a_huge_count_allocates_nothing() {
        let lookups = [lookup(1, 1), lookup(2, i64::MAX)];
        let rows = vec![hop(1, 1, 0.1), hop(2, 1, 0.2), hop(9, 1, 0.3)];
        let filled = fill_unchanged_hops(&lookups, rows);
        let got: Vec<(i64, Option<f64>)> =
            filled.iter().map(|h| (h.lookup, h.residual_m)).collect();
        assert_eq!(got, [(1, Some(0.1)), (2, Some(0.2)), (9, Some(0.3))]);
    }
}
