//! A [`Transform`] read out as a quaternion, roll-pitch-yaw, a 4x4 matrix, nalgebra or glam
//! types, and a [`TransformBuilder`] fed from nalgebra and glam types.

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion};

use super::rotation_forms::rpy_of_matrix;
use super::{RIGID_TOLERANCE, Transform, TransformBuilder, TransformError};

impl Transform {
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
    ///
    /// # Errors
    ///
    /// [`TransformError::NotRigid`] when the linear part is not a proper rotation within
    /// 1e-6 (a reflection, a scale, a shear).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{Transform, TransformError};
    /// let yawed = Transform::builder("a", "b").rpy(0.0, 0.0, 0.5).build()?;
    /// assert!((yawed.rotation()?.angle() - 0.5).abs() < 1e-12);
    /// let mirrored = Transform::builder("a", "b")
    ///     .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
    ///     .build()?;
    /// assert!(matches!(mirrored.rotation(), Err(TransformError::NotRigid { .. })));
    /// # Ok::<(), TransformError>(())
    /// ```
    pub fn rotation(&self) -> Result<UnitQuaternion<f64>, TransformError> {
        if let Some(error) = self.rigidity_error() {
            return Err(error);
        }
        let rotation = Rotation3::from_matrix_unchecked(self.linear);
        Ok(UnitQuaternion::from_rotation_matrix(&rotation))
    }

    /// The rotation as `[x, y, z, w]` (the ROS message order).
    ///
    /// # Errors
    ///
    /// [`TransformError::NotRigid`] when the linear part is not a proper rotation within
    /// 1e-6 (a reflection, a scale, a shear).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::Transform;
    /// let t = Transform::builder("a", "b").quat_xyzw([0.0, 0.0, 1.0, 0.0]).build()?;
    /// assert_eq!(t.quat_xyzw()?, [0.0, 0.0, 1.0, 0.0]);
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
    pub fn quat_xyzw(&self) -> Result<[f64; 4], TransformError> {
        let q = self.rotation()?;
        Ok([q.i, q.j, q.k, q.w])
    }

    /// The rotation as `[w, x, y, z]` (Eigen's constructor order).
    ///
    /// # Errors
    ///
    /// [`TransformError::NotRigid`] when the linear part is not a proper rotation within
    /// 1e-6 (a reflection, a scale, a shear).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::Transform;
    /// let t = Transform::builder("a", "b").quat_xyzw([0.0, 0.0, 1.0, 0.0]).build()?;
    /// assert_eq!(t.quat_wxyz()?, [0.0, 0.0, 0.0, 1.0]);
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
    pub fn quat_wxyz(&self) -> Result<[f64; 4], TransformError> {
        let q = self.rotation()?;
        Ok([q.w, q.i, q.j, q.k])
    }

    /// Roll, pitch, yaw in radians in the ROS convention (fixed axes X, Y, Z:
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`).
    ///
    /// # Errors
    ///
    /// [`TransformError::NotRigid`] when the linear part is not a proper rotation within
    /// 1e-6 (a reflection, a scale, a shear).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::Transform;
    /// let t = Transform::builder("a", "b").rpy(0.1, -0.2, 0.3).build()?;
    /// let [roll, pitch, yaw] = t.rpy()?;
    /// assert!((roll - 0.1).abs() < 1e-12 && (pitch + 0.2).abs() < 1e-12 && (yaw - 0.3).abs() < 1e-12);
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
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
    ///
    /// # Errors
    ///
    /// [`TransformError::NotRigid`] when the linear part is not a proper rotation within
    /// 1e-6 (a reflection, a scale, a shear).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{LengthUnit, Transform};
    /// let t = Transform::builder("a", "b").translation([0.0, 0.0, 250.0], LengthUnit::Millimeter).build()?;
    /// let iso = t.to_isometry()?;
    /// assert!((iso.translation.vector.z - 0.25).abs() < 1e-15);
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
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
    ///
    /// # Errors
    ///
    /// [`TransformError::NotRigid`] when the linear part is not a proper rotation within
    /// 1e-6 (a reflection, a scale, a shear).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::Transform;
    /// let t = Transform::builder("a", "b").quat_xyzw([0.0, 0.0, 1.0, 0.0]).build()?;
    /// assert_eq!(t.to_dquat()?, glam::DQuat::from_xyzw(0.0, 0.0, 1.0, 0.0));
    /// # Ok::<(), frame_audit::TransformError>(())
    /// ```
    pub fn to_dquat(&self) -> Result<glam::DQuat, TransformError> {
        let [x, y, z, w] = self.quat_xyzw()?;
        Ok(glam::DQuat::from_xyzw(x, y, z, w))
    }
}

impl TransformBuilder {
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
}
