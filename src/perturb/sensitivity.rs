//! The closed-form sensitivity of the landed point to each edge on the path.
//!
//! An edge `parent_from_child = (R, t)` perturbed to `(R Exp(dtheta), t + dt)` (`dt` in the
//! parent's coordinates, `dtheta` a rotation vector in the child's) moves the landed point,
//! to first order, by `J_t dt + J_theta dtheta`, with `A` the rotation from the frame the
//! hop maps into to the target frame:
//!
//! - walked up (child to parent, `q_parent = R q_child + t`): `J_t = A`,
//!   `J_theta = -A R [q_child]x`;
//! - walked down (parent to child, `q_child = Rᵀ (q_parent - t)`): `J_t = -A Rᵀ`,
//!   `J_theta = A [q_child]x`.
//!
//! A rigid chain carries a translation through rotations only, so every translation gain
//! is 1 m/m; the rotation gain is the lever, the distance from the child's origin to the
//! point. The edges are ranked by the rotation gain, the only one that can differ.

use serde::{Deserialize, Serialize};

use super::chain::PathChain;
use super::mat3::{self, Mat3};
use crate::frame::FrameId;
use crate::tree::HopDirection;

/// One edge's derivatives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeSensitivity {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// Which way the path crosses the edge.
    pub direction: HopDirection,
    /// Whether the edge is static.
    pub is_static: bool,
    /// d landed point (target frame, m) / d `dt` (parent's coordinates, m), row-major.
    pub d_point_d_translation: [[f64; 3]; 3],
    /// d landed point (target frame, m) / d `dtheta` (child's coordinates, rad), row-major.
    pub d_point_d_rotation: [[f64; 3]; 3],
    /// The spectral norm of `d_point_d_translation` (m per m).
    pub translation_gain: f64,
    /// The spectral norm of `d_point_d_rotation` (m per rad).
    pub rotation_gain_m_per_rad: f64,
}

/// The point's sensitivity to every edge on the path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// The frame the point lands in.
    pub target: FrameId,
    /// The frame the point is given in.
    pub source: FrameId,
    /// The time the chain was evaluated at (ns).
    pub at_ns: i64,
    /// The point, in the source frame (m).
    pub point_m: [f64; 3],
    /// Where it lands in the target frame (m).
    pub landed_m: [f64; 3],
    /// The edges in path order from the source.
    pub edges: Vec<EdgeSensitivity>,
    /// Indices into `edges`, the largest rotation gain first (ties in path order).
    pub ranked: Vec<usize>,
}

impl Sensitivity {
    /// The edge that dominates: the largest rotation gain (the first in path order on a
    /// tie).
    pub fn dominant(&self) -> Option<&EdgeSensitivity> {
        self.ranked.first().and_then(|&i| self.edges.get(i))
    }

    pub(crate) fn of(chain: &PathChain) -> Sensitivity {
        let edges: Vec<EdgeSensitivity> = chain
            .edges
            .iter()
            .enumerate()
            .map(|(k, edge)| {
                let (d_translation, d_rotation) = jacobians(chain, k);
                EdgeSensitivity {
                    parent: edge.parent,
                    child: edge.child,
                    direction: edge.direction,
                    is_static: edge.is_static,
                    d_point_d_translation: d_translation,
                    d_point_d_rotation: d_rotation,
                    translation_gain: mat3::spectral_norm(&d_translation),
                    rotation_gain_m_per_rad: mat3::spectral_norm(&d_rotation),
                }
            })
            .collect();
        let mut ranked: Vec<usize> = (0..edges.len()).collect();
        // A stable sort keeps path order on a tie.
        ranked.sort_by(|&a, &b| {
            edges[b]
                .rotation_gain_m_per_rad
                .total_cmp(&edges[a].rotation_gain_m_per_rad)
        });
        Sensitivity {
            target: chain.target,
            source: chain.source,
            at_ns: chain.at_ns,
            point_m: chain.point_m,
            landed_m: chain.landed_m(),
            edges,
            ranked,
        }
    }
}

/// `(d landed / d dt, d landed / d dtheta)` of hop `k`, in closed form.
pub(crate) fn jacobians(chain: &PathChain, k: usize) -> (Mat3, Mat3) {
    let edge = &chain.edges[k];
    let to_target = &chain.target_rotation[k];
    match edge.direction {
        HopDirection::Up => {
            let q_child = chain.points_m[k];
            let d_rotation = mat3::scale(
                &mat3::mul(&mat3::mul(to_target, &edge.rotation), &mat3::skew(q_child)),
                -1.0,
            );
            (*to_target, d_rotation)
        }
        HopDirection::Down => {
            let q_child = chain.points_m[k + 1];
            let d_translation = mat3::scale(
                &mat3::mul(to_target, &mat3::transpose(&edge.rotation)),
                -1.0,
            );
            (d_translation, mat3::mul(to_target, &mat3::skew(q_child)))
        }
    }
}
