//! The tree file format, version 1, as typed values: every edge keeps its rotation in the
//! form it was given (quaternion order, roll-pitch-yaw in radians or degrees, axis-angle,
//! matrix) and its `composed_from` provenance, so later stages (checks, diagnosis) can
//! reason about how the numbers were written, not only what they are.

use serde::{Deserialize, Serialize};

use super::raw::{RawEdge, RawPose, RawTreeFile};
use crate::frame::{LengthUnit, Stamp};
use crate::transform::{Transform, TransformError};

/// The only schema version this library reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// A whole tree file: declared frame conventions and edges.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "RawTreeFile", into = "RawTreeFile")]
pub struct TreeFile {
    /// Frames whose axis convention is declared (`frames:`), in file order.
    pub frames: Vec<FrameEntry>,
    /// The edges, in file order.
    pub edges: Vec<EdgeEntry>,
}

/// A frame's declared axis convention.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameEntry {
    /// The frame's name.
    pub name: String,
    /// Its axes.
    pub convention: Convention,
}

/// An axis convention (ROS REP 103 and aerospace).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// Body frame: x forward, y left, z up (REP 103).
    Flu,
    /// Camera optical frame: x right, y down, z forward.
    Optical,
    /// Aerospace body frame: x forward, y right, z down.
    Frd,
    /// World frame: x east, y north, z up.
    Enu,
    /// World frame: x north, y east, z down.
    Ned,
}

impl Convention {
    /// The name used in files: `flu`, `optical`, `frd`, `enu`, `ned`.
    pub fn name(self) -> &'static str {
        match self {
            Convention::Flu => "flu",
            Convention::Optical => "optical",
            Convention::Frd => "frd",
            Convention::Enu => "enu",
            Convention::Ned => "ned",
        }
    }
}

/// One edge `parent_from_child`: a static value or stamped samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawEdge", into = "RawEdge")]
pub struct EdgeEntry {
    /// The parent frame (the frame the edge maps into).
    pub parent: String,
    /// The child frame (the frame the edge maps from).
    pub child: String,
    /// Whether the edge holds at every time (`static:`, default false).
    pub is_static: bool,
    /// The unit of every translation of the edge (default metres).
    pub unit: LengthUnit,
    /// Who produced the numbers (a file, a node, a sensor).
    pub authority: Option<String>,
    /// The values: exactly one for a static edge, one or more stamped samples for a
    /// dynamic edge (a dynamic edge written without `samples:` has one, at its `stamp`).
    pub samples: Vec<SampleEntry>,
    /// Provenance: the edge was computed as `composed_from[0] * composed_from[1]`.
    pub composed_from: Option<[PoseEntry; 2]>,
    /// How well the edge is known (`uncertainty:`), for `perturb`'s Monte Carlo run.
    pub uncertainty: Option<Uncertainty>,
}

/// An edge's standard deviations (`uncertainty: {translation_mm, rotation_deg}`), per axis
/// of its translation (millimetres, whatever the edge's `unit`) and of its rotation vector
/// (degrees). Either may be left out (0); both are finite and not negative.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Of each component of the translation (mm).
    #[serde(default)]
    pub translation_mm: f64,
    /// Of each component of the rotation vector (degrees).
    #[serde(default)]
    pub rotation_deg: f64,
}

impl EdgeEntry {
    /// The sample `index` as a typed transform `parent_from_child`, the rotation kept as
    /// given (a reflection stays a reflection, so the checks can see it).
    ///
    /// # Errors
    ///
    /// The transform builder's error ([`crate::TransformBuilder::build`]):
    /// [`TransformError::Frame`] for a refused frame name, [`TransformError::SameFrame`],
    /// [`TransformError::NonFinite`], [`TransformError::ZeroRotation`] for a zero
    /// quaternion or axis, [`TransformError::Singular`], [`TransformError::NotAffine`] for
    /// a 4x4 matrix whose bottom row is not `[0, 0, 0, 1]`.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::spec::{self, FileFormat};
    /// let text = "schema_version: 1\nedges:\n  - {parent: base_link, child: laser, static: true,\n     rpy: [0, 0, 0], unit: mm, translation: [0, 0, 250]}\n";
    /// let file = spec::read_str("robot.yaml", text, FileFormat::Yaml)?;
    /// let edge = &file.edges[0];
    /// let base_from_laser = edge.transform(&edge.samples[0])?;
    /// assert!((base_from_laser.apply_point([0.0; 3])[2] - 0.25).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn transform(&self, sample: &SampleEntry) -> Result<Transform, TransformError> {
        sample.pose.transform(
            &self.parent,
            &self.child,
            self.unit,
            sample.stamp,
            self.is_static,
            self.authority.as_deref(),
        )
    }

    /// The oldest and newest stamps of the samples.
    pub fn stamp_range(&self) -> Option<(Stamp, Stamp)> {
        let oldest = self.samples.iter().map(|s| s.stamp).min()?;
        let newest = self.samples.iter().map(|s| s.stamp).max()?;
        Some((oldest, newest))
    }
}

