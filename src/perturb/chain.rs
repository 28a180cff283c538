//! The path under perturbation: the hops of one traced lookup from the source frame to the
//! target frame, with the nominal point after each hop and the rotation that carries each
//! hop's output frame into the target frame. Every other part of the module reads this.

use super::error::PerturbError;
use super::mat3::{self, Mat3};
use super::recorded::{self, RecordedHop};
use crate::frame::{FrameId, FrameRef};
use crate::tree::{FrameTree, Hop, HopDirection, LookupTime, Pose};

/// One edge of the path, as the lookup used it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PathEdge {
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) direction: HopDirection,
    pub(crate) is_static: bool,
    /// `parent_from_child` at the query time.
    pub(crate) parent_from_child: Pose,
    /// Its rotation `R` as a matrix.
    pub(crate) rotation: Mat3,
    /// `Rᵀ`, for the hops that walk the edge down.
    pub(crate) rotation_transposed: Mat3,
}

impl PathEdge {
    pub(crate) fn of(hop: &Hop) -> PathEdge {
        PathEdge::new(
            hop.parent,
            hop.child,
            hop.direction,
            hop.is_static,
            hop.parent_from_child,
        )
    }

    pub(crate) fn new(
        parent: FrameId,
        child: FrameId,
        direction: HopDirection,
        is_static: bool,
        parent_from_child: Pose,
    ) -> PathEdge {
        let rotation = mat3::from_quat_xyzw(parent_from_child.rotation_xyzw);
        PathEdge {
            parent,
            child,
            direction,
            is_static,
            parent_from_child,
            rotation,
            rotation_transposed: mat3::transpose(&rotation),
        }
    }

    /// The hop applied to `p`: `parent_from_child` going up, its inverse going down.
    #[inline(always)]
    pub(crate) fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let t = self.parent_from_child.translation_m;
        match self.direction {
            HopDirection::Up => {
                let r = mat3::apply(&self.rotation, p);
                [r[0] + t[0], r[1] + t[1], r[2] + t[2]]
            }
            HopDirection::Down => mat3::apply(
                &self.rotation_transposed,
                [p[0] - t[0], p[1] - t[1], p[2] - t[2]],
            ),
        }
    }

    /// The hop applied to `p` with the edge perturbed to `(R Exp(dtheta), t + dt)`:
    /// exactly, not linearised, so large rotations show where the closed form parts.
    #[cfg(test)]
    pub(crate) fn apply_perturbed(&self, p: [f64; 3], dt: [f64; 3], dtheta: [f64; 3]) -> [f64; 3] {
        self.apply_with(p, dt, &mat3::exp(dtheta))
    }

    /// The perturbed hop (`apply_perturbed`) with `Exp(dtheta)` given as its matrix, so one draw's
    /// rotation serves twice (the whole chain, and the edge alone).
    #[inline(always)]
    pub(crate) fn apply_with(&self, p: [f64; 3], dt: [f64; 3], exp_dtheta: &Mat3) -> [f64; 3] {
        let t = self.parent_from_child.translation_m;
        match self.direction {
            HopDirection::Up => {
                let r = mat3::apply(&self.rotation, mat3::apply(exp_dtheta, p));
                [
                    r[0] + t[0] + dt[0],
                    r[1] + t[1] + dt[1],
                    r[2] + t[2] + dt[2],
                ]
            }
            HopDirection::Down => {
                // (R Exp(dtheta))ᵀ (p - t - dt) = Exp(dtheta)ᵀ Rᵀ (p - t - dt)
                let local = [
                    p[0] - t[0] - dt[0],
                    p[1] - t[1] - dt[1],
                    p[2] - t[2] - dt[2],
                ];
                let back = mat3::apply(&self.rotation_transposed, local);
                mat3::apply(&mat3::transpose(exp_dtheta), back)
            }
        }
    }

    /// The hop's rotation as applied: `R` going up, `Rᵀ` going down.
    pub(crate) fn hop_rotation(&self) -> Mat3 {
        match self.direction {
            HopDirection::Up => self.rotation,
            HopDirection::Down => self.rotation_transposed,
        }
    }
}

