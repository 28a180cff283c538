//! Is the linear part a proper rotation? Finite values, quaternion norm, determinant,
//! orthonormality, inverse round trip and distance preservation.

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::{CheckKind, Finding, Severity, Tolerances, graded};
use crate::transform::Transform;

/// The rotation angle of a (near-)rotation matrix, in radians, in `[0, pi]`.
///
/// Uses `atan2(|axial part|, (trace - 1) / 2)`, which stays accurate for tiny angles where
/// `acos` of the trace loses half the digits.
pub fn rotation_angle_rad(r: &Matrix3<f64>) -> f64 {
    let axial = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let sin = axial.norm() / 2.0;
    let cos = (r.trace() - 1.0) / 2.0;
    sin.atan2(cos)
}

/// Finite values: a NaN or an infinity anywhere in the linear part or translation.
/// (The builder refuses them; this catches values produced later, such as an overflow.)
pub fn finite(t: &Transform) -> Vec<Finding> {
    crate::observe::check("finite", &[std::slice::from_ref(t)], || {
        if all_finite(t) {
            return Vec::new();
        }
        vec![Finding::new(
            CheckKind::Finite,
            Severity::Error,
            t,
            f64::NAN,
            0.0,
            format!(
                "{} holds a NaN or infinite value (linear {:?}, translation {:?}); \
                 find where it was produced before using it",
                t.label().name(),
                t.linear().transpose().as_slice(),
                t.translation_given()
            ),
        )]
    })
}

/// Whether every value of the linear part and the translation is finite. `v * 0.0` is
/// zero for a finite `v` and NaN for an infinity or a NaN, and a NaN survives the sum: one
/// pass without a branch per value (this runs on every insert by name).
#[inline]
fn all_finite(t: &Transform) -> bool {
    let zeros = t
        .linear()
        .iter()
        .chain(&t.translation_given())
        .fold(0.0, |sum, v| sum + v * 0.0);
    zeros == 0.0
}

/// Whether [`determinant`] finds nothing for a linear part with determinant `det`: no
/// reflection, and within the tolerance of 1 (NaN fails).
#[inline]
fn determinant_passes(det: f64, tol: &Tolerances) -> bool {
    det >= 0.0 && (det - 1.0).abs() <= tol.determinant
}

/// The Frobenius norm of `R^T R - I`.
#[inline]
fn orthonormality_error(t: &Transform) -> f64 {
    let r = t.linear();
    (r.transpose() * r - Matrix3::identity()).norm()
}

/// Whether [`finite`], [`determinant`] and [`orthonormality`] would all find nothing:
/// the same tests, without building findings or reporting (the tree's insert asks this
/// first and runs the checks only for a transform that fails it).
#[inline]
pub(crate) fn passes_rigidity(t: &Transform, tol: &Tolerances) -> bool {
    all_finite(t)
        && determinant_passes(t.linear().determinant(), tol)
        && orthonormality_error(t) <= tol.orthonormality
}

/// The quaternion norm at construction: how far from 1 the quaternion a transform was
/// built from was (it was normalised, but a producer that emits such quaternions has a
/// bug: a dropped component, a mixed order, or degrees where radians belong).
pub fn quaternion_norm(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("quaternion_norm", &[std::slice::from_ref(t)], || {
        let Some(norm) = t.quaternion_norm() else {
            return Vec::new();
        };
        let off = (norm - 1.0).abs();
        if off <= tol.quaternion_norm {
            return Vec::new();
        }
        vec![Finding::new(
            CheckKind::QuaternionNorm,
            graded(off, tol.quaternion_norm),
            t,
            off,
            tol.quaternion_norm,
            format!(
                "the quaternion given for {} had norm {norm:.6} ({off:.2e} from 1); it was \
                 normalised, but whatever produced it is not emitting unit quaternions",
                t.label().name()
            ),
        )]
    })
}

/// Determinant and handedness: `det(R)` must be +1. A negative determinant is a
/// reflection (a left-handed frame, one axis flipped); any other value is a scale.
pub fn determinant(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("determinant", &[std::slice::from_ref(t)], || {
        let det = t.linear().determinant();
        if determinant_passes(det, tol) {
            return Vec::new();
        }
        if det < 0.0 {
            let name = t.label().name();
            return vec![Finding::new(
                CheckKind::Determinant,
                Severity::Error,
                t,
                det,
                tol.determinant,
                format!(
                    "{name} has det(R) = {det:.6}: a reflection, so one frame is left-handed. \
                     Look for a negated axis (y or z flipped) or a mirrored calibration"
                ),
            )];
        }
        let off = (det - 1.0).abs();
        let name = t.label().name();
        vec![Finding::new(
            CheckKind::Determinant,
            graded(off, tol.determinant),
            t,
            det,
            tol.determinant,
            format!(
                "{name} has det(R) = {det:.6} (|det - 1| = {off:.2e} > {:.0e}): the linear part \
                 scales volume by {det:.6}, so it is not a rotation",
                tol.determinant
            ),
        )]
    })
}

/// Orthonormality: the Frobenius norm of `R^T R - I` (a scale or a shear).
pub fn orthonormality(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("orthonormality", &[std::slice::from_ref(t)], || {
        let error = orthonormality_error(t);
        if error <= tol.orthonormality {
            return Vec::new();
        }
        vec![Finding::new(
            CheckKind::Orthonormality,
            graded(error, tol.orthonormality),
            t,
            error,
            tol.orthonormality,
            format!(
                "{} is not orthonormal: |R^T R - I| = {error:.2e} > {:.0e}. Its axes are not unit \
                 length or not perpendicular (a scale, a shear, or rows mixed up)",
                t.label().name(),
                tol.orthonormality
            ),
        )]
    })
}