/// One stamped value of an edge.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleEntry {
    /// When it holds (`stamp_ns:` in nanoseconds or `stamp:` in seconds; zero if neither).
    pub stamp: Stamp,
    /// How the stamp was written, kept so a file can be written back as it was.
    pub stamp_given_in: StampForm,
    /// The value.
    pub pose: PoseEntry,
}

/// How a stamp was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StampForm {
    /// `stamp_ns:`, integer nanoseconds.
    #[default]
    Nanoseconds,
    /// `stamp:`, seconds as a decimal number.
    Seconds,
    /// Neither was written (zero).
    Absent,
}

/// A rotation and a translation, the rotation in the form it was given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawPose", into = "RawPose")]
pub struct PoseEntry {
    /// The rotation as written.
    pub rotation: Rotation,
    /// The translation, in the edge's unit. For a 4x4 matrix, its last column.
    pub translation: [f64; 3],
}

/// A rotation in one of the file's forms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rotation {
    /// `quat_xyzw: [x, y, z, w]` (ROS messages, Eigen's `coeffs()`, SciPy).
    QuatXyzw([f64; 4]),
    /// `quat_wxyz: [w, x, y, z]` (Eigen's constructor, MuJoCo, Drake).
    QuatWxyz([f64; 4]),
    /// `rpy: [roll, pitch, yaw]` in radians, ROS fixed axes X, Y, Z.
    Rpy([f64; 3]),
    /// `rpy_deg: [roll, pitch, yaw]` in degrees.
    RpyDeg([f64; 3]),
    /// `axis_angle: {axis: [x, y, z], angle: radians}`.
    AxisAngle {
        /// The axis (any non-zero length).
        axis: [f64; 3],
        /// The angle in radians, right-handed.
        angle: f64,
    },
    /// `matrix:` 3x3, row-major, kept as given (it may be a reflection).
    Matrix3([[f64; 3]; 3]),
    /// `matrix:` 4x4, row-major, translation in the last column.
    Matrix4([[f64; 4]; 4]),
}

impl Rotation {
    /// The field name the form is written under.
    pub fn field(&self) -> &'static str {
        match self {
            Rotation::QuatXyzw(_) => "quat_xyzw",
            Rotation::QuatWxyz(_) => "quat_wxyz",
            Rotation::Rpy(_) => "rpy",
            Rotation::RpyDeg(_) => "rpy_deg",
            Rotation::AxisAngle { .. } => "axis_angle",
            Rotation::Matrix3(_) | Rotation::Matrix4(_) => "matrix",
        }
    }
}

impl PoseEntry {
    /// A pose from a unit quaternion `[x, y, z, w]` and a translation.
    pub fn quat_xyzw(rotation_xyzw: [f64; 4], translation: [f64; 3]) -> PoseEntry {
        PoseEntry {
            rotation: Rotation::QuatXyzw(rotation_xyzw),
            translation,
        }
    }

    /// The pose as a typed transform `into_from_from`.
    ///
    /// # Errors
    ///
    /// As [`EdgeEntry::transform`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::spec::PoseEntry;
    /// use frame_audit::{LengthUnit, Stamp, TransformError};
    /// let pose = PoseEntry::quat_xyzw([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    /// let t = pose.transform("odom", "base_link", LengthUnit::Meter, Stamp::ZERO, false, None)?;
    /// assert_eq!(t.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
    /// let zero = PoseEntry::quat_xyzw([0.0; 4], [0.0; 3]);
    /// let refused = zero.transform("odom", "base_link", LengthUnit::Meter, Stamp::ZERO, false, None);
    /// assert!(matches!(refused, Err(TransformError::ZeroRotation { .. })));
    /// # Ok::<(), TransformError>(())
    /// ```
    pub fn transform(
        &self,
        into: &str,
        from: &str,
        unit: LengthUnit,
        stamp: Stamp,
        is_static: bool,
        authority: Option<&str>,
    ) -> Result<Transform, TransformError> {
        let builder = Transform::builder(into, from);
        let builder = match self.rotation {
            Rotation::QuatXyzw(q) => builder.quat_xyzw(q),
            Rotation::QuatWxyz(q) => builder.quat_wxyz(q),
            Rotation::Rpy([r, p, y]) => builder.rpy(r, p, y),
            Rotation::RpyDeg([r, p, y]) => {
                builder.rpy(r.to_radians(), p.to_radians(), y.to_radians())
            }
            Rotation::AxisAngle { axis, angle } => builder.axis_angle(axis, angle),
            Rotation::Matrix3(rows) => builder.matrix3_row_major(rows),
            Rotation::Matrix4(rows) => builder.matrix4_row_major(rows),
        };
        let mut builder = builder.unit(unit).stamp(stamp);
        if !matches!(self.rotation, Rotation::Matrix4(_)) {
            builder = builder.translation(self.translation, unit);
        }
        if is_static {
            builder = builder.static_edge();
        }
        if let Some(authority) = authority {
            builder = builder.authority(authority);
        }
        builder.build()
    }
}
