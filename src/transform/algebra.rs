//! Composition, inverse and application of a [`Transform`] to points and vectors.

use nalgebra::Vector3;

use super::{SINGULAR_DETERMINANT, Transform, TransformError};
use crate::frame::LengthUnit;

impl Transform {
    /// `a_from_c = a_from_b * b_from_c`. Fails, naming all four frames, when the inner
    /// frames differ. The result's translation is in metres; its stamp is the later of the
    /// two, and it is static only if both are.
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when `b_from_c` does not map into the frame this
    /// transform maps from; [`TransformError::Overflow`] when the product leaves f64.
    ///
    /// # Examples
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
        let a_from_c = self.product(b_from_c);
        crate::observe::composed(&[self, b_from_c], &a_from_c);
        a_from_c
    }

    /// The product behind [`Transform::compose`], which reports it.
    fn product(&self, b_from_c: &Transform) -> Result<Transform, TransformError> {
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
    ///
    /// # Errors
    ///
    /// [`TransformError::Singular`] when the linear part has (nearly) zero determinant;
    /// [`TransformError::Overflow`] when the determinant or the inverse leaves f64.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::Transform;
    /// let a_from_b = Transform::builder("a", "b").translation_m([1.0, 2.0, 3.0]).build()?;
    /// let b_from_a = a_from_b.inverse()?;
    /// assert_eq!(b_from_a.into_frame().as_str(), "b");
    /// assert_eq!(b_from_a.apply_point([1.0, 2.0, 3.0]), [0.0, 0.0, 0.0]);
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
    pub fn inverse(&self) -> Result<Transform, TransformError> {
        let b_from_a = self.affine_inverse();
        crate::observe::inverted(self, &b_from_a);
        b_from_a
    }

    /// The inverse behind [`Transform::inverse`], which reports it.
    fn affine_inverse(&self) -> Result<Transform, TransformError> {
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
