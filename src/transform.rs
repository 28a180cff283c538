//! The stamped, typed transform `a_from_b`: construction without ambiguity, composition
//! that checks frames at run time, inverse, application, and conversions to nalgebra and
//! glam.
//!
//! A [`Transform`] keeps the raw 3x3 linear part and the translation exactly as given (in
//! the unit it was given in), so a reflection or a scale stays detectable by the checks in
//! [`crate::check`]. A unit quaternion or an isometry could never have determinant -1.

use std::fmt;
use std::sync::Arc;

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::frame::{FrameError, FrameId, FrameRef, LengthUnit, Stamp};

/// Below this absolute determinant a linear part is treated as singular: it cannot be
/// inverted, so no check could say anything useful about it.
const SINGULAR_DETERMINANT: f64 = 1e-12;

/// A linear part must be this close to a rotation for the rigid conversions
/// (quaternion, isometry, RPY) to be meaningful.
const RIGID_TOLERANCE: f64 = 1e-6;

/// Why a transform could not be built, composed or converted.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TransformError {
    /// A frame name was refused.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// A transform from raw data maps a frame into itself.
    #[error(
        "transform maps frame \"{frame}\" into itself; a transform relates two different frames"
    )]
    SameFrame {
        /// The frame named twice.
        frame: FrameId,
    },
    /// A number was NaN or infinite.
    #[error("{field} of {into}_from_{from} is not finite: {values:?}")]
    NonFinite {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// Which input held the value (`"rotation"`, `"translation"`, ...).
        field: &'static str,
        /// The values given for that input.
        values: Vec<f64>,
    },
    /// A quaternion (or rotation axis) of zero length defines no rotation.
    #[error("{field} of {into}_from_{from} has length {norm:e}; it defines no rotation")]
    ZeroRotation {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// `"quaternion"` or `"axis"`.
        field: &'static str,
        /// The length that was given.
        norm: f64,
    },
    /// The linear part cannot be inverted.
    #[error("linear part of {into}_from_{from} is singular (det = {determinant:e})")]
    Singular {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// Its determinant.
        determinant: f64,
    },
    /// A 4x4 matrix whose last row is not `[0, 0, 0, 1]` is a projection, not a pose.
    #[error(
        "4x4 matrix for {into}_from_{from} has bottom row {bottom_row:?}, expected [0, 0, 0, 1]"
    )]
    NotAffine {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// The bottom row that was given.
        bottom_row: [f64; 4],
    },
    /// `compose(a_from_b, c_from_d)` with `b != c`.
    #[error(
        "cannot compose {left_into}_from_{left_from} with {right_into}_from_{right_from}: \
         the inner frames \"{left_from}\" and \"{right_into}\" differ"
    )]
    FrameMismatch {
        /// Into-frame of the left operand.
        left_into: FrameId,
        /// From-frame of the left operand (should equal `right_into`).
        left_from: FrameId,
        /// Into-frame of the right operand.
        right_into: FrameId,
        /// From-frame of the right operand.
        right_from: FrameId,
    },
    /// A rigid-only conversion was asked of a linear part that is not a rotation.
    #[error(
        "{into}_from_{from} is not rigid (det = {determinant}, |R^T R - I| = {orthonormality_error:e}); \
         it has no quaternion or isometry"
    )]
    NotRigid {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// Determinant of the linear part.
        determinant: f64,
        /// Frobenius norm of `R^T R - I`.
        orthonormality_error: f64,
    },
    /// Finite inputs whose result does not fit in an f64 (a determinant, an inverse or a
    /// product that overflows to infinity or NaN): refused rather than returned as `Ok`.
    #[error(
        "{operation} of {into}_from_{from} overflows f64 (got {value}); the numbers are too \
         large to be a pose (a unit mix-up or an uninitialised value?)"
    )]
    Overflow {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// What overflowed: `"determinant"`, `"inverse"`, `"composition"`, `"quaternion norm"`...
        operation: &'static str,
        /// The first value that is not finite.
        value: f64,
    },
    /// A chain with no transforms has no frames to compose.
    #[error("an empty chain has no frames")]
    EmptyChain,
}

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

