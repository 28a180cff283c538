//! The chain under diagnosis: the edges of the path from the source frame to the target
//! frame, each with its value at the query time, read from the tree under one read lock.
//!
//! Unlike a lookup, an edge whose data ends before the query time is not an error here:
//! it is evaluated at its newest sample (as a pipeline that skips the extrapolation check
//! does), marked, and linearly extrapolated for the stale-sample hypothesis.

use nalgebra::{Quaternion, UnitQuaternion};

use super::error::DiagnoseError;
use crate::frame::{FrameId, FrameName, LengthUnit, Stamp};
use crate::tree::{FrameTree, HopDirection, Inner, Pose};

/// Where the query time falls outside an edge's buffered data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Clamp {
    /// The query time is past the newest sample (stamp in ns): the newest was used.
    PastNewest(i64),
    /// The query time is before the oldest sample: the oldest was used.
    BeforeOldest(i64),
}

/// One edge of the chain.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChainEdge {
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) direction: HopDirection,
    pub(crate) is_static: bool,
    pub(crate) unit: LengthUnit,
    /// `parent_from_child` at the query time (clamped to the buffer, see `clamp`).
    pub(crate) value: Pose,
    pub(crate) clamp: Option<Clamp>,
    /// For an edge past its data: the value linearly extrapolated to the query time.
    pub(crate) extrapolated: Option<Pose>,
    /// The node in the tree, to read its samples for the stale-sample search.
    pub(crate) node: u32,
}

impl ChainEdge {
    /// The hop as applied: `parent_from_child` going up, its inverse going down.
    pub(crate) fn hop(&self, parent_from_child: &Pose) -> Pose {
        match self.direction {
            HopDirection::Up => *parent_from_child,
            HopDirection::Down => parent_from_child.inverse(),
        }
    }
}

/// The edges from source to target (in the order they are applied) and the query time.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Chain {
    pub(crate) edges: Vec<ChainEdge>,
    pub(crate) query_ns: i64,
}

/// `later` extrapolated from `earlier` (at `earlier_ns`) and itself (at `later_ns`) to
/// `at_ns`, at constant linear and angular velocity.
fn extrapolate(earlier: &Pose, earlier_ns: i64, later: &Pose, later_ns: i64, at_ns: i64) -> Pose {
    let gap = (later_ns - earlier_ns) as f64;
    if gap <= 0.0 {
        return *later;
    }
    let factor = (at_ns - later_ns) as f64 / gap;
    let quaternion = |p: &Pose| {
        let [x, y, z, w] = p.rotation_xyzw;
        UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z))
    };
    let (q0, q1) = (quaternion(earlier), quaternion(later));
    let step = q1 * q0.inverse();
    let rotation = step.powf(factor) * q1;
    let t = |i: usize| {
        later.translation_m[i] + (later.translation_m[i] - earlier.translation_m[i]) * factor
    };
    Pose {
        rotation_xyzw: [rotation.i, rotation.j, rotation.k, rotation.w],
        translation_m: [t(0), t(1), t(2)],
    }
}

impl Chain {
    /// Reads the path `target <- source` from `tree` at `query`.
    pub(crate) fn read(
        tree: &FrameTree,
        target: FrameId,
        source: FrameId,
        query: Stamp,
    ) -> Result<Chain, DiagnoseError> {
        // The tree's own path finding gives typed errors (unknown frame with suggestions,
        // no path with both roots); the edges are then read under one lock.
        let frames = tree.chain(target, source)?;
        let inner = tree.read();
        let edges = edges_of(&inner, &frames, query.nanos()).ok_or(DiagnoseError::TreeChanged)?;
        Ok(Chain {
            edges,
            query_ns: query.nanos(),
        })
    }

    /// Calls `each` with the stamp and `parent_from_child` of every buffered sample of
    /// edge `index` (nothing for a static edge).
    pub(crate) fn for_each_sample(
        &self,
        tree: &FrameTree,
        index: usize,
        mut each: impl FnMut(i64, &Pose),
    ) {
        let Some(edge) = self.edges.get(index) else {
            return;
        };
        if edge.is_static {
            return;
        }
        let inner = tree.read();
        if let Some(tree_edge) = inner
            .nodes
            .get(edge.node as usize)
            .and_then(|n| n.edge.as_ref())
            .filter(|e| !e.is_static)
        {
            for sample in tree_edge.buffer.samples() {
                each(sample.stamp_ns, &sample.pose);
            }
        }
    }
}

