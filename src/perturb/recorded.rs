//! The path as a perturbation test read it, kept in its result: each hop's exact value at
//! the query time and, for a latency, at `t - L`, with the samples each came from. A
//! replay rebuilds the chain from these values bit for bit and runs the same numbers
//! again (the seed included), so what it checks is that this build and machine compute
//! the same result from the same edges.

use serde::{Deserialize, Serialize};

use super::chain::PathEdge;
use crate::frame::{FrameId, Stamp};
use crate::tree::{Hop, HopDirection, HopSamples, Pose};

/// One sample as the tree stored it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UsedSample {
    /// Its stamp (ns).
    pub stamp_ns: i64,
    /// `parent_from_child`'s rotation, `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
    /// `parent_from_child`'s translation (m).
    pub translation_m: [f64; 3],
}

/// A value of an edge as a lookup evaluated it: the pose and the samples it came from
/// (one, or two and the interpolation factor).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeValue {
    /// `parent_from_child`'s rotation, `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
    /// `parent_from_child`'s translation (m).
    pub translation_m: [f64; 3],
    /// The samples read.
    pub samples: Vec<UsedSample>,
    /// Between two samples: the factor from the first to the second.
    pub factor: Option<f64>,
}

impl EdgeValue {
    fn of(hop: &Hop) -> EdgeValue {
        let sample = |stamp: Stamp, pose: &Pose| UsedSample {
            stamp_ns: stamp.nanos(),
            rotation_xyzw: pose.rotation_xyzw,
            translation_m: pose.translation_m,
        };
        let (samples, factor) = match &hop.samples {
            HopSamples::Static { stamp } | HopSamples::Exact { stamp } => {
                (vec![sample(*stamp, &hop.parent_from_child)], None)
            }
            HopSamples::Between {
                earlier,
                later,
                factor,
                earlier_pose,
                later_pose,
            } => (
                vec![sample(*earlier, earlier_pose), sample(*later, later_pose)],
                Some(*factor),
            ),
        };
        EdgeValue {
            rotation_xyzw: hop.parent_from_child.rotation_xyzw,
            translation_m: hop.parent_from_child.translation_m,
            samples,
            factor,
        }
    }

    fn pose(&self) -> Pose {
        Pose {
            rotation_xyzw: self.rotation_xyzw,
            translation_m: self.translation_m,
        }
    }
}

/// One hop of the path, as read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedHop {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// Which way the path crosses it.
    pub direction: HopDirection,
    /// Whether it holds at every time.
    pub is_static: bool,
    /// Its value at the query time.
    pub value: EdgeValue,
    /// A dynamic edge's value at `t - L`, when a latency was asked.
    pub late: Option<EdgeValue>,
}

pub(crate) fn recorded_hop(hop: &Hop) -> RecordedHop {
    RecordedHop {
        parent: hop.parent,
        child: hop.child,
        direction: hop.direction,
        is_static: hop.is_static,
        value: EdgeValue::of(hop),
        late: None,
    }
}

pub(crate) fn late_value(hop: &Hop) -> EdgeValue {
    EdgeValue::of(hop)
}

fn edge_of(hop: &RecordedHop, value: &EdgeValue) -> PathEdge {
    PathEdge::new(
        hop.parent,
        hop.child,
        hop.direction,
        hop.is_static,
        value.pose(),
    )
}

/// The chain's edges at the query time.
pub(crate) fn edges_now(hops: &[RecordedHop]) -> Vec<PathEdge> {
    hops.iter().map(|hop| edge_of(hop, &hop.value)).collect()
}

/// The dynamic edges at `t - L` (`None` for a static edge or without a latency).
pub(crate) fn edges_late(hops: &[RecordedHop]) -> Vec<Option<PathEdge>> {
    hops.iter()
        .map(|hop| hop.late.as_ref().map(|late| edge_of(hop, late)))
        .collect()
}
