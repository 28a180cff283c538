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

/// Below this squared chord between two unit quaternions (a rotation of about 0.2 rad
/// between samples) slerp uses short series instead of `acos`, `sin` and divisions.
const SERIES_CHORD_SQUARED: f64 = 0.01;

/// The squared angle between two unit 4-vectors from their squared chord `c2`:
/// `(2 asin(c / 2))^2`, by the series of `asin^2`, to a relative error below 1e-17 for
/// `c2 <= 0.01` (the first omitted term is about `0.05 (c2 / 4)^7`).
#[inline]
fn angle_squared_from_chord_squared(c2: f64) -> f64 {
    const K2: f64 = 1.0 / 3.0;
    const K3: f64 = 8.0 / 45.0;
    const K4: f64 = 4.0 / 35.0;
    const K5: f64 = 128.0 / 1575.0;
    const K6: f64 = 128.0 / 2079.0;
    let z = c2 * 0.25;
    c2 * (1.0 + z * (K2 + z * (K3 + z * (K4 + z * (K5 + z * K6)))))
}

/// `sin(x) / x` from `x^2`, for `x^2 <= 0.01`, to a relative error below 1e-17 (the
/// first omitted term is `x^10 / 11!`).
#[inline]
fn sinc_from_squared(x2: f64) -> f64 {
    const C2: f64 = -1.0 / 6.0;
    const C4: f64 = 1.0 / 120.0;
    const C6: f64 = -1.0 / 5040.0;
    const C8: f64 = 1.0 / 362_880.0;
    1.0 + x2 * (C2 + x2 * (C4 + x2 * (C6 + x2 * C8)))
}

/// `x / sin(x)` from `x^2`, for `x^2 <= 0.01`, to a relative error below 1e-17 (the
/// first omitted term is about `2.2e-6 x^12`).
#[inline]
fn inverse_sinc_from_squared(x2: f64) -> f64 {
    const D2: f64 = 1.0 / 6.0;
    const D4: f64 = 7.0 / 360.0;
    const D6: f64 = 31.0 / 15_120.0;
    const D8: f64 = 127.0 / 604_800.0;
    const D10: f64 = 73.0 / 3_421_440.0;
    1.0 + x2 * (D2 + x2 * (D4 + x2 * (D6 + x2 * (D8 + x2 * D10))))
}

/// Spherical linear interpolation along the shorter arc (`q1` is negated when the two are
/// more than a half turn apart, as tf2's `slerp` does). Equal quaternions return `q0`.
///
/// Samples at a robot's rates are close together, so the common case takes a series path
/// that is exact to rounding and uses neither transcendental functions, square roots nor
/// divisions (the weights depend on the angle only through its square); wider arcs use
/// the closed form with `acos` and `sin`, as tf2 does.
#[inline(always)]
pub fn slerp(q0: [f64; 4], q1: [f64; 4], factor: f64) -> [f64; 4] {
    let dot = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3];
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    let d = [
        sign * q1[0] - q0[0],
        sign * q1[1] - q0[1],
        sign * q1[2] - q0[2],
        sign * q1[3] - q0[3],
    ];
    let chord_squared = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + d[3] * d[3];
    if chord_squared == 0.0 {
        return q0;
    }
    let (s0, s1) = if chord_squared < SERIES_CHORD_SQUARED {
        let angle2 = angle_squared_from_chord_squared(chord_squared);
        let inv_sinc = inverse_sinc_from_squared(angle2);
        let (a, b) = (1.0 - factor, factor);
        (
            a * sinc_from_squared(a * a * angle2) * inv_sinc,
            b * sinc_from_squared(b * b * angle2) * inv_sinc,
        )
    } else {
        let angle = (dot.abs()).min(1.0).acos();
        let inv_sin = 1.0 / angle.sin();
        (
            ((1.0 - factor) * angle).sin() * inv_sin,
            (factor * angle).sin() * inv_sin,
        )
    };
    let s1 = s1 * sign;
    [
        q0[0] * s0 + q1[0] * s1,
        q0[1] * s0 + q1[1] * s1,
        q0[2] * s0 + q1[2] * s1,
        q0[3] * s0 + q1[3] * s1,
    ]
}

/// The textbook closed form, for testing the series path against.
#[cfg(test)]
fn slerp_closed_form(q0: [f64; 4], q1: [f64; 4], factor: f64) -> [f64; 4] {
    let dot: f64 = (0..4).map(|i| q0[i] * q1[i]).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    let angle = dot.abs().min(1.0).acos();
    if angle == 0.0 {
        return q0;
    }
    let s0 = ((1.0 - factor) * angle).sin() / angle.sin();
    let s1 = (factor * angle).sin() / angle.sin() * sign;
    std::array::from_fn(|i| q0[i] * s0 + q1[i] * s1)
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
    fn the_series_slerp_matches_the_closed_form() {
        // From 1e-6 rad to just past the switch to the closed form, at several factors.
        for &angle in &[1e-6, 1e-4, 0.01, 0.05, 0.15, 0.199, 0.2, 0.21, 0.5, 3.0] {
            let a = pose([0.3, -1.0, 0.2], 1.0, [0.0; 3]);
            let b = pose([0.3, -1.0, 0.2], 1.0 + angle, [0.0; 3]);
            for &f in &[0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
                let fast = slerp(a.rotation_xyzw, b.rotation_xyzw, f);
                let exact = pose([0.3, -1.0, 0.2], 1.0 + angle * f, [0.0; 3]).rotation_xyzw;
                let closed = slerp_closed_form(a.rotation_xyzw, b.rotation_xyzw, f);
                for i in 0..4 {
                    assert!(
                        (fast[i] - exact[i]).abs() < 2e-16 * 4.0,
                        "angle {angle} f {f}"
                    );
                    assert!((fast[i] - closed[i]).abs() < 1e-12, "angle {angle} f {f}");
                }
            }
        }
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
