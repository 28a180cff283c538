//! Property tests of the invariants, and the no-false-alarm property: random correct
//! transforms and chains make no check warn.

use frame_audit::check::{self, Severity, Tolerances};
use frame_audit::{LengthUnit, Stamp, Transform, TransformError, convention};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

fn unit_strategy() -> impl Strategy<Value = LengthUnit> {
    prop::sample::select(LengthUnit::ALL.to_vec())
}

/// A random unit quaternion as `[x, y, z, w]` (normalised from a non-degenerate draw).
fn quat_strategy() -> impl Strategy<Value = [f64; 4]> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("non-degenerate", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        })
        .prop_map(|q| {
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            q.map(|v| v / n)
        })
}

fn translation_strategy(max_m: f64) -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-max_m..max_m)
}

fn rigid(into: &str, from: &str, q: [f64; 4], t_m: [f64; 3], unit: LengthUnit) -> Transform {
    Transform::builder(into, from)
        .quat_xyzw(q)
        .translation(t_m.map(|v| unit.from_meters(v)), unit)
        .build()
        .unwrap()
}

fn max_abs_diff(a: &Transform, b: &Transform) -> f64 {
    (a.to_matrix4() - b.to_matrix4()).abs().max()
}

proptest! {
    #[test]
    fn transform_times_inverse_is_identity(q in quat_strategy(), t in translation_strategy(50.0), unit in unit_strategy()) {
        let a_from_b = rigid("a", "b", q, t, unit);
        let a_from_a = a_from_b.compose(&a_from_b.inverse().unwrap()).unwrap();
        prop_assert!((a_from_a.to_matrix4() - nalgebra::Matrix4::identity()).abs().max() < 1e-12);
        prop_assert!(check::identity(&a_from_a, &Tolerances::default()).is_empty());
    }

    #[test]
    fn composition_is_associative(
        q1 in quat_strategy(), q2 in quat_strategy(), q3 in quat_strategy(),
        t1 in translation_strategy(10.0), t2 in translation_strategy(10.0), t3 in translation_strategy(10.0),
    ) {
        let a = rigid("a", "b", q1, t1, LengthUnit::Meter);
        let b = rigid("b", "c", q2, t2, LengthUnit::Millimeter);
        let c = rigid("c", "d", q3, t3, LengthUnit::Inch);
        let left = a.compose(&b).unwrap().compose(&c).unwrap();
        let right = a.compose(&b.compose(&c).unwrap()).unwrap();
        prop_assert!(max_abs_diff(&left, &right) < 1e-12);
        prop_assert_eq!(left.into_frame().as_str(), "a");
        prop_assert_eq!(left.from_frame().as_str(), "d");
    }

    #[test]
    fn rigid_transforms_preserve_distances(
        q in quat_strategy(), t in translation_strategy(20.0),
        p1 in translation_strategy(5.0), p2 in translation_strategy(5.0),
    ) {
        let a_from_b = rigid("a", "b", q, t, LengthUnit::Meter);
        let before = (Vector3::from(p1) - Vector3::from(p2)).norm();
        let after = (Vector3::from(a_from_b.apply_point(p1)) - Vector3::from(a_from_b.apply_point(p2))).norm();
        prop_assert!((before - after).abs() <= 1e-12 * (1.0 + before));
        // A direction keeps its length and ignores the translation.
        let v = a_from_b.apply_vector(p1);
        prop_assert!((Vector3::from(v).norm() - Vector3::from(p1).norm()).abs() < 1e-12);
    }

    #[test]
    fn any_reflection_is_flagged(q in quat_strategy(), n in quat_strategy(), t in translation_strategy(1.0)) {
        // A rotation times a Householder reflection about a random plane.
        let normal = Vector3::new(n[0], n[1], n[2]).normalize();
        let householder = Matrix3::identity() - 2.0 * normal * normal.transpose();
        let r = *rigid("a", "b", q, [0.0; 3], LengthUnit::Meter).linear() * householder;
        let mirrored = Transform::builder("a", "b")
            .matrix3_row_major(std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])))
            .translation_m(t)
            .build()
            .unwrap();
        let findings = check::determinant(&mirrored, &Tolerances::default());
        prop_assert_eq!(findings.len(), 1);
        prop_assert_eq!(findings[0].severity, Severity::Error);
        prop_assert!(findings[0].measured < 0.0);
    }

    #[test]
    fn unit_conversions_round_trip(value in -1e6f64..1e6, unit in unit_strategy()) {
        let back = unit.from_meters(unit.to_meters(value));
        prop_assert!((back - value).abs() <= 4.0 * f64::EPSILON * value.abs());
    }

    #[test]
    fn quaternion_round_trips_up_to_sign(q in quat_strategy()) {
        let t = rigid("a", "b", q, [0.0; 3], LengthUnit::Meter);
        let back = t.quat_xyzw().unwrap();
        let dot: f64 = q.iter().zip(back).map(|(a, b)| a * b).sum();
        prop_assert!((dot.abs() - 1.0).abs() < 1e-12, "q = {:?}, back = {:?}", q, back);
        let [x, y, z, w] = q;
        let wxyz = Transform::builder("a", "b").quat_wxyz([w, x, y, z]).build().unwrap();
        prop_assert!(max_abs_diff(&t, &wxyz) < 1e-15);
        let glam = Transform::builder("a", "b").dquat(t.to_dquat().unwrap()).build().unwrap();
        prop_assert!(max_abs_diff(&t, &glam) < 1e-12);
    }

    #[test]
    fn rpy_round_trips_away_from_gimbal_lock(
        roll in -3.1f64..3.1, pitch in -1.55f64..1.55, yaw in -3.1f64..3.1,
    ) {
        let t = Transform::builder("a", "b").rpy(roll, pitch, yaw).build().unwrap();
        let [r, p, y] = t.rpy().unwrap();
        prop_assert!((r - roll).abs() < 1e-9 && (p - pitch).abs() < 1e-9 && (y - yaw).abs() < 1e-9,
            "{:?} -> {:?}", (roll, pitch, yaw), (r, p, y));
        let glam = glam::DQuat::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll);
        let via_glam = Transform::builder("a", "b").dquat(glam).build().unwrap();
        prop_assert!(max_abs_diff(&t, &via_glam) < 1e-12);
    }

    #[test]
    fn matrix_round_trips_through_quaternion_and_isometry(q in quat_strategy(), t in translation_strategy(3.0)) {
        let a = rigid("a", "b", q, t, LengthUnit::Meter);
        let rows = a.to_rows4();
        let from_rows = Transform::builder("a", "b").matrix4_row_major(rows).build().unwrap();
        let from_iso = Transform::builder("a", "b").isometry(&a.to_isometry().unwrap()).build().unwrap();
        prop_assert!(max_abs_diff(&a, &from_rows) == 0.0);
        prop_assert!(max_abs_diff(&a, &from_iso) < 1e-12);
    }
}

