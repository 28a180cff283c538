//! Read-only access to every buffered sample of every edge, for writing a tree out (to a
//! tree file) without losing anything.

use super::FrameTree;
use super::Pose;
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::Authority;

/// One edge with every sample it holds, exactly as stored (rotation normalised, translation
/// in metres).
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeSamples {
    /// The parent frame.
    pub parent: FrameId,
    /// The child frame.
    pub child: FrameId,
    /// The unit the edge is declared in.
    pub unit: LengthUnit,
    /// Whether it holds at every time.
    pub is_static: bool,
    /// The authority of its latest sample.
    pub authority: Option<Authority>,
    /// Every buffered sample, oldest first.
    pub samples: Vec<(Stamp, Pose)>,
}

impl FrameTree {
    /// Every edge with all its buffered samples, in the order the edges were first
    /// created (parents need not come first).
    pub fn export_edges(&self) -> Vec<EdgeSamples> {
        let inner = self.read();
        inner
            .nodes
            .iter()
            .filter_map(|node| {
                let edge = node.edge.as_ref()?;
                let parent = inner.nodes.get(edge.parent as usize)?.frame;
                Some(EdgeSamples {
                    parent,
                    child: node.frame,
                    unit: edge.unit,
                    is_static: edge.is_static,
                    authority: edge.authority.clone(),
                    samples: edge
                        .buffer
                        .samples()
                        .iter()
                        .map(|s| (Stamp::from_nanos(s.stamp_ns), s.pose))
                        .collect(),
                })
            })
            .collect()
    }
}
