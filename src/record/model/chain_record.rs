//! The record of an audited lookup, chain, composition or check: its hops in the order
//! applied, its findings, and what the evidence needs of a tree query.

use crate::check::{Finding, Severity};
use crate::evidence::FailureCategory;
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::observe::TimeTravel;
use crate::transform::{Authority, Transform};
use crate::tree::{HopDirection, HopSamples, LookupTime, Pose};

/// What the evidence needs of a tree hop: the exact samples and values, in f64.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TreeHop {
    pub(crate) samples: HopSamples,
    /// The edge's exact value at the evaluation time.
    pub(crate) parent_from_child: Pose,
    /// The nominal tree's value of the same edge and its unit, when it holds the edge.
    pub(crate) reference: Option<(Pose, LengthUnit)>,
}

/// What the evidence needs of a tree query beyond the chain: the time asked for, time
/// travel, and the exact answer.
#[derive(Debug, Clone)]
pub(crate) struct TreeQuery {
    pub(crate) at: LookupTime,
    pub(crate) time_travel: Option<TimeTravel>,
    /// The time the chain was evaluated at (none when the lookup failed).
    pub(crate) evaluated_at: Option<Stamp>,
    /// Whether the stamps were checked (at [`ChainRecord::query`]).
    pub(crate) checks_stamps: bool,
    /// `target_from_source`, exact.
    pub(crate) answer: Option<Pose>,
}

/// One hop of an audited chain, in the order the hops are applied (source side first).
#[derive(Debug, Clone)]
pub(crate) struct HopRecord {
    /// The frame the hop maps into and the frame it maps from.
    pub(crate) into: FrameId,
    pub(crate) from: FrameId,
    /// The underlying edge, `parent_from_child` (for a tree hop it may be crossed Down).
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) direction: HopDirection,
    pub(crate) unit: LengthUnit,
    pub(crate) authority: Option<Authority>,
    pub(crate) is_static: bool,
    /// The stamp of the sample(s) used (the lookup time when interpolated).
    pub(crate) edge_stamp: Stamp,
    /// The interpolation factor, when the hop was interpolated.
    pub(crate) factor: Option<f64>,
    /// The edge's value `parent_from_child`: rotation (row-major) and translation (m).
    pub(crate) parent_from_child_rows: [[f64; 3]; 3],
    pub(crate) parent_from_child_m: [f64; 3],
    /// The probe point after this hop, in `into`, and the reference's.
    pub(crate) point_m: [f64; 3],
    pub(crate) reference_m: Option<[f64; 3]>,
    pub(crate) residual_m: Option<f64>,
    /// Where the source frame's origin and axes are, seen from `into`, after this hop.
    pub(crate) partial_origin_m: [f64; 3],
    pub(crate) partial_axes: [[f64; 3]; 3],
    /// Per-edge check values.
    pub(crate) determinant: f64,
    pub(crate) orthonormality: f64,
    pub(crate) translation_length_m: f64,
    pub(crate) age_s: Option<f64>,
    /// The exact edge, for a hop of a tree lookup.
    pub(crate) tree: Option<TreeHop>,
    /// For a chain of the caller's own audited against a reference chain: the reference
    /// transform of this hop, as given (the evidence keeps it, so a replay can rebuild it).
    pub(crate) own_reference: Option<Transform>,
}

/// An audited lookup, chain, composition or check.
#[derive(Debug, Clone)]
pub(crate) struct ChainRecord {
    pub(crate) kind: &'static str,
    pub(crate) target: FrameId,
    pub(crate) source: FrameId,
    pub(crate) query: Stamp,
    pub(crate) hops: Vec<HopRecord>,
    pub(crate) findings: Vec<Finding>,
    /// Why the operation failed, when it did (an extrapolation, an unknown frame).
    pub(crate) error: Option<String>,
    /// Whether a failure is a problem worth a log line (a `can_transform` that answers
    /// `false` is ordinary control flow: it goes to the tables only).
    pub(crate) error_is_finding: bool,
    /// How long a `lookup_wait` took.
    pub(crate) waited_ns: Option<i64>,
    /// Assigned on the calling thread so lookups and steps follow call order.
    pub(crate) lookup_seq: i64,
    pub(crate) first_step: i64,
    /// The call's place among all recorded calls (assigned when queued).
    pub(crate) call_seq: i64,
    /// A hop whose residual exceeds this departs from the reference (the nominal
    /// tolerance); the viewer draws it red.
    pub(crate) residual_tolerance_m: f64,
    /// The probe point pushed through, in the source frame.
    pub(crate) probe_m: [f64; 3],
    /// For a tree lookup: what the evidence needs of its query.
    pub(crate) tree_query: Option<Box<TreeQuery>>,
    /// The caller's category for this record's failures (assigned when queued).
    pub(crate) category: Option<FailureCategory>,
    /// For a chain of the caller's own: the time its stamps were checked at, if given.
    pub(crate) own_query: Option<Stamp>,
    /// For a known-point check: where the point is known to be in the target frame.
    pub(crate) expected_m: Option<[f64; 3]>,
}

impl ChainRecord {
    /// Notes what a tree lookup asked for: the time, and time travel's other half. A
    /// failed lookup's record gets its query this way too.
    pub(crate) fn asked(&mut self, at: LookupTime, time_travel: Option<TimeTravel>) {
        let query = self.tree_query.get_or_insert_with(|| {
            Box::new(TreeQuery {
                at,
                time_travel: None,
                evaluated_at: None,
                checks_stamps: false,
                answer: None,
            })
        });
        query.at = at;
        query.time_travel = time_travel;
    }

    pub(crate) fn worst(&self) -> Option<Severity> {
        let worst_finding = self.findings.iter().map(|f| f.severity).max();
        if self.error.is_some() && self.error_is_finding {
            return Some(Severity::Error);
        }
        worst_finding
    }

    /// Rows this record becomes at most, for the dropped-row count. Always: the lookup
    /// row, the call row, a table row per finding (and the failure's). When they change
    /// (the viewer's rows are written on change): per hop its edge, hop-table row and
    /// segment; per chain its plots, probe and summary.
    pub(crate) fn row_count(&self) -> u64 {
        let per_hop = 3 * self.hops.len();
        let per_chain = if self.hops.is_empty() { 0 } else { 7 };
        let errors = usize::from(self.error.is_some() && self.error_is_finding);
        (2 + per_hop + per_chain + errors + self.findings.len()) as u64
    }
}
