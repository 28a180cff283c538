//! The rigid pose the tree stores and composes: a unit quaternion and a translation in
//! metres, in plain f64 arrays so interpolation and composition stay a few dozen flops.
//!
//! These functions are the tree's own interpolation and composition code; the benchmarks
//! call them directly to measure the floors a lookup is compared against.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Serialize;

/// A rigid transform `parent_from_child`: rotation as a unit quaternion `[x, y, z, w]`,
/// translation in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Unit quaternion, `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
    /// Translation in metres.
    pub translation_m: [f64; 3],
}

impl Pose {
    /// The identity.
    pub const IDENTITY: Pose = Pose {
        rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        translation_m: [0.0; 3],
    };

    /// Rotates a vector by the rotation (no translation).
    #[inline]
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let [x, y, z, w] = self.rotation_xyzw;
        // v' = v + 2w (u x v) + 2 u x (u x v), with u the vector part.
        let cx = y * v[2] - z * v[1];
        let cy = z * v[0] - x * v[2];
        let cz = x * v[1] - y * v[0];
        let ccx = y * cz - z * cy;
        let ccy = z * cx - x * cz;
        let ccz = x * cy - y * cx;
        [
            v[0] + 2.0 * (w * cx + ccx),
            v[1] + 2.0 * (w * cy + ccy),
            v[2] + 2.0 * (w * cz + ccz),
        ]
    }

    /// Maps a point (metres) from the child frame into the parent frame.
    #[inline]
    pub fn apply_point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = self.rotate(p);
        [
            r[0] + self.translation_m[0],
            r[1] + self.translation_m[1],
            r[2] + self.translation_m[2],
        ]
    }

    /// `a_from_c = a_from_b.compose(b_from_c)`.
    #[inline]
    pub fn compose(&self, b_from_c: &Pose) -> Pose {
        let [x1, y1, z1, w1] = self.rotation_xyzw;
        let [x2, y2, z2, w2] = b_from_c.rotation_xyzw;
        let rotation_xyzw = [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ];
        Pose {
            rotation_xyzw,
            translation_m: self.apply_point(b_from_c.translation_m),
        }
    }

    /// The inverse `child_from_parent`.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let [x, y, z, w] = self.rotation_xyzw;
        let conjugate = Pose {
            rotation_xyzw: [-x, -y, -z, w],
            translation_m: [0.0; 3],
        };
        let t = conjugate.rotate(self.translation_m);
        Pose {
            rotation_xyzw: conjugate.rotation_xyzw,
            translation_m: [-t[0], -t[1], -t[2]],
        }
    }

    /// Interpolates between `self` (at factor 0) and `later` (at factor 1): translation
    /// linearly, rotation by slerp along the shorter arc, as tf2 does.
    #[inline]
    pub fn interpolate(&self, later: &Pose, factor: f64) -> Pose {
        let t0 = self.translation_m;
        let t1 = later.translation_m;
        Pose {
            rotation_xyzw: slerp(self.rotation_xyzw, later.rotation_xyzw, factor),
            translation_m: [
                t0[0] + (t1[0] - t0[0]) * factor,
                t0[1] + (t1[1] - t0[1]) * factor,
                t0[2] + (t1[2] - t0[2]) * factor,
            ],
        }
    }

    /// As a nalgebra unit quaternion.
    pub fn unit_quaternion(&self) -> UnitQuaternion<f64> {
        let [x, y, z, w] = self.rotation_xyzw;
        UnitQuaternion::new_unchecked(Quaternion::new(w, x, y, z))
    }

    /// The translation as a nalgebra vector (metres).
    pub fn translation_vector(&self) -> Vector3<f64> {
        Vector3::from(self.translation_m)
    }
}

/// Spherical linear interpolation along the shorter arc (`q1` is negated when the two are
/// more than a half turn apart, as tf2's `slerp` does). Equal quaternions return `q0`.
#[inline]
pub fn slerp(q0: [f64; 4], q1: [f64; 4], factor: f64) -> [f64; 4] {
    let mut dot = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3];
    let sign = if dot < 0.0 {
        dot = -dot;
        -1.0
    } else {
        1.0
    };
    let half_angle = dot.min(1.0).acos();
    if half_angle == 0.0 {
        return q0;
    }
    let inv_sin = 1.0 / half_angle.sin();
    let s0 = ((1.0 - factor) * half_angle).sin() * inv_sin;
    let s1 = (factor * half_angle).sin() * inv_sin * sign;
    [
        q0[0] * s0 + q1[0] * s1,
        q0[1] * s0 + q1[1] * s1,
        q0[2] * s0 + q1[2] * s1,
        q0[3] * s0 + q1[3] * s1,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(axis: [f64; 3], angle: f64, t: [f64; 3]) -> Pose {
        let q = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::from(axis)),
            angle,
        );
        Pose {
            rotation_xyzw: [q.i, q.j, q.k, q.w],
            translation_m: t,
        }
    }

    fn iso(p: &Pose) -> nalgebra::Isometry3<f64> {
        nalgebra::Isometry3::from_parts(p.translation_vector().into(), p.unit_quaternion())
    }

    #[test]
    fn compose_and_inverse_match_nalgebra() {
        let a = pose([1.0, 2.0, 3.0], 0.7, [1.0, -2.0, 0.5]);
        let b = pose([-1.0, 0.0, 3.0], 2.9, [0.1, 0.2, 0.3]);
        let ours = a.compose(&b);
        let theirs = iso(&a) * iso(&b);
        assert!((iso(&ours).to_homogeneous() - theirs.to_homogeneous()).norm() < 1e-14);
        let inv = a.inverse();
        assert!((iso(&inv).to_homogeneous() - iso(&a).inverse().to_homogeneous()).norm() < 1e-14);
    }

    #[test]
    fn slerp_takes_the_short_way_and_hits_the_ends() {
        let a = pose([0.0, 0.0, 1.0], 0.2, [0.0; 3]);
        let b = pose([0.0, 0.0, 1.0], 1.0, [2.0, 0.0, 0.0]);
        let mid = a.interpolate(&b, 0.5);
        let expected = pose([0.0, 0.0, 1.0], 0.6, [1.0, 0.0, 0.0]);
        for i in 0..4 {
            assert!((mid.rotation_xyzw[i] - expected.rotation_xyzw[i]).abs() < 1e-15);
        }
        assert_eq!(mid.translation_m, [1.0, 0.0, 0.0]);
        // -b is the same rotation: the interpolation must not swing the long way round.
        let negated = Pose {
            rotation_xyzw: b.rotation_xyzw.map(|v| -v),
            ..b
        };
        let mid_negated = a.interpolate(&negated, 0.5);
        let dot: f64 = (0..4)
            .map(|i| mid_negated.rotation_xyzw[i] * expected.rotation_xyzw[i])
            .sum();
        assert!((dot.abs() - 1.0).abs() < 1e-15);
    }
}
