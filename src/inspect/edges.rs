//! The edges a recording names: from the tree's own rows (`tree/<child>`), the `calls`
//! table's accepted inserts and the hops of audited lookups, and the frames they join.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::HopRow;
use super::columns::Table;
use crate::record::layout::TIMELINE_STAMP;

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

/// The edges and frames seen so far, chunk by chunk.
#[derive(Default)]
pub(super) struct Edges {
    frames: BTreeSet<String>,
    edges: BTreeMap<(String, String), EdgeRow>,
    /// Accepted inserts per edge (child, parent) from the `calls` table: count, stamps.
    insert_calls: BTreeMap<(String, String), Vec<i64>>,
    /// A bag audit's edges by (child, parent, static): a bag may publish one edge both
    /// static and dynamic, and its audit counts the two apart.
    bag_edges: BTreeMap<(String, String, bool), EdgeRow>,
}

fn new_edge(parent: &str, child: &str) -> EdgeRow {
    EdgeRow {
        parent: parent.to_owned(),
        child: child.to_owned(),
        unit: None,
        authority: None,
        kind: None,
        inserts: 0,
        hop_uses: 0,
        first_stamp_ns: None,
        last_stamp_ns: None,
    }
}

impl Edges {
    fn edge(&mut self, parent: &str, child: &str) -> &mut EdgeRow {
        self.frames.insert(parent.to_owned());
        self.frames.insert(child.to_owned());
        self.edges
            .entry((child.to_owned(), parent.to_owned()))
            .or_insert_with(|| new_edge(parent, child))
    }

    /// A `frames/<frame>` chunk: the frames it names.
    pub(super) fn add_frames(&mut self, t: &Table<'_>) {
        for row in 0..t.rows() {
            if let Some(frame) = t.text("CoordinateFrame:frame", row) {
                self.frames.insert(frame);
            }
        }
    }

    /// A `tree/<child>` chunk.
    pub(super) fn add_tree(&mut self, t: &Table<'_>) {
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

    /// A bag audit's `tree/<child>` (or `tree/<child>/static`) chunk: one `Transform3D`
    /// row per accepted sample, stamped on the `stamp` timeline. A tf message's lengths
    /// are metres (REP 103).
    pub(super) fn add_bag_samples(&mut self, t: &Table<'_>, is_static: bool) {
        for row in 0..t.rows() {
            let (Some(parent), Some(child)) = (
                t.text("Transform3D:parent_frame", row),
                t.text("Transform3D:child_frame", row),
            ) else {
                continue;
            };
            let stamp = t.time(TIMELINE_STAMP, row);
            self.frames.insert(parent.clone());
            self.frames.insert(child.clone());
            let edge = self
                .bag_edges
                .entry((child.clone(), parent.clone(), is_static))
                .or_insert_with(|| new_edge(&parent, &child));
            edge.inserts += 1;
            fill(&mut edge.unit, Some("m".to_owned()));
            let kind = if is_static { "static" } else { "dynamic" };
            fill(&mut edge.kind, Some(kind.to_owned()));
            note_stamp(edge, stamp);
        }
    }

    /// A `calls` chunk's accepted inserts. The `calls` table counts every insert, where an
    /// edge's metadata rows may be written only when they change.
    pub(super) fn add_inserts(&mut self, t: &Table<'_>) {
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
                .time(TIMELINE_STAMP, row)
                .or_else(|| t.i64("stamp_ns", row))
                .unwrap_or(0);
            self.edge(&parent, &child);
            self.insert_calls
                .entry((child, parent))
                .or_default()
                .push(stamp);
        }
    }

    /// A hop row as written: the edge it used, with its unit, authority, kind and stamp.
    pub(super) fn add_hop(&mut self, hop: &HopRow) {
        if !hop.parent.is_empty() || !hop.child.is_empty() {
            let edge = self.edge(&hop.parent, &hop.child);
            fill(&mut edge.unit, hop.unit.clone());
            fill(&mut edge.authority, hop.authority.clone());
            fill(&mut edge.kind, hop.kind.clone());
            note_stamp(edge, hop.edge_stamp_ns);
        }
    }

    /// The frames, sorted, and the edges, sorted by child then parent, with their inserts
    /// from the `calls` table where it has them and their uses by `hops` (every lookup's,
    /// the unchanged ones filled in).
    pub(super) fn finish(self, hops: &[HopRow]) -> (Vec<String>, Vec<EdgeRow>) {
        let mut edges = self.edges;
        for (key, stamps) in &self.insert_calls {
            if let Some(edge) = edges.get_mut(key) {
                edge.inserts = stamps.len();
                for stamp in stamps {
                    note_stamp(edge, Some(*stamp));
                }
            }
        }
        for hop in hops {
            if let Some(edge) = edges.get_mut(&(hop.child.clone(), hop.parent.clone())) {
                edge.hop_uses += 1;
            }
        }
        let mut edges: Vec<EdgeRow> = edges.into_values().collect();
        if !self.bag_edges.is_empty() {
            edges.extend(self.bag_edges.into_values());
            edges.sort_by(|a, b| (&a.child, &a.parent).cmp(&(&b.child, &b.parent)));
        }
        (self.frames.into_iter().collect(), edges)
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
