//! [`Transform::compose`] and [`Transform::inverse`]: the transform algebra as the
//! program calls it, reported to the observation spine. They sit above the spine; the
//! arithmetic itself is the vocabulary's (`transform::algebra`), so nothing below the
//! spine calls up into it.

use crate::transform::{Transform, TransformError};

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
}
