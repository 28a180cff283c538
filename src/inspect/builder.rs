//! From decoded chunks to a [`Recording`]: which chunks are frame-audit's, and which table
//! each one adds rows to.

use std::collections::BTreeSet;

use super::columns::Table;
use super::diagnosis::{self, DiagnosisRow};
use super::diff_lines::{DIFF_LEFT_FRAMES, DIFF_LINES, DIFF_RIGHT_FRAMES, DIFF_SIDES, DiffRow};
use super::edges::Edges;
use super::hops::fill_unchanged_hops;
use super::logged::{self, LoggedFinding, ProgramLine};
use super::numbering::Numbering;
use super::{EvidenceRow, FindingRow, HopRow, LookupRow, Recording, RecordingKind, Truncation};
use super::{evidence, findings, hops, lookups};
use crate::record::layout::{self, is_under};

/// Where each table of the recording is, without the leading slash.
fn entity_of(chunk: &rerun::log::Chunk) -> String {
    let path = chunk.entity_path().to_string();
    path.strip_prefix('/').unwrap_or(&path).to_owned()
}

/// `true` when `entity` is one a bag audit's recording writes.
fn is_bag_entity(entity: &str) -> bool {
    entity == layout::FINDINGS
        || entity == layout::SCENE
        || [
            layout::TREE,
            layout::FRAMES,
            layout::bag::RATE,
            layout::bag::DELAY,
        ]
        .iter()
        .any(|root| is_under(entity, root))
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
    /// A bag audit's recording (by its application id): its rows are read as the bag
    /// recorder writes them.
    bag: bool,
    /// A diff's recording (by its application id): its sides and difference lines.
    diff: Option<DiffRow>,
    /// Chunks under the diagnosis's scene were seen.
    diagnosis_seen: bool,
    diagnosis: DiagnosisRow,
    bag_findings: Vec<LoggedFinding>,
    program_lines: Vec<ProgramLine>,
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
    /// A builder for a recording whose application id is `application_id`.
    pub(crate) fn new(application_id: Option<&str>) -> Builder {
        Builder {
            bag: application_id == Some(super::BAG_APPLICATION_ID),
            diff: (application_id == Some(super::DIFF_APPLICATION_ID)).then(DiffRow::default),
            ..Builder::default()
        }
    }

    pub(crate) fn add(&mut self, chunk: &rerun::log::Chunk) {
        let entity = entity_of(chunk);
        let table = Table::new(chunk);
        self.entities.insert(entity.clone());
        if self.bag && is_bag_entity(&entity) {
            self.add_bag(&entity, &table);
            return;
        }
        if let Some(diff) = &mut self.diff
            && is_under(&entity, "diff")
        {
            // The two trees' points and strips are the view's; the sides and the lines
            // are what the diff found.
            self.frame_audit_chunks += 1;
            if entity == DIFF_SIDES {
                diff.add_sides(&table);
            } else if entity == DIFF_LINES {
                diff.add_lines(&table);
            } else if entity == DIFF_LEFT_FRAMES || entity == DIFF_RIGHT_FRAMES {
                diff.add_frames(entity == DIFF_LEFT_FRAMES, &table);
            }
            return;
        }
        if is_frame_audit_entity(&entity, &table) {
            self.frame_audit_chunks += 1;
        }
        if is_under(&entity, layout::diagnosis::SCENE) {
            self.diagnosis_seen = true;
            if let Some(rank) = entity
                .strip_prefix(layout::diagnosis::HYPOTHESES)
                .and_then(|rest| rest.strip_prefix('/'))
            {
                diagnosis::add_hypothesis(rank, &table, &mut self.diagnosis);
            }
        } else if entity == layout::diagnosis::REPORT {
            diagnosis::add_report(&table, &mut self.diagnosis);
        } else if entity == layout::FINDINGS {
            diagnosis::add_line(&table, &mut self.diagnosis);
        } else if entity == layout::PROGRAM_EVENTS {
            logged::add_program_lines(&table, &mut self.program_lines);
        } else if entity == layout::LOOKUPS {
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

    /// A chunk of a bag audit's recording: the tree's samples, the frames, the findings
    /// log (rate and delay series count as the recording's but add no rows here).
    /// Anything else in it (evidence rows, a findings table, should a bag recording hold
    /// them) is read as in any frame-audit recording.
    fn add_bag(&mut self, entity: &str, table: &Table<'_>) {
        self.frame_audit_chunks += 1;
        if is_under(entity, layout::TREE) {
            let is_static = entity
                .rsplit('/')
                .next()
                .is_some_and(|last| last == layout::bag::STATIC_EDGE);
            self.edges.add_bag_samples(table, is_static);
        } else if is_under(entity, layout::FRAMES) {
            self.edges.add_frames(table);
        } else if entity == layout::FINDINGS {
            logged::add_bag_lines(table, &mut self.bag_findings);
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
        let mut hops = fill_unchanged_hops(&lookups, hops);
        let mut findings = self.findings;
        // Numbered as every output numbers them: by their place in the evidence record.
        let record = crate::evidence::rows::assemble(
            self.evidence
                .iter()
                .map(|row| (row.entity.as_str(), row.json.as_str())),
        );
        let record = record.ok();
        if let Some(record) = &record {
            if !Numbering::of(record).apply(&mut lookups, &mut hops, &mut findings) {
                log::warn!(
                    "the evidence record does not hold every lookup the recording shows; \
                     lookups are numbered by the recording's lookup timeline"
                );
            }
            lookups.sort_by_key(|l| l.lookup);
            hops.sort_by_key(|h| (h.lookup, h.hop));
        }
        findings.sort_by_key(|f| f.lookup);
        let (mut frames, edges) = self.edges.finish(&hops);
        if let Some(diff) = &self.diff {
            // A diff's recording has no tree rows: its frames are those both sides name.
            frames.extend(diff.left.frames.iter().chain(&diff.right.frames).cloned());
            frames.sort();
            frames.dedup();
        }
        let kind = if self.bag {
            RecordingKind::BagAudit
        } else if self.diff.is_some() {
            RecordingKind::Diff
        } else if self.diagnosis_seen {
            RecordingKind::Diagnosis
        } else {
            RecordingKind::Recorder
        };
        let diagnosis = (kind == RecordingKind::Diagnosis).then_some(self.diagnosis);
        Recording {
            kind,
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
            bag_findings: self.bag_findings,
            program_lines: self.program_lines,
            diagnosis,
            diff: self.diff,
            record,
        }
    }
}
