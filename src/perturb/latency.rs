//! How far the point moves when the dynamic edges are read late: each dynamic edge
//! evaluated at `t - L` from its own samples (interpolated, as a lookup would), alone and
//! then all together. Static edges hold at every time and do not move.

use serde::{Deserialize, Serialize};

use super::chain::{PathChain, PathEdge};
use super::error::PerturbError;
use super::mat3;
use crate::frame::FrameId;
use crate::tree::FrameTree;

/// One dynamic edge read late, alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeLatency {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// The time it was read at (ns): the query time less the latency.
    pub read_at_ns: i64,
    /// How far the landed point moves (m).
    pub moved_m: f64,
}

/// The point under a latency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Latency {
    /// The latency (ms), as given.
    pub latency_ms: f64,
    /// How far the landed point moves with every dynamic edge read late (m).
    pub moved_m: f64,
    /// Where it lands then (target frame, m).
    pub landed_m: [f64; 3],
    /// Each dynamic edge alone, in path order.
    pub per_edge: Vec<EdgeLatency>,
}

/// The latency in ns, refusing what is not a duration.
pub(crate) fn latency_ns(latency_ms: f64) -> Result<i64, PerturbError> {
    let ns = latency_ms * 1e6;
    // Ten years is far beyond any bag; past it (or negative, or NaN) is a typo.
    if !ns.is_finite() || ns < 0.0 || ns > 3.2e17 {
        return Err(PerturbError::BadLatency { latency_ms });
    }
    Ok(ns.round() as i64)
}

pub(crate) fn run(
    tree: &FrameTree,
    chain: &PathChain,
    latency_ms: f64,
) -> Result<Latency, PerturbError> {
    let lag_ns = latency_ns(latency_ms)?;
    let read_at_ns = chain.at_ns.saturating_sub(lag_ns);
    // Each dynamic edge's value at `t - L`, read under one lock.
    let late: Vec<Option<PathEdge>> = {
        let inner = tree.read();
        chain
            .edges
            .iter()
            .map(|edge| {
                if edge.is_static {
                    return Ok(None);
                }
                let changed = || PerturbError::TreeChanged {
                    parent: edge.parent,
                    child: edge.child,
                };
                let node = inner
                    .find_id(edge.child)
                    .and_then(|n| inner.nodes.get(n as usize))
                    .ok_or_else(changed)?;
                let tree_edge = node.edge.as_ref().ok_or_else(changed)?;
                if inner.nodes.get(tree_edge.parent as usize).map(|p| p.frame) != Some(edge.parent)
                {
                    return Err(changed());
                }
                let buffer = &tree_edge.buffer;
                let pose = buffer.pose_at(read_at_ns).ok_or_else(|| {
                    PerturbError::LatencyExtrapolation {
                        parent: edge.parent,
                        child: edge.child,
                        latency_ms,
                        read_at_ns,
                        oldest_ns: buffer.oldest_ns().unwrap_or(0),
                        newest_ns: buffer.newest_ns().unwrap_or(0),
                    }
                })?;
                Ok(Some(PathEdge {
                    parent_from_child: pose,
                    rotation: mat3::from_quat_xyzw(pose.rotation_xyzw),
                    ..edge.clone()
                }))
            })
            .collect::<Result<_, PerturbError>>()?
    };
    let landed = chain.landed_m();
    let distance = |p: [f64; 3]| {
        ((p[0] - landed[0]).powi(2) + (p[1] - landed[1]).powi(2) + (p[2] - landed[2]).powi(2))
            .sqrt()
    };
    let per_edge = chain
        .edges
        .iter()
        .enumerate()
        .filter_map(|(k, edge)| {
            let late_edge = late[k].as_ref()?;
            let alone = chain.landed_from(k, late_edge.apply(chain.points_m[k]));
            Some(EdgeLatency {
                parent: edge.parent,
                child: edge.child,
                read_at_ns,
                moved_m: distance(alone),
            })
        })
        .collect();
    let mut q = chain.point_m;
    for (edge, late_edge) in chain.edges.iter().zip(&late) {
        q = late_edge.as_ref().unwrap_or(edge).apply(q);
    }
    Ok(Latency {
        latency_ms,
        moved_m: distance(q),
        landed_m: q,
        per_edge,
    })
}