/// Inverse round trip: `T * rigid_inverse(T)` against the identity, as a 4x4 Frobenius
/// residual (translation in metres). It catches a linear part that is not a rotation even
/// when its determinant is exactly 1 (a shear).
pub fn inverse_round_trip(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("inverse_round_trip", &[std::slice::from_ref(t)], || {
        let round_trip = t.to_matrix4() * t.rigid_inverse().to_matrix4();
        let residual = (round_trip - Matrix4::identity()).norm();
        if residual <= tol.inverse_round_trip {
            return Vec::new();
        }
        let name = t.label().name();
        vec![Finding::new(
            CheckKind::InverseRoundTrip,
            graded(residual, tol.inverse_round_trip),
            t,
            residual,
            tol.inverse_round_trip,
            format!(
                "{name} times its rigid inverse is not the identity: residual {residual:.2e} > \
                 {:.0e}. R^T does not undo R, so the linear part is not a rotation",
                tol.inverse_round_trip
            ),
        )]
    })
}

/// Distance preservation: the distances between probe points (the origin, the three axes
/// at the robot's extent, and their sum) must not change. Reports the largest relative
/// change. A rigid transform, even a reflected one, preserves them; a scale does not.
pub fn distance_preservation(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("distance_preservation", &[std::slice::from_ref(t)], || {
        let s = tol.robot_extent_m.max(1e-3);
        let probes = [
            [0.0, 0.0, 0.0],
            [s, 0.0, 0.0],
            [0.0, s, 0.0],
            [0.0, 0.0, s],
            [s, s, s],
        ];
        let mapped = probes.map(|p| Vector3::from(t.apply_point(p)));
        let probes = probes.map(Vector3::from);
        let mut worst = 0.0f64;
        for i in 0..probes.len() {
            for j in i + 1..probes.len() {
                let before = (probes[i] - probes[j]).norm();
                let after = (mapped[i] - mapped[j]).norm();
                worst = worst.max((after - before).abs() / before);
            }
        }
        if worst <= tol.distance_relative {
            return Vec::new();
        }
        vec![Finding::new(
            CheckKind::DistancePreservation,
            graded(worst, tol.distance_relative),
            t,
            worst,
            tol.distance_relative,
            format!(
                "{} changes distances between probe points by up to {:.4}% (> {:.0e} relative): \
                 it is not rigid. Check for a scale folded into the rotation",
                t.label().name(),
                worst * 100.0,
                tol.distance_relative
            ),
        )]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tol() -> Tolerances {
        Tolerances::default()
    }

    #[test]
    fn tiny_angles_are_measured_accurately() {
        let t = Transform::builder("a", "b")
            .axis_angle([0.0, 1.0, 0.0], 1e-9)
            .build()
            .unwrap();
        let angle = rotation_angle_rad(t.linear());
        assert!((angle - 1e-9).abs() < 1e-20, "{angle}");
        let half_turn = Transform::builder("a", "b")
            .axis_angle([1.0, 0.0, 0.0], std::f64::consts::PI)
            .build()
            .unwrap();
        assert!((rotation_angle_rad(half_turn.linear()) - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn a_shear_with_unit_determinant_fails_the_round_trip() {
        let shear = Transform::builder("a", "b")
            .matrix3_row_major([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
            .build()
            .unwrap();
        assert!(determinant(&shear, &tol()).is_empty());
        assert_eq!(inverse_round_trip(&shear, &tol()).len(), 1);
        assert_eq!(orthonormality(&shear, &tol()).len(), 1);
        assert_eq!(distance_preservation(&shear, &tol()).len(), 1);
    }

    #[test]
    fn a_scale_is_caught_by_determinant_and_distances() {
        let scaled = Transform::builder("a", "b")
            .matrix3_row_major([[1.001, 0.0, 0.0], [0.0, 1.001, 0.0], [0.0, 0.0, 1.001]])
            .build()
            .unwrap();
        let det = determinant(&scaled, &tol());
        assert_eq!(det.len(), 1);
        assert_eq!(det[0].severity, Severity::Error);
        let dist = distance_preservation(&scaled, &tol());
        assert!((dist[0].measured - 1e-3).abs() < 1e-9);
    }

    #[test]
    fn a_reflection_is_an_error_but_preserves_distances() {
        let mirrored = Transform::builder("a", "b")
            .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
            .build()
            .unwrap();
        let det = determinant(&mirrored, &tol());
        assert_eq!(det[0].severity, Severity::Error);
        assert!(det[0].message.contains("left-handed"));
        assert!(distance_preservation(&mirrored, &tol()).is_empty());
        assert!(orthonormality(&mirrored, &tol()).is_empty());
    }

    #[test]
    fn quaternion_norm_reports_distance_from_one() {
        let sloppy = Transform::builder("a", "b")
            .quat_xyzw([0.0, 0.0, 0.0, 1.2])
            .build()
            .unwrap();
        let findings = quaternion_norm(&sloppy, &tol());
        assert!((findings[0].measured - 0.2).abs() < 1e-12);
        let fine = Transform::builder("a", "b")
            .quat_xyzw([0.0, 0.0, 0.0, 1.0000001])
            .build()
            .unwrap();
        assert!(quaternion_norm(&fine, &tol()).is_empty());
    }
}