/// The sensor, node or file a transform came from (tf2's "authority").
pub type Authority = Arc<str>;

/// The metadata that identifies a transform in findings and recordings: which frames, in
/// which unit, at which time, from whom.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeLabel {
    /// The frame it maps into (the parent of a tree edge).
    pub into: FrameId,
    /// The frame it maps from (the child of a tree edge).
    pub from: FrameId,
    /// The unit its translation was declared in.
    pub unit: LengthUnit,
    /// Its timestamp.
    pub stamp: Stamp,
    /// Whether it holds at every time.
    pub is_static: bool,
    /// Where it came from, if known.
    pub authority: Option<Authority>,
}

impl EdgeLabel {
    /// The `into_from_from` name of the transform, e.g. `base_link_from_camera_link`.
    pub fn name(&self) -> String {
        format!("{}_from_{}", self.into, self.from)
    }
}

impl fmt::Display for EdgeLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}_from_{} [{}]", self.into, self.from, self.unit)?;
        if self.is_static {
            write!(f, " static")?;
        } else {
            write!(f, " @ {}", self.stamp)?;
        }
        if let Some(authority) = &self.authority {
            write!(f, " by {authority}")?;
        }
        Ok(())
    }
}

/// A stamped transform `a_from_b`: it maps coordinates expressed in frame `b` (the *from*
/// frame) into frame `a` (the *into* frame), `p_a = a_from_b * p_b`, with column vectors.
///
/// ```
/// use frame_audit::{LengthUnit, Transform};
/// let base_from_camera = Transform::builder("base_link", "camera_link")
///     .rpy(0.0, 0.0, std::f64::consts::FRAC_PI_2)
///     .translation([120.0, 0.0, 300.0], LengthUnit::Millimeter)
///     .build()?;
/// let p_base = base_from_camera.apply_point([1.0, 0.0, 0.0]);
/// assert!((p_base[0] - 0.12).abs() < 1e-12 && (p_base[1] - 1.0).abs() < 1e-12);
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Transform {
    into: FrameId,
    from: FrameId,
    linear: Matrix3<f64>,
    translation: Vector3<f64>,
    unit: LengthUnit,
    stamp: Stamp,
    is_static: bool,
    authority: Option<Authority>,
    quaternion_norm: Option<f64>,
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

    /// The identity `frame_from_frame`, the neutral element of composition.
    pub fn identity(frame: FrameId) -> Transform {
        Transform {
            into: frame,
            from: frame,
            linear: Matrix3::identity(),
            translation: Vector3::zeros(),
            unit: LengthUnit::Meter,
            stamp: Stamp::ZERO,
            is_static: true,
            authority: None,
            quaternion_norm: None,
        }
    }

    /// Builds a transform from a unit quaternion `[x, y, z, w]` and a translation in
    /// metres that are already validated (the tree's samples are rigid and finite). The
    /// translation is stored in the label's unit.
    #[inline]
    pub(crate) fn from_rigid_parts(
        label: EdgeLabel,
        rotation_xyzw: [f64; 4],
        translation_m: [f64; 3],
    ) -> Transform {
        let [x, y, z, w] = rotation_xyzw;
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let (xy, xz, yz) = (x * y, x * z, y * z);
        let (wx, wy, wz) = (w * x, w * y, w * z);
        let linear = Matrix3::new(
            1.0 - 2.0 * (yy + zz),
            2.0 * (xy - wz),
            2.0 * (xz + wy),
            2.0 * (xy + wz),
            1.0 - 2.0 * (xx + zz),
            2.0 * (yz - wx),
            2.0 * (xz - wy),
            2.0 * (yz + wx),
            1.0 - 2.0 * (xx + yy),
        );
        let translation = match label.unit {
            LengthUnit::Meter => Vector3::from(translation_m),
            unit => Vector3::from(translation_m.map(|m| unit.from_meters(m))),
        };
        Transform {
            into: label.into,
            from: label.from,
            linear,
            translation,
            unit: label.unit,
            stamp: label.stamp,
            is_static: label.is_static,
            authority: label.authority,
            quaternion_norm: None,
        }
    }

    /// The frame this transform maps into (`a` of `a_from_b`).
    pub fn into_frame(&self) -> FrameId {
        self.into
    }

    /// The frame this transform maps from (`b` of `a_from_b`).
    pub fn from_frame(&self) -> FrameId {
        self.from
    }

    /// The raw 3x3 linear part, exactly as given (it may be a reflection or a scale).
    pub fn linear(&self) -> &Matrix3<f64> {
        &self.linear
    }

    /// The translation as given, in [`Transform::unit`].
    pub fn translation_given(&self) -> [f64; 3] {
        self.translation.into()
    }

    /// The translation in metres (converted with the unit's exact factor).
    pub fn translation_m(&self) -> Vector3<f64> {
        self.translation.map(|v| self.unit.to_meters(v))
    }

    /// The unit the translation was declared in.
    pub fn unit(&self) -> LengthUnit {
        self.unit
    }

    /// The timestamp.
    pub fn stamp(&self) -> Stamp {
        self.stamp
    }

    /// Whether the transform holds at every time (a static tree edge).
    pub fn is_static(&self) -> bool {
        self.is_static
    }

    /// Where the transform came from, if known.
    pub fn authority(&self) -> Option<&Authority> {
        self.authority.as_ref()
    }

    /// The norm of the quaternion it was built from, if it was built from one (before
    /// normalisation; the quaternion-norm check reports how far it is from 1).
    pub fn quaternion_norm(&self) -> Option<f64> {
        self.quaternion_norm
    }

    /// The metadata that names this transform in findings and recordings.
    pub fn label(&self) -> EdgeLabel {
        EdgeLabel {
            into: self.into,
            from: self.from,
            unit: self.unit,
            stamp: self.stamp,
            is_static: self.is_static,
            authority: self.authority.clone(),
        }
    }

    /// The same transform with another stamp.
    pub fn with_stamp(mut self, stamp: Stamp) -> Transform {
        self.stamp = stamp;
        self
    }

    /// The same transform with another authority.
    pub fn with_authority(mut self, authority: impl Into<Authority>) -> Transform {
        self.authority = Some(authority.into());
        self
    }

    /// The same transform marked static (holds at every time) or not.
    pub fn with_static(mut self, is_static: bool) -> Transform {
        self.is_static = is_static;
        self
    }

    /// `a_from_c = a_from_b * b_from_c`. Fails, naming all four frames, when the inner
    /// frames differ. The result's translation is in metres; its stamp is the later of the
    /// two, and it is static only if both are.
    ///
    /// ```
    /// use frame_audit::Transform;
    /// let a_from_b = Transform::builder("a", "b").translation_m([1.0, 0.0, 0.0]).build()?;
    /// let b_from_c = Transform::builder("b", "c").translation_m([0.0, 2.0, 0.0]).build()?;
    /// let a_from_c = a_from_b.compose(&b_from_c)?;
    /// assert_eq!(a_from_c.apply_point([0.0; 3]), [1.0, 2.0, 0.0]);
    /// assert!(b_from_c.compose(&a_from_b).is_err()); // c != a
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
    pub fn compose(&self, b_from_c: &Transform) -> Result<Transform, TransformError> {
        let a_from_c = self.compose_unobserved(b_from_c);
        crate::observe::composed(&[self, b_from_c], &a_from_c);
        a_from_c
    }

    fn compose_unobserved(&self, b_from_c: &Transform) -> Result<Transform, TransformError> {
        if self.from != b_from_c.into {
            return Err(TransformError::FrameMismatch {
                left_into: self.into,
                left_from: self.from,
                right_into: b_from_c.into,
                right_from: b_from_c.from,
            });
        }
        let linear = self.linear * b_from_c.linear;
        let translation = self.linear * b_from_c.translation_m() + self.translation_m();
        if let Some(value) = first_non_finite(linear.iter().chain(translation.iter())) {
            return Err(TransformError::Overflow {
                into: self.into,
                from: b_from_c.from,
                operation: "composition",
                value,
            });
        }
        Ok(Transform {
            into: self.into,
            from: b_from_c.from,
            linear,
            translation,
            unit: LengthUnit::Meter,
            stamp: self.stamp.max(b_from_c.stamp),
            is_static: self.is_static && b_from_c.is_static,
            authority: None,
            quaternion_norm: None,
        })
    }

    /// The inverse `b_from_a` of `a_from_b` (the exact affine inverse, so a scaled or
    /// reflected linear part stays scaled or reflected). The translation keeps its unit.
    pub fn inverse(&self) -> Result<Transform, TransformError> {
        let b_from_a = self.inverse_unobserved();
        crate::observe::inverted(self, &b_from_a);
        b_from_a
    }

    fn inverse_unobserved(&self) -> Result<Transform, TransformError> {
        let determinant = self.linear.determinant();
        if !determinant.is_finite() {
            return Err(TransformError::Overflow {
                into: self.into,
                from: self.from,
                operation: "determinant",
                value: determinant,
            });
        }
        let inverse_linear = self
            .linear
            .try_inverse()
            .filter(|_| determinant.abs() >= SINGULAR_DETERMINANT)
            .ok_or(TransformError::Singular {
                into: self.into,
                from: self.from,
                determinant,
            })?;
        let translation = -(inverse_linear * self.translation);
        if let Some(value) = first_non_finite(inverse_linear.iter().chain(translation.iter())) {
            return Err(TransformError::Overflow {
                into: self.into,
                from: self.from,
                operation: "inverse",
                value,
            });
        }
        Ok(Transform {
            into: self.from,
            from: self.into,
            linear: inverse_linear,
            translation,
            unit: self.unit,
            stamp: self.stamp,
            is_static: self.is_static,
            authority: self.authority.clone(),
            quaternion_norm: self.quaternion_norm,
        })
    }

    /// The rigid inverse (`R^T`, `-R^T t`): the inverse *if* the linear part is a rotation.
    /// [`crate::check::inverse_round_trip`] multiplies a transform by this to expose a
    /// linear part that is not a rotation.
    pub fn rigid_inverse(&self) -> Transform {
        let transposed = self.linear.transpose();
        Transform {
            into: self.from,
            from: self.into,
            linear: transposed,
            translation: -(transposed * self.translation),
            unit: self.unit,
            stamp: self.stamp,
            is_static: self.is_static,
            authority: self.authority.clone(),
            quaternion_norm: self.quaternion_norm,
        }
    }

    /// Maps a point given in metres in the from-frame into the into-frame (uses the
    /// translation).
    pub fn apply_point(&self, p_from_m: [f64; 3]) -> [f64; 3] {
        (self.linear * Vector3::from(p_from_m) + self.translation_m()).into()
    }

    /// Maps a direction vector from the from-frame into the into-frame (ignores the
    /// translation: a direction has no position).
    pub fn apply_vector(&self, v_from: [f64; 3]) -> [f64; 3] {
        (self.linear * Vector3::from(v_from)).into()
    }

    /// `true` if the linear part is a proper rotation within 1e-6 (det +1, orthonormal).
    pub fn is_rigid(&self) -> bool {
        self.rigidity_error().is_none()
    }

    fn rigidity_error(&self) -> Option<TransformError> {
        let determinant = self.linear.determinant();
        let orthonormality_error =
            (self.linear.transpose() * self.linear - Matrix3::identity()).norm();
        let rigid =
            (determinant - 1.0).abs() <= RIGID_TOLERANCE && orthonormality_error <= RIGID_TOLERANCE;
        (!rigid).then_some(TransformError::NotRigid {
            into: self.into,
            from: self.from,
            determinant,
            orthonormality_error,
        })
    }

    /// The rotation as a unit quaternion; fails if the linear part is not a rotation.
    pub fn rotation(&self) -> Result<UnitQuaternion<f64>, TransformError> {
        if let Some(error) = self.rigidity_error() {
            return Err(error);
        }
        let rotation = Rotation3::from_matrix_unchecked(self.linear);
        Ok(UnitQuaternion::from_rotation_matrix(&rotation))
    }

    /// The rotation as `[x, y, z, w]` (the ROS message order).
    pub fn quat_xyzw(&self) -> Result<[f64; 4], TransformError> {
        let q = self.rotation()?;
        Ok([q.i, q.j, q.k, q.w])
    }

    /// The rotation as `[w, x, y, z]` (Eigen's constructor order).
    pub fn quat_wxyz(&self) -> Result<[f64; 4], TransformError> {
        let q = self.rotation()?;
        Ok([q.w, q.i, q.j, q.k])
    }

    /// Roll, pitch, yaw in radians in the ROS convention (fixed axes X, Y, Z:
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`).
    pub fn rpy(&self) -> Result<[f64; 3], TransformError> {
        if let Some(error) = self.rigidity_error() {
            return Err(error);
        }
        Ok(rpy_of_matrix(&self.linear))
    }

    /// The 4x4 homogeneous matrix (translation in metres), raw linear part included.
    pub fn to_matrix4(&self) -> Matrix4<f64> {
        let mut m = self.linear.to_homogeneous();
        m.fixed_view_mut::<3, 1>(0, 3)
            .copy_from(&self.translation_m());
        m
    }

    /// The 4x4 matrix as row-major rows (translation in metres).
    pub fn to_rows4(&self) -> [[f64; 4]; 4] {
        let m = self.to_matrix4();
        std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
    }

    /// The transform as a nalgebra isometry (translation in metres); fails if not rigid.
    pub fn to_isometry(&self) -> Result<Isometry3<f64>, TransformError> {
        Ok(Isometry3::from_parts(
            Translation3::from(self.translation_m()),
            self.rotation()?,
        ))
    }

    /// The transform as a glam affine (translation in metres), raw linear part included.
    pub fn to_daffine3(&self) -> glam::DAffine3 {
        let l = &self.linear;
        let t = self.translation_m();
        glam::DAffine3::from_mat3_translation(
            glam::DMat3::from_cols(
                glam::DVec3::new(l[(0, 0)], l[(1, 0)], l[(2, 0)]),
                glam::DVec3::new(l[(0, 1)], l[(1, 1)], l[(2, 1)]),
                glam::DVec3::new(l[(0, 2)], l[(1, 2)], l[(2, 2)]),
            ),
            glam::DVec3::new(t.x, t.y, t.z),
        )
    }

    /// The transform as a glam 4x4 matrix (translation in metres).
    pub fn to_dmat4(&self) -> glam::DMat4 {
        glam::DMat4::from(self.to_daffine3())
    }

    /// The rotation as a glam quaternion; fails if not rigid.
    pub fn to_dquat(&self) -> Result<glam::DQuat, TransformError> {
        let [x, y, z, w] = self.quat_xyzw()?;
        Ok(glam::DQuat::from_xyzw(x, y, z, w))
    }
}

impl fmt::Display for Transform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = self.translation;
        write!(
            f,
            "{} t=[{}, {}, {}] {}",
            self.label(),
            t.x,
            t.y,
            t.z,
            self.unit
        )
    }
}

/// The Euclidean norm without overflow or underflow on the way: the components are scaled
/// by the largest magnitude first (a quaternion of 1e200 has norm 1e200, not infinity).
fn scaled_norm(values: &[f64]) -> f64 {
    let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return largest;
    }
    largest
        * values
            .iter()
            .map(|v| (v / largest) * (v / largest))
            .sum::<f64>()
            .sqrt()
}

/// The first value that is not finite, if any.
fn first_non_finite<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<f64> {
    values.into_iter().copied().find(|v| !v.is_finite())
}

/// Roll, pitch, yaw of a rotation matrix, ROS convention. At pitch = +-90 degrees the roll
/// and yaw are not separable; the roll is then reported as zero.
pub(crate) fn rpy_of_matrix(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    if r[(2, 0)].abs() < 1.0 - 1e-12 {
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        let yaw = r[(1, 0)].atan2(r[(0, 0)]);
        [roll, pitch, yaw]
    } else {
        // Gimbal lock: only yaw - roll (or yaw + roll) is defined.
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        [0.0, pitch, yaw]
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub(crate) fn matrix_of_rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

#[derive(Debug, Clone, Copy)]
enum RotationInput {
    Identity,
    QuatXyzw([f64; 4]),
    AxisAngle([f64; 3], f64),
    Rpy([f64; 3]),
    Matrix(Matrix3<f64>),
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

    /// Linear part and translation from a nalgebra 4x4 matrix (translation in the unit set
    /// by [`TransformBuilder::unit`]).
    pub fn matrix4(self, m: &Matrix4<f64>) -> Self {
        self.matrix4_row_major(std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])))
    }

    /// Rotation and translation from a nalgebra isometry (translation in the unit set by
    /// [`TransformBuilder::unit`]).
    pub fn isometry(self, iso: &Isometry3<f64>) -> Self {
        let t = iso.translation.vector;
        self.unit_quaternion(&iso.rotation)
            .translation_keep_unit([t.x, t.y, t.z])
    }

    /// Rotation from a nalgebra unit quaternion.
    pub fn unit_quaternion(self, q: &UnitQuaternion<f64>) -> Self {
        self.quat_xyzw([q.i, q.j, q.k, q.w])
    }

    /// Linear part and translation from a glam affine (translation in the unit set by
    /// [`TransformBuilder::unit`]).
    pub fn daffine3(self, a: &glam::DAffine3) -> Self {
        let m = a.matrix3;
        let t = a.translation;
        self.matrix3_row_major([
            [m.x_axis.x, m.y_axis.x, m.z_axis.x],
            [m.x_axis.y, m.y_axis.y, m.z_axis.y],
            [m.x_axis.z, m.y_axis.z, m.z_axis.z],
        ])
        .translation_keep_unit([t.x, t.y, t.z])
    }

    /// Linear part and translation from a glam 4x4 matrix (columns, as glam stores it).
    pub fn dmat4(self, m: &glam::DMat4) -> Self {
        let cols = m.to_cols_array_2d();
        self.matrix4_row_major(std::array::from_fn(|r| std::array::from_fn(|c| cols[c][r])))
    }

    /// Rotation from a glam quaternion (read field by field; never passed to glam's
    /// asserting functions, so a zero quaternion is a typed error here, not a panic).
    pub fn dquat(self, q: glam::DQuat) -> Self {
        self.quat_xyzw([q.x, q.y, q.z, q.w])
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

    fn translation_keep_unit(mut self, xyz: [f64; 3]) -> Self {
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
    pub fn build(self) -> Result<Transform, TransformError> {
        let into = self.into?;
        let from = self.from?;
        if into == from {
            return Err(TransformError::SameFrame { frame: into });
        }
        let non_finite = |field: &'static str, values: &[f64]| TransformError::NonFinite {
            into,
            from,
            field,
            values: values.to_vec(),
        };
        if self.translation.iter().any(|v| !v.is_finite()) {
            return Err(non_finite("translation", &self.translation));
        }
        let mut quaternion_norm = None;
        let linear = match self.rotation {
            RotationInput::Identity => Matrix3::identity(),
            RotationInput::QuatXyzw(q) => {
                if q.iter().any(|v| !v.is_finite()) {
                    return Err(non_finite("quaternion", &q));
                }
                let [x, y, z, w] = q;
                let norm = scaled_norm(&q);
                if !norm.is_finite() {
                    return Err(TransformError::Overflow {
                        into,
                        from,
                        operation: "quaternion norm",
                        value: norm,
                    });
                }
                if norm <= 1e-12 {
                    return Err(TransformError::ZeroRotation {
                        into,
                        from,
                        field: "quaternion",
                        norm,
                    });
                }
                quaternion_norm = Some(norm);
                let unit = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                    w / norm,
                    x / norm,
                    y / norm,
                    z / norm,
                ));
                *unit.to_rotation_matrix().matrix()
            }
            RotationInput::AxisAngle(axis, angle_rad) => {
                if axis.iter().chain([&angle_rad]).any(|v| !v.is_finite()) {
                    return Err(non_finite(
                        "axis-angle",
                        &[axis[0], axis[1], axis[2], angle_rad],
                    ));
                }
                let norm = scaled_norm(&axis);
                let axis = Vector3::from(axis);
                if !norm.is_finite() {
                    return Err(TransformError::Overflow {
                        into,
                        from,
                        operation: "axis norm",
                        value: norm,
                    });
                }
                if norm <= 1e-12 {
                    return Err(TransformError::ZeroRotation {
                        into,
                        from,
                        field: "axis",
                        norm,
                    });
                }
                let unit_axis = nalgebra::Unit::new_unchecked(axis / norm);
                *Rotation3::from_axis_angle(&unit_axis, angle_rad).matrix()
            }
            RotationInput::Rpy(rpy) => {
                if rpy.iter().any(|v| !v.is_finite()) {
                    return Err(non_finite("roll-pitch-yaw", &rpy));
                }
                matrix_of_rpy(rpy[0], rpy[1], rpy[2])
            }
            RotationInput::Matrix(m) => {
                if m.iter().any(|v| !v.is_finite()) {
                    return Err(non_finite("linear part", m.transpose().as_slice()));
                }
                m
            }
        };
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
                numbers.inverse_unobserved()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn quaternion_orders_agree() {
        let s = 0.5f64.sqrt();
        let a = Transform::builder("a", "b")
            .quat_xyzw([0.0, 0.0, s, s])
            .build()
            .unwrap();
        let b = Transform::builder("a", "b")
            .quat_wxyz([s, 0.0, 0.0, s])
            .build()
            .unwrap();
        let c = Transform::builder("a", "b")
            .axis_angle([0.0, 0.0, 2.0], FRAC_PI_2)
            .build()
            .unwrap();
        let d = Transform::builder("a", "b")
            .rpy(0.0, 0.0, FRAC_PI_2)
            .build()
            .unwrap();
        for t in [&a, &b, &c, &d] {
            assert!(close(t.apply_vector([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        }
    }

    #[test]
    fn rpy_matches_glam_zyx() {
        let (roll, pitch, yaw) = (0.3, -0.4, 1.2);
        let ours = matrix_of_rpy(roll, pitch, yaw);
        let glam = glam::DMat3::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll);
        for r in 0..3 {
            for c in 0..3 {
                assert!((ours[(r, c)] - glam.col(c)[r]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let nan = Transform::builder("a", "b")
            .translation_m([f64::NAN, 0.0, 0.0])
            .build();
        assert!(matches!(
            nan,
            Err(TransformError::NonFinite {
                field: "translation",
                ..
            })
        ));
        let inf = Transform::builder("a", "b")
            .quat_xyzw([0.0, 0.0, f64::INFINITY, 1.0])
            .build();
        assert!(matches!(
            inf,
            Err(TransformError::NonFinite {
                field: "quaternion",
                ..
            })
        ));
        let zero = Transform::builder("a", "b").quat_xyzw([0.0; 4]).build();
        assert!(matches!(zero, Err(TransformError::ZeroRotation { .. })));
        let empty = Transform::builder("", "b").build();
        assert!(matches!(empty, Err(TransformError::Frame(_))));
        let same = Transform::builder("a", "/a").build();
        assert!(matches!(same, Err(TransformError::SameFrame { .. })));
        let singular = Transform::builder("a", "b")
            .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
            .build();
        assert!(matches!(singular, Err(TransformError::Singular { .. })));
        let projective = Transform::builder("a", "b")
            .matrix4_row_major([
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
            ])
            .build();
        assert!(matches!(projective, Err(TransformError::NotAffine { .. })));
    }

    #[test]
    fn child_from_parent_input_is_inverted_at_the_border() {
        // camera_from_world: the world origin sits 2 m in front of the camera (its +z).
        let world_from_camera = Transform::builder("world", "camera")
            .translation_m([0.0, 0.0, 2.0])
            .direction(Direction::ChildFromParent)
            .build()
            .unwrap();
        assert_eq!(world_from_camera.into_frame().as_str(), "world");
        assert!(close(
            world_from_camera.apply_point([0.0, 0.0, 2.0]),
            [0.0, 0.0, 0.0]
        ));
    }

    #[test]
    fn translation_is_converted_to_metres_once() {
        let t = Transform::builder("a", "b")
            .translation([120.75, 0.0, 0.0], LengthUnit::Millimeter)
            .build()
            .unwrap();
        assert_eq!(t.translation_given(), [120.75, 0.0, 0.0]);
        assert_eq!(t.translation_m().x, 0.12075);
        let inverse = t.inverse().unwrap();
        assert_eq!(inverse.unit(), LengthUnit::Millimeter);
        assert!(close(inverse.apply_point([0.12075, 0.0, 0.0]), [0.0; 3]));
    }

    #[test]
    fn a_reflection_survives_construction_but_has_no_quaternion() {
        let mirrored = Transform::builder("a", "b")
            .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
            .build()
            .unwrap();
        assert_eq!(mirrored.linear().determinant(), -1.0);
        assert!(matches!(
            mirrored.rotation(),
            Err(TransformError::NotRigid { .. })
        ));
        assert_eq!(mirrored.inverse().unwrap().linear().determinant(), -1.0);
    }

    #[test]
    fn compose_names_all_four_frames() {
        let a_from_b = Transform::builder("a", "b").build().unwrap();
        let c_from_d = Transform::builder("c", "d").build().unwrap();
        let error = a_from_b.compose(&c_from_d).unwrap_err();
        let text = error.to_string();
        for name in ["a_from_b", "c_from_d", "\"b\"", "\"c\""] {
            assert!(text.contains(name), "{text}");
        }
    }

    #[test]
    fn points_use_translation_and_vectors_do_not() {
        let t = Transform::builder("a", "b")
            .translation_m([1.0, 2.0, 3.0])
            .build()
            .unwrap();
        assert_eq!(t.apply_point([0.0; 3]), [1.0, 2.0, 3.0]);
        assert_eq!(t.apply_vector([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]);
    }

    #[test]
    fn nalgebra_and_glam_round_trip() {
        let t = Transform::builder("a", "b")
            .rpy(0.1, -0.7, 2.5)
            .translation_m([0.3, -1.0, 2.0])
            .build()
            .unwrap();
        let via_iso = Transform::builder("a", "b")
            .isometry(&t.to_isometry().unwrap())
            .build()
            .unwrap();
        let via_affine = Transform::builder("a", "b")
            .daffine3(&t.to_daffine3())
            .build()
            .unwrap();
        let via_mat4 = Transform::builder("a", "b")
            .dmat4(&t.to_dmat4())
            .build()
            .unwrap();
        let via_na_mat4 = Transform::builder("a", "b")
            .matrix4(&t.to_matrix4())
            .build()
            .unwrap();
        for other in [via_iso, via_affine, via_mat4, via_na_mat4] {
            assert!((other.to_matrix4() - t.to_matrix4()).norm() < 1e-12);
        }
    }
}
