//! [`Transform`]: the stamped, typed transform `a_from_b`, its parts and its label.

use std::fmt;

use nalgebra::{Matrix3, Vector3};

use super::{Authority, EdgeLabel};
use crate::frame::{FrameId, LengthUnit, Stamp};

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
    pub(super) into: FrameId,
    pub(super) from: FrameId,
    pub(super) linear: Matrix3<f64>,
    pub(super) translation: Vector3<f64>,
    pub(super) unit: LengthUnit,
    pub(super) stamp: Stamp,
    pub(super) is_static: bool,
    pub(super) authority: Option<Authority>,
    pub(super) quaternion_norm: Option<f64>,
}

impl Transform {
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
