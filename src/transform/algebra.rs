//! The arithmetic of a [`Transform`]: the product and inverse behind `compose` and
//! `inverse` (which report, in `crate::composition`), and application to points and vectors.

use nalgebra::Vector3;

use super::{SINGULAR_DETERMINANT, Transform, TransformError};
use crate::frame::LengthUnit;

impl Transform {
    /// The product behind [`Transform::compose`] (which reports it to the spine).
    pub(crate) fn product(&self, b_from_c: &Transform) -> Result<Transform, TransformError> {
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

    /// The inverse behind [`Transform::inverse`] (which reports it to the spine).
    pub(crate) fn affine_inverse(&self) -> Result<Transform, TransformError> {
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
}

/// The first value that is not finite, if any.
fn first_non_finite<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<f64> {
    values.into_iter().copied().find(|v| !v.is_finite())
}
