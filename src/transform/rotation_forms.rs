//! The rotation forms a builder takes (quaternion, axis-angle, roll-pitch-yaw, matrix),
//! each validated into a linear part; roll-pitch-yaw to and from a matrix.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::TransformError;
use crate::frame::FrameId;

/// A rotation as the builder was given it, kept until [`RotationInput::linear_part`]
/// validates it on build.
#[derive(Debug, Clone, Copy)]
pub(super) enum RotationInput {
    Identity,
    QuatXyzw([f64; 4]),
    AxisAngle([f64; 3], f64),
    Rpy([f64; 3]),
    Matrix(Matrix3<f64>),
}

impl RotationInput {
    /// The linear part, and the norm of the quaternion it was given as (if it was), after
    /// checking the numbers of `into_from_from`'s rotation: finite, and not a zero quaternion
    /// or axis.
    pub(super) fn linear_part(
        self,
        into: FrameId,
        from: FrameId,
    ) -> Result<(Matrix3<f64>, Option<f64>), TransformError> {
        let non_finite =
            |field, values: &[f64]| TransformError::non_finite(into, from, field, values);
        let mut quaternion_norm = None;
        let linear = match self {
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
        Ok((linear, quaternion_norm))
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

/// Roll, pitch, yaw of a rotation matrix, ROS convention. At pitch = +-90 degrees the roll
/// and yaw are not separable; the roll is then reported as zero.
pub(super) fn rpy_of_matrix(r: &Matrix3<f64>) -> [f64; 3] {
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
pub(super) fn matrix_of_rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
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
