//! How far the point moves when the dynamic edges are read late: each dynamic edge
//! evaluated at `t - L` from its own samples (interpolated, as a lookup would), alone and
//! then all together. Static edges hold at every time and do not move.

use serde::{Deserialize, Serialize};

use super::chain::PathChain;
use super::error::PerturbError;
use super::recorded;
use crate::frame::{FrameId, Stamp};
use crate::tree::{FrameTree, LookupTime, TreeError};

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
    if !(0.0..=3.2e17).contains(&ns) {
        return Err(PerturbError::BadLatency { latency_ms });
    }
    Ok(ns.round() as i64)
}

/// Reads each dynamic edge at `t - L` by a lookup of the same path at that time (the
/// same interpolation and extrapolation rules as any lookup) into `chain.recorded`.
pub(crate) fn read_late(
    tree: &FrameTree,
    chain: &mut PathChain,
    latency_ms: f64,
) -> Result<(), PerturbError> {
    let lag_ns = latency_ns(latency_ms)?;
    let read_at_ns = chain.at_ns.saturating_sub(lag_ns);
    let late_trace = tree
        .lookup_traced(
            chain.target,
            chain.source,
            LookupTime::At(Stamp::from_nanos(read_at_ns)),
        )
        .map_err(|e| match e {
            TreeError::Extrapolation {
                parent,
                child,
                oldest,
                newest,
                ..
            } => PerturbError::LatencyExtrapolation {
                parent,
                child,
                latency_ms,
                read_at_ns,
                oldest_ns: oldest.nanos(),
                newest_ns: newest.nanos(),
            },
            other => PerturbError::Tree(other),
        })?;
    // The same path, hop for hop, or the tree changed in between.
    let same_path = late_trace.hops.len() == chain.edges.len()
        && late_trace
            .hops
            .iter()
            .zip(&chain.edges)
            .all(|(hop, edge)| hop.parent == edge.parent && hop.child == edge.child);
    if !same_path {
        let first = &chain.edges[0];
        return Err(PerturbError::TreeChanged {
            parent: first.parent,
            child: first.child,
        });
    }
    for (recorded, hop) in chain.recorded.iter_mut().zip(&late_trace.hops) {
        if !hop.is_static {
            recorded.late = Some(recorded::late_value(hop));
        }
    }
    Ok(())
}

/// The point with the late edges of `chain.recorded`, each alone and all together.
pub(crate) fn compute(chain: &PathChain, latency_ms: f64) -> Result<Latency, PerturbError> {
    let read_at_ns = chain.at_ns.saturating_sub(latency_ns(latency_ms)?);
    let late = recorded::edges_late(&chain.recorded);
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
