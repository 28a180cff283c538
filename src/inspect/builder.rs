//! From decoded chunks to a [`Recording`]: which chunks are frame-audit's, and which table
//! each one adds rows to.

use std::collections::BTreeSet;

use super::columns::Table;
use super::edges::Edges;
use super::hops::fill_unchanged_hops;
use super::{EvidenceRow, FindingRow, HopRow, LookupRow, Recording, Truncation};
use super::{evidence, findings, hops, lookups};
use crate::record::layout::{self, is_under};

/// Where each table of the recording is, without the leading slash.
fn entity_of(chunk: &rerun::log::Chunk) -> String {
    let path = chunk.entity_path().to_string();
    path.strip_prefix('/').unwrap_or(&path).to_owned()
}

/// `true` when `entity` (with `table`) is one frame-audit writes.
fn is_frame_audit_entity(entity: &str, table: &Table<'_>) -> bool {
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
    edges: Edges,
    lookups: Vec<LookupRow>,
    hops: Vec<HopRow>,
    findings: Vec<FindingRow>,
    calls: usize,
    evidence: Vec<EvidenceRow>,
    pub(crate) frame_audit_chunks: usize,
    pub(crate) entities: BTreeSet<String>,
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
            self.lookups.extend(lookups::rows(&table));
        } else if entity == layout::HOPS {
            for hop in hops::rows(&table) {
                self.edges.add_hop(&hop);
                self.hops.push(hop);
            }
        } else if entity == layout::FINDING_TABLE {
            self.findings.extend(findings::rows(&table));
        } else if entity == layout::CALLS {
            self.calls += table.rows();
            self.edges.add_inserts(&table);
        } else if is_under(&entity, layout::EVIDENCE) {
            self.evidence.extend(evidence::rows(&entity, &table));
        } else if is_under(&entity, layout::TREE) {
            self.edges.add_tree(&table);
        } else if is_under(&entity, layout::FRAMES) {
            self.edges.add_frames(&table);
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
        let (frames, edges) = self.edges.finish(&hops);
        let mut findings = self.findings;
        findings.sort_by_key(|f| f.lookup);
        Recording {
            total_bytes,
            truncation,
            skipped_messages: decoded.skipped_messages,
            first_skip_reason: decoded.first_skip_reason.clone(),
            application_id: decoded.application_id.clone(),
            frames,
            edges,
            lookups,
            hops,
            findings,
            calls: self.calls,
            evidence: self.evidence,
        }
    }
}
