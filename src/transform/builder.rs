//! [`TransformBuilder`]: building a [`Transform`] without ambiguity, and the
//! [`Direction`] the numbers handed to it map.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::rotation_forms::RotationInput;
use super::{Authority, SINGULAR_DETERMINANT, Transform, TransformError};
use crate::frame::{FrameError, FrameId, FrameRef, LengthUnit, Stamp};

/// Which direction the numbers handed to a builder map.
///
/// frame-audit's canonical direction is `parent_from_child` (`p_parent = T * p_child`).
/// Data that arrives the other way round (OpenCV extrinsics are `camera_from_world`) is
/// declared as such and inverted once, at the border.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Direction {
    /// The numbers map the `from` frame into the `into` frame (the canonical direction).
    #[default]
    ParentFromChild,
    /// The numbers map the `into` frame into the `from` frame; they are inverted on build.
    ChildFromParent,
}

impl Transform {
    /// Starts building `into_from_from`. The rotation defaults to the identity, the
    /// translation to zero metres, the stamp to zero.
    pub fn builder(into: impl FrameRef, from: impl FrameRef) -> TransformBuilder {
        TransformBuilder {
            into: into.to_frame_id(),
            from: from.to_frame_id(),
            rotation: RotationInput::Identity,
            translation: [0.0; 3],
            unit: LengthUnit::Meter,
            stamp: Stamp::ZERO,
            is_static: false,
            authority: None,
            direction: Direction::ParentFromChild,
            bottom_row: None,
        }
    }
}

/// Builds a [`Transform`]; every rotation input names its convention.
#[derive(Debug, Clone)]
#[must_use = "call .build() to get the transform"]
pub struct TransformBuilder {
    into: Result<FrameId, FrameError>,
    from: Result<FrameId, FrameError>,
    rotation: RotationInput,
    translation: [f64; 3],
    unit: LengthUnit,
    stamp: Stamp,
    is_static: bool,
    authority: Option<Authority>,
    direction: Direction,
    bottom_row: Option<[f64; 4]>,
}

impl TransformBuilder {
    /// Rotation from a quaternion in `[x, y, z, w]` order (ROS messages, Eigen's
    /// `coeffs()`, glam, SciPy). Normalised on build; its norm is kept for the
    /// quaternion-norm check.
    pub fn quat_xyzw(mut self, xyzw: [f64; 4]) -> Self {
        self.rotation = RotationInput::QuatXyzw(xyzw);
        self
    }

    /// Rotation from a quaternion in `[w, x, y, z]` order (Eigen's constructor,
    /// MuJoCo, Drake, transforms3d).
    pub fn quat_wxyz(mut self, wxyz: [f64; 4]) -> Self {
        let [w, x, y, z] = wxyz;
        self.rotation = RotationInput::QuatXyzw([x, y, z, w]);
        self
    }

    /// Rotation of `angle_rad` about `axis` (any non-zero length; right-handed).
    pub fn axis_angle(mut self, axis: [f64; 3], angle_rad: f64) -> Self {
        self.rotation = RotationInput::AxisAngle(axis, angle_rad);
        self
    }

