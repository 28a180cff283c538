//! A recording's side: the edges it shows (with their unit, authority, kind and stamps)
//! and, from its evidence record, the exact value of every static edge a lookup used.

use std::str::FromStr;

use super::side::{EdgeKind, SideEdge, SideKind, TreeSide};
use crate::LengthUnit;
use crate::evidence::EvidenceRecord;
use crate::inspect::{Recording, RecordingKind};
use crate::tree::Pose;

impl TreeSide {
    /// The side a recording gives: each edge it shows, with its unit (none for a bag
    /// audit's recording: tf is metres), authority, kind, sample count and, for a dynamic
    /// edge, its rate over the stamps recorded; with the recording's `evidence` record, the
    /// exact value of each static edge its lookups used. A recording holds no delay or
    /// gaps, and no dynamic value at a chosen time, so none is compared.
    pub fn from_recording(recording: &Recording, evidence: Option<&EvidenceRecord>) -> TreeSide {
        let mut side = TreeSide::new(SideKind::Recording);
        let from_bag = recording.kind == RecordingKind::BagAudit;
        for row in &recording.edges {
            let mut edge = SideEdge::moving(&row.parent, &row.child);
            edge.kind = match row.kind.as_deref() {
                Some("static") => EdgeKind::Static,
                _ => EdgeKind::Dynamic,
            };
            edge.unit = if from_bag {
                None
            } else {
                row.unit
                    .as_deref()
                    .and_then(|u| LengthUnit::from_str(u).ok())
            };
            edge.authority = row.authority.clone();
            edge.samples = row.inserts as u64;
            if edge.kind == EdgeKind::Dynamic
                && let (Some(first), Some(last)) = (row.first_stamp_ns, row.last_stamp_ns)
            {
                edge.rate_hz = rate_over(row.inserts, first, last);
            }
            side.push(edge);
        }
        let named = side.frames();
        side.lone_frames = recording
            .frames
            .iter()
            .filter(|f| !named.contains(*f))
            .cloned()
            .collect();
        if let Some(record) = evidence {
            for lookup in &record.lookups {
                for used in lookup.edges.iter().filter(|e| e.is_static) {
                    if let Some(edge) = side.edges.get_mut(&used.child)
                        && edge.parent == used.parent
                        && edge.kind == EdgeKind::Static
                    {
                        edge.value = Some(Pose::from(used.parent_from_child));
                    }
                }
            }
        }
        side
    }
}

/// Samples per second from a count and the span of its stamps (one fewer than the samples
/// over the span, as [`super::side`] measures a tree's).
fn rate_over(samples: usize, first_ns: i64, last_ns: i64) -> Option<f64> {
    let span_s = last_ns.saturating_sub(first_ns) as f64 * 1e-9;
    (samples >= 2 && span_s > 0.0).then(|| (samples - 1) as f64 / span_s)
}