fn edges_of(inner: &Inner, frames: &[FrameId], query_ns: i64) -> Option<Vec<ChainEdge>> {
    let mut edges = Vec::with_capacity(frames.len().saturating_sub(1));
    for pair in frames.windows(2) {
        let (from, into) = (pair[0], pair[1]);
        let (from_node, into_node) = (
            inner.find(FrameName::Id(from))?,
            inner.find(FrameName::Id(into))?,
        );
        // Going up, `from` is the child; going down, `into` is.
        let from_parent = inner.nodes.get(from_node as usize)?.parent();
        let (child_node, direction) = if from_parent == into_node {
            (from_node, HopDirection::Up)
        } else {
            (into_node, HopDirection::Down)
        };
        let node = inner.nodes.get(child_node as usize)?;
        let edge = node.edge.as_ref()?;
        let parent = inner.nodes.get(edge.parent as usize)?.frame;
        let buffer = &edge.buffer;
        let samples = buffer.samples();
        let (value, clamp, extrapolated) = if edge.is_static {
            (samples.first()?.pose, None, None)
        } else {
            let (oldest, newest) = (samples.first()?, samples.last()?);
            if query_ns > newest.stamp_ns {
                let extrapolated = samples
                    .len()
                    .checked_sub(2)
                    .and_then(|i| samples.get(i))
                    .map(|earlier| {
                        extrapolate(
                            &earlier.pose,
                            earlier.stamp_ns,
                            &newest.pose,
                            newest.stamp_ns,
                            query_ns,
                        )
                    });
                (
                    newest.pose,
                    Some(Clamp::PastNewest(newest.stamp_ns)),
                    extrapolated,
                )
            } else if query_ns < oldest.stamp_ns {
                (
                    oldest.pose,
                    Some(Clamp::BeforeOldest(oldest.stamp_ns)),
                    None,
                )
            } else {
                (buffer.sample_at(query_ns).ok()?.0, None, None)
            }
        };
        edges.push(ChainEdge {
            parent,
            child: node.frame,
            direction,
            is_static: edge.is_static,
            unit: edge.unit,
            value,
            clamp,
            extrapolated,
            node: child_node,
        });
    }
    Some(edges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Transform;

    #[test]
    fn the_chain_reproduces_the_lookup_and_clamps_past_the_data() {
        let tree = FrameTree::new();
        tree.set_static_transform(
            &Transform::builder("map", "odom")
                .rpy(0.0, 0.0, 0.4)
                .translation_m([1.0, 2.0, 0.0])
                .build()
                .unwrap(),
        )
        .unwrap();
        for k in 0..10 {
            tree.set_transform(
                &Transform::builder("odom", "base_link")
                    .rpy(0.0, 0.0, 0.1 * k as f64)
                    .translation_m([0.5 * k as f64, 0.0, 0.0])
                    .stamp(Stamp::from_nanos(k * 100))
                    .build()
                    .unwrap(),
            )
            .unwrap();
        }
        tree.set_static_transform(
            &Transform::builder("map", "dock")
                .translation_m([3.0, 0.0, 0.0])
                .build()
                .unwrap(),
        )
        .unwrap();
        let (target, source) = (
            FrameId::new("dock").unwrap(),
            FrameId::new("base_link").unwrap(),
        );
        let chain = Chain::read(&tree, target, source, Stamp::from_nanos(450)).unwrap();
        let lookup = tree.lookup(target, source, Stamp::from_nanos(450)).unwrap();
        let p = [0.3, -0.2, 0.9];
        let mut x = p;
        for edge in &chain.edges {
            x = edge.hop(&edge.value).apply_point(x);
        }
        let y = lookup.apply_point(p);
        assert!((0..3).all(|i| (x[i] - y[i]).abs() < 1e-12), "{x:?} {y:?}");
        assert_eq!(chain.edges[2].direction, HopDirection::Down);

        // 0.3 ticks past the data: newest used, extrapolation continues the motion.
        let late = Chain::read(&tree, target, source, Stamp::from_nanos(930)).unwrap();
        assert_eq!(late.edges[0].clamp, Some(Clamp::PastNewest(900)));
        let ahead = late.edges[0].extrapolated.unwrap();
        assert!((ahead.translation_m[0] - 4.65).abs() < 1e-9, "{ahead:?}");
    }
}