    /// Rotation from roll, pitch, yaw in radians, ROS convention: fixed axes X, Y, Z,
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` (glam's `EulerRot::ZYX` with `(yaw, pitch, roll)`).
    pub fn rpy(mut self, roll: f64, pitch: f64, yaw: f64) -> Self {
        self.rotation = RotationInput::Rpy([roll, pitch, yaw]);
        self
    }

    /// Linear part from a 3x3 matrix given row by row (`rows[r][c]`), kept as given: it
    /// may be a reflection or a scale, and the checks will say so.
    pub fn matrix3_row_major(mut self, rows: [[f64; 3]; 3]) -> Self {
        self.rotation = RotationInput::Matrix(Matrix3::from_fn(|r, c| rows[r][c]));
        self
    }

    /// Linear part and translation from a homogeneous 4x4 matrix given row by row
    /// (`rows[r][c]`, translation in the last column, in the unit set by
    /// [`TransformBuilder::unit`]). The bottom row must be `[0, 0, 0, 1]`.
    pub fn matrix4_row_major(mut self, rows: [[f64; 4]; 4]) -> Self {
        self.rotation = RotationInput::Matrix(Matrix3::from_fn(|r, c| rows[r][c]));
        self.translation = [rows[0][3], rows[1][3], rows[2][3]];
        self.bottom_row = Some(rows[3]);
        self
    }

    /// Translation in `unit`.
    pub fn translation(mut self, xyz: [f64; 3], unit: LengthUnit) -> Self {
        self.translation = xyz;
        self.unit = unit;
        self
    }

    /// Translation in metres.
    pub fn translation_m(self, xyz: [f64; 3]) -> Self {
        self.translation(xyz, LengthUnit::Meter)
    }

    pub(super) fn translation_keep_unit(mut self, xyz: [f64; 3]) -> Self {
        self.translation = xyz;
        self
    }

    /// The unit of a translation given through a matrix or an isometry.
    pub fn unit(mut self, unit: LengthUnit) -> Self {
        self.unit = unit;
        self
    }

    /// The timestamp.
    pub fn stamp(mut self, stamp: Stamp) -> Self {
        self.stamp = stamp;
        self
    }

    /// Marks the transform static (it holds at every time).
    pub fn static_edge(mut self) -> Self {
        self.is_static = true;
        self
    }

    /// Who produced the numbers (a sensor, node or file).
    pub fn authority(mut self, authority: impl Into<Authority>) -> Self {
        self.authority = Some(authority.into());
        self
    }

    /// Which way the numbers given map. [`Direction::ChildFromParent`] inverts them on
    /// build, so `builder("world", "camera").direction(ChildFromParent)` fed OpenCV's
    /// `camera_from_world` extrinsics yields `world_from_camera`.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Validates everything and builds the transform.
    ///
    /// # Errors
    ///
    /// - [`TransformError::Frame`]: a frame name was refused (empty, or with surrounding
    ///   whitespace);
    /// - [`TransformError::SameFrame`]: both frames are the same;
    /// - [`TransformError::NonFinite`]: a translation, rotation or bottom-row value is NaN
    ///   or infinite;
    /// - [`TransformError::ZeroRotation`]: a zero-length quaternion or rotation axis;
    /// - [`TransformError::NotAffine`]: a 4x4 matrix whose bottom row is not `[0, 0, 0, 1]`;
    /// - [`TransformError::Singular`]: a linear part with (nearly) zero determinant;
    /// - [`TransformError::Overflow`]: finite numbers whose determinant (or, for
    ///   [`Direction::ChildFromParent`], inverse) leaves f64.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{Transform, TransformError};
    /// let base_from_camera = Transform::builder("base_link", "camera_link")
    ///     .quat_xyzw([0.0, 0.0, 0.0, 1.0])
    ///     .translation_m([0.1, 0.0, 0.3])
    ///     .build()?;
    /// assert_eq!(base_from_camera.apply_point([0.0; 3]), [0.1, 0.0, 0.3]);
    /// let zero = Transform::builder("base_link", "camera_link").quat_xyzw([0.0; 4]).build();
    /// assert!(matches!(zero, Err(TransformError::ZeroRotation { .. })));
    /// # Ok::<(), TransformError>(())
    /// ```
    pub fn build(self) -> Result<Transform, TransformError> {
        let into = self.into?;
        let from = self.from?;
        if into == from {
            return Err(TransformError::SameFrame { frame: into });
        }
        let non_finite =
            |field, values: &[f64]| TransformError::non_finite(into, from, field, values);
        if self.translation.iter().any(|v| !v.is_finite()) {
            return Err(non_finite("translation", &self.translation));
        }
        let (linear, quaternion_norm) = self.rotation.linear_part(into, from)?;
        if let Some(bottom_row) = self.bottom_row {
            if bottom_row.iter().any(|v| !v.is_finite()) {
                return Err(non_finite("bottom row", &bottom_row));
            }
            if bottom_row != [0.0, 0.0, 0.0, 1.0] {
                return Err(TransformError::NotAffine {
                    into,
                    from,
                    bottom_row,
                });
            }
        }
        let determinant = linear.determinant();
        if !determinant.is_finite() {
            // Finite entries whose determinant overflows (or is inf - inf = NaN): nothing
            // could invert or check it.
            return Err(TransformError::Overflow {
                into,
                from,
                operation: "determinant",
                value: determinant,
            });
        }
        if determinant.abs() < SINGULAR_DETERMINANT {
            return Err(TransformError::Singular {
                into,
                from,
                determinant,
            });
        }
        let as_given = Transform {
            into,
            from,
            linear,
            translation: Vector3::from(self.translation),
            unit: self.unit,
            stamp: self.stamp,
            is_static: self.is_static,
            authority: self.authority,
            quaternion_norm,
        };
        match self.direction {
            Direction::ParentFromChild => Ok(as_given),
            Direction::ChildFromParent => {
                // The numbers are into_from_from's inverse: build them with the frames
                // swapped, then invert, so the frames end up as the caller named them.
                let numbers = Transform {
                    into: from,
                    from: into,
                    ..as_given
                };
                // Part of building, not a composition the caller made: not reported.
                numbers.affine_inverse()
            }
        }
    }
}
