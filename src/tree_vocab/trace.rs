//! A traced lookup's answer: [`LookupTrace`], its [`Hop`]s, each hop's direction and
//! samples.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::LookupTime;
use super::Pose;
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::{Authority, EdgeLabel, Transform};

/// Which way a hop crosses its edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HopDirection {
    /// From the child up to the parent: applies `parent_from_child`.
    Up,
    /// From the parent down to the child: applies `child_from_parent`.
    Down,
}

/// Which samples a hop's value came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum HopSamples {
    /// A static edge's one value.
    Static {
        /// The stamp it was inserted with.
        stamp: Stamp,
    },
    /// A sample at exactly the lookup time.
    Exact {
        /// Its stamp.
        stamp: Stamp,
    },
    /// Interpolated between two samples.
    Between {
        /// The earlier sample's stamp.
        earlier: Stamp,
        /// The later sample's stamp.
        later: Stamp,
        /// Position between them, 0 at `earlier`, 1 at `later`.
        factor: f64,
        /// The earlier sample.
        earlier_pose: Pose,
        /// The later sample.
        later_pose: Pose,
    },
}

/// One hop of a traced lookup.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hop {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// Which way the hop crosses the edge.
    pub direction: HopDirection,
    /// The edge's declared unit.
    pub unit: LengthUnit,
    /// The edge's authority.
    pub authority: Option<Authority>,
    /// Whether the edge is static.
    pub is_static: bool,
    /// The samples used.
    pub samples: HopSamples,
    /// The edge's value `parent_from_child` at the lookup time.
    pub parent_from_child: Pose,
    /// The time the hop was evaluated at.
    pub stamp: Stamp,
}

impl Hop {
    /// The frame the hop maps into.
    pub fn into_frame(&self) -> FrameId {
        match self.direction {
            HopDirection::Up => self.parent,
            HopDirection::Down => self.child,
        }
    }

    /// The frame the hop maps from.
    pub fn from_frame(&self) -> FrameId {
        match self.direction {
            HopDirection::Up => self.child,
            HopDirection::Down => self.parent,
        }
    }

    /// The hop as a typed transform in the direction it is applied
    /// (`into_frame_from_from_frame`), labelled with the edge's unit and authority.
    pub fn transform(&self) -> Transform {
        let pose = match self.direction {
            HopDirection::Up => self.parent_from_child,
            HopDirection::Down => self.parent_from_child.inverse(),
        };
        let label = EdgeLabel {
            into: self.into_frame(),
            from: self.from_frame(),
            unit: self.unit,
            stamp: self.stamp,
            is_static: self.is_static,
            authority: self.authority.clone(),
        };
        Transform::from_rigid_parts(label, pose.rotation_xyzw, pose.translation_m)
    }
}

/// A lookup's answer with the chain that produced it.
#[derive(Debug, Clone, PartialEq)]
pub struct LookupTrace {
    /// `target_from_source`, as [`crate::tree::FrameTree::lookup`] returns it.
    pub transform: Transform,
    /// The time the chain was evaluated at (the latest common time for
    /// [`LookupTime::Latest`]).
    pub stamp: Stamp,
    /// The hops from the source frame to the target frame, in the order they are applied.
    pub hops: Vec<Hop>,
}

impl LookupTrace {
    /// The hops as typed transforms in composition order (`chain[0]` is the hop into the
    /// target frame), ready for [`crate::check::audit_chain`].
    pub fn chain(&self) -> Vec<Transform> {
        self.hops.iter().rev().map(Hop::transform).collect()
    }
}