/// A random correct robot chain: world edges of any length, robot edges within its extent,
/// sometimes a camera with its REP 103 optical frame, stamps within the age and skew
/// limits of the query time.
#[derive(Debug, Clone)]
struct CorrectChain {
    chain: Vec<Transform>,
    query: Stamp,
}

fn correct_chain_strategy() -> impl Strategy<Value = CorrectChain> {
    let edge = (
        quat_strategy(),
        translation_strategy(1.0),
        unit_strategy(),
        0i64..80_000_000,
        any::<bool>(),
    );
    (
        prop::collection::vec(edge, 1..8),
        translation_strategy(500.0),
        quat_strategy(),
        any::<bool>(),
        1_000_000_000i64..2_000_000_000_000_000_000,
    )
        .prop_map(|(edges, odom_t, odom_q, camera, query_ns)| {
            let query = Stamp::from_nanos(query_ns);
            let mut chain = vec![
                Transform::builder("odom", "base_link")
                    .quat_xyzw(odom_q)
                    .translation_m(odom_t)
                    .stamp(query.offset_nanos(-5_000_000))
                    .build()
                    .unwrap(),
            ];
            let mut parent = "base_link".to_owned();
            for (i, (q, t, unit, age_ns, is_static)) in edges.into_iter().enumerate() {
                let child = format!("link_{i}");
                let mut b = Transform::builder(parent.as_str(), child.as_str())
                    .quat_xyzw(q)
                    .translation(t.map(|v| unit.from_meters(v)), unit)
                    .stamp(query.offset_nanos(-age_ns));
                if is_static {
                    b = b.static_edge();
                }
                chain.push(b.build().unwrap());
                parent = child;
            }
            if camera {
                let body = format!("{parent}_camera_link");
                chain.push(
                    Transform::builder(parent.as_str(), body.as_str())
                        .rpy(0.0, 0.3, 0.0)
                        .translation_m([0.05, 0.0, 0.02])
                        .static_edge()
                        .build()
                        .unwrap(),
                );
                chain.push(
                    convention::body_from_optical_transform(
                        body.as_str(),
                        format!("{parent}_camera_optical_frame").as_str(),
                    )
                    .unwrap(),
                );
            }
            CorrectChain { chain, query }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn no_check_warns_on_a_correct_chain(case in correct_chain_strategy()) {
        let tol = Tolerances::default();
        let findings = check::audit_chain(&case.chain, Some(case.query), &tol).unwrap();
        let problems: Vec<_> = findings.iter().filter(|f| f.is_problem()).collect();
        prop_assert!(problems.is_empty(), "{:#?}", problems);

        let agreement = check::agreement(&case.chain, &tol).unwrap();
        prop_assert!(agreement.findings.is_empty(), "{:?}", agreement.max_difference);

        let composed = check::compose_chain(&case.chain).unwrap();
        let inverse = composed.inverse().unwrap();
        prop_assert!(check::published_pair(&composed, &inverse, &tol).unwrap().is_empty());
        prop_assert!(check::two_paths(&case.chain, std::slice::from_ref(&composed), &tol).unwrap().is_empty());

        let source_point = [0.3, -0.2, 1.5];
        let expected = composed.apply_point(source_point);
        let report = check::known_point(&case.chain, source_point, expected, Some(&case.chain), &tol).unwrap();
        prop_assert!(report.findings.is_empty(), "{:#?}", report.findings);
    }
}

#[test]
fn composing_mismatched_frames_is_an_error_not_a_panic() {
    let a = rigid("a", "b", [0.0, 0.0, 0.0, 1.0], [0.0; 3], LengthUnit::Meter);
    let error = check::compose_chain(&[a.clone(), a]).unwrap_err();
    assert!(matches!(error, TransformError::FrameMismatch { .. }));
    assert!(matches!(
        check::compose_chain(&[]),
        Err(TransformError::EmptyChain)
    ));
}