/// The path, its query and its nominal values.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PathChain {
    pub(crate) target: FrameId,
    pub(crate) source: FrameId,
    /// The time the chain was evaluated at (the latest common time for `Latest`).
    pub(crate) at_ns: i64,
    pub(crate) point_m: [f64; 3],
    /// Edges in the order they are applied, from the source.
    pub(crate) edges: Vec<PathEdge>,
    /// `points_m[k]` is the point before hop `k`; `points_m[edges.len()]` is where it lands
    /// in the target frame.
    pub(crate) points_m: Vec<[f64; 3]>,
    /// `target_rotation[k]`: the rotation of `target_from_<frame hop k maps into>`.
    pub(crate) target_rotation: Vec<Mat3>,
    /// The hops as the lookup read them (and the latency's lookup, if any).
    pub(crate) recorded: Vec<RecordedHop>,
}

impl PathChain {
    /// Reads the path `target <- source` at `at` through one traced lookup, so its
    /// edges are exactly the ones a lookup uses (tf2's interpolation and extrapolation
    /// rules included).
    pub(crate) fn read(
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        point_m: [f64; 3],
        at: LookupTime,
    ) -> Result<PathChain, PerturbError> {
        if point_m.iter().any(|x| !x.is_finite()) {
            return Err(PerturbError::NonFinitePoint { point_m });
        }
        let (target, source) = (target.to_frame_id()?, source.to_frame_id()?);
        let trace = tree.lookup_traced(target, source, at)?;
        if trace.hops.is_empty() {
            return Err(PerturbError::NoEdges { frame: source });
        }
        let edges: Vec<PathEdge> = trace.hops.iter().map(PathEdge::of).collect();
        let mut chain = PathChain::from_edges(target, source, trace.stamp.nanos(), point_m, edges);
        chain.recorded = trace.hops.iter().map(recorded::recorded_hop).collect();
        Ok(chain)
    }

    pub(crate) fn from_edges(
        target: FrameId,
        source: FrameId,
        at_ns: i64,
        point_m: [f64; 3],
        edges: Vec<PathEdge>,
    ) -> PathChain {
        let mut points_m = Vec::with_capacity(edges.len() + 1);
        points_m.push(point_m);
        for edge in &edges {
            let last = points_m[points_m.len() - 1];
            points_m.push(edge.apply(last));
        }
        // Walking back from the target: after the last hop the point is in the target
        // frame already; each earlier hop's output goes through every later hop.
        let mut target_rotation = vec![mat3::IDENTITY; edges.len()];
        for k in (0..edges.len().saturating_sub(1)).rev() {
            target_rotation[k] = mat3::mul(&target_rotation[k + 1], &edges[k + 1].hop_rotation());
        }
        PathChain {
            target,
            source,
            at_ns,
            point_m,
            edges,
            points_m,
            target_rotation,
            recorded: Vec::new(),
        }
    }

    /// Where the point lands in the target frame.
    pub(crate) fn landed_m(&self) -> [f64; 3] {
        self.points_m[self.edges.len()]
    }

    /// Where the point lands when hop `k`'s output is `q` instead of its nominal value
    /// (the later hops are rigid: a rotation and a translation).
    #[inline(always)]
    pub(crate) fn landed_from(&self, k: usize, q: [f64; 3]) -> [f64; 3] {
        let nominal = self.points_m[k + 1];
        let d = mat3::apply(
            &self.target_rotation[k],
            [q[0] - nominal[0], q[1] - nominal[1], q[2] - nominal[2]],
        );
        let landed = self.landed_m();
        [landed[0] + d[0], landed[1] + d[1], landed[2] + d[2]]
    }
}
