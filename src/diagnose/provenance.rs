//! What the tree does not store about an edge: the form its rotation was given in and the
//! product it was composed from. The tree-file reader fills this; a caller building a
//! tree in code can fill it by hand.

use std::collections::HashMap;

use serde::Serialize;

use crate::frame::{FrameError, FrameId, FrameRef};
use crate::tree::Pose;

/// The unit roll-pitch-yaw numbers were declared in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// Radians.
    Rad,
    /// Degrees.
    Deg,
}

/// The component order a quaternion was written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum QuaternionOrder {
    /// `[x, y, z, w]` (ROS, Eigen's coeffs, glam).
    Xyzw,
    /// `[w, x, y, z]` (Eigen's constructor, nalgebra's `Quaternion::new`, MuJoCo).
    Wxyz,
}

/// How an edge's rotation was given.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RotationForm {
    /// Roll-pitch-yaw numbers exactly as written, in the unit they were declared in.
    Rpy {
        /// Roll, pitch, yaw as written.
        values: [f64; 3],
        /// The unit they were declared in.
        unit: AngleUnit,
    },
    /// A quaternion, in the order it was declared in.
    Quaternion {
        /// The declared order.
        order: QuaternionOrder,
    },
    /// A rotation matrix.
    Matrix,
}

/// The two transforms an edge was composed from: its value should be
/// `first * second` (`parent_from_x * x_from_child`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Composition {
    /// The left factor, `parent_from_x`.
    pub first: Pose,
    /// The right factor, `x_from_child`.
    pub second: Pose,
}

/// Where one edge's numbers came from, as far as the diagnosis needs to know.
///
/// Without provenance every hypothesis that needs none is still tried;
/// [`super::Mistake::DegreesAsRadians`] needs the roll-pitch-yaw numbers as written and
/// [`super::Mistake::WrongMultiplicationOrder`] needs the factors, so they are tried only
/// on edges whose provenance says so. The quaternion-order hypotheses are skipped on edges
/// whose rotation was given as roll-pitch-yaw or a matrix.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct EdgeProvenance {
    /// How the rotation was given, if known.
    pub rotation: Option<RotationForm>,
    /// The product the edge was composed from, if it was composed.
    pub composed_from: Option<Composition>,
}

/// Provenance for the edges of a tree, keyed by `(parent, child)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Provenance {
    edges: HashMap<(FrameId, FrameId), EdgeProvenance>,
}

impl Provenance {
    /// No provenance for any edge.
    pub fn new() -> Provenance {
        Provenance::default()
    }

    /// Records the provenance of the edge `parent -> child` (replacing any earlier one).
    ///
    /// # Errors
    ///
    /// [`FrameError::EmptyName`] or [`FrameError::Whitespace`] when a frame name is
    /// refused; nothing is recorded then.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::diagnose::{AngleUnit, EdgeProvenance, Provenance, RotationForm};
    /// use frame_audit::FrameId;
    /// let mut provenance = Provenance::new();
    /// let written = EdgeProvenance {
    ///     rotation: Some(RotationForm::Rpy { values: [0.0, 90.0, 0.0], unit: AngleUnit::Deg }),
    ///     composed_from: None,
    /// };
    /// provenance.insert("base_link", "camera_link", written.clone())?;
    /// let edge = provenance.get(FrameId::new("base_link")?, FrameId::new("camera_link")?);
    /// assert_eq!(edge, Some(&written));
    /// assert!(provenance.insert("base_link", " ", written).is_err());
    /// assert_eq!(provenance.len(), 1);
    /// # Ok::<(), frame_audit::FrameError>(())
    /// ```
    pub fn insert(
        &mut self,
        parent: impl FrameRef,
        child: impl FrameRef,
        provenance: EdgeProvenance,
    ) -> Result<(), FrameError> {
        self.edges
            .insert((parent.to_frame_id()?, child.to_frame_id()?), provenance);
        Ok(())
    }

    /// The provenance of the edge `parent -> child`, if recorded.
    pub fn get(&self, parent: FrameId, child: FrameId) -> Option<&EdgeProvenance> {
        self.edges.get(&(parent, child))
    }

    /// How many edges have provenance.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether no edge has provenance.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }
}
