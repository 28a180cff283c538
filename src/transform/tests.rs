//! Unit tests of the transform: rotation forms, typed errors, direction, units, conversions.

use std::f64::consts::FRAC_PI_2;

use super::rotation_forms::matrix_of_rpy;
use super::*;
use crate::frame::LengthUnit;

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
}

#[test]
fn quaternion_orders_agree() {
    let s = 0.5f64.sqrt();
    let a = Transform::builder("a", "b")
        .quat_xyzw([0.0, 0.0, s, s])
        .build()
        .unwrap();
    let b = Transform::builder("a", "b")
        .quat_wxyz([s, 0.0, 0.0, s])
        .build()
        .unwrap();
    let c = Transform::builder("a", "b")
        .axis_angle([0.0, 0.0, 2.0], FRAC_PI_2)
        .build()
        .unwrap();
    let d = Transform::builder("a", "b")
        .rpy(0.0, 0.0, FRAC_PI_2)
        .build()
        .unwrap();
    for t in [&a, &b, &c, &d] {
        assert!(close(t.apply_vector([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
    }
}

#[test]
fn rpy_matches_glam_zyx() {
    let (roll, pitch, yaw) = (0.3, -0.4, 1.2);
    let ours = matrix_of_rpy(roll, pitch, yaw);
    let glam = glam::DMat3::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll);
    for r in 0..3 {
        for c in 0..3 {
            assert!((ours[(r, c)] - glam.col(c)[r]).abs() < 1e-15);
        }
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let nan = Transform::builder("a", "b")
        .translation_m([f64::NAN, 0.0, 0.0])
        .build();
    assert!(matches!(
        nan,
        Err(TransformError::NonFinite {
            field: "translation",
            ..
        })
    ));
    let inf = Transform::builder("a", "b")
        .quat_xyzw([0.0, 0.0, f64::INFINITY, 1.0])
        .build();
    assert!(matches!(
        inf,
        Err(TransformError::NonFinite {
            field: "quaternion",
            ..
        })
    ));
    let zero = Transform::builder("a", "b").quat_xyzw([0.0; 4]).build();
    assert!(matches!(zero, Err(TransformError::ZeroRotation { .. })));
    let empty = Transform::builder("", "b").build();
    assert!(matches!(empty, Err(TransformError::Frame(_))));
    let same = Transform::builder("a", "/a").build();
    assert!(matches!(same, Err(TransformError::SameFrame { .. })));
    let singular = Transform::builder("a", "b")
        .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        .build();
    assert!(matches!(singular, Err(TransformError::Singular { .. })));
    let projective = Transform::builder("a", "b")
        .matrix4_row_major([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ])
        .build();
    assert!(matches!(projective, Err(TransformError::NotAffine { .. })));
}

#[test]
fn child_from_parent_input_is_inverted_at_the_border() {
    // camera_from_world: the world origin sits 2 m in front of the camera (its +z).
    let world_from_camera = Transform::builder("world", "camera")
        .translation_m([0.0, 0.0, 2.0])
        .direction(Direction::ChildFromParent)
        .build()
        .unwrap();
    assert_eq!(world_from_camera.into_frame().as_str(), "world");
    assert!(close(
        world_from_camera.apply_point([0.0, 0.0, 2.0]),
        [0.0, 0.0, 0.0]
    ));
}

#[test]
fn translation_is_converted_to_metres_once() {
    let t = Transform::builder("a", "b")
        .translation([120.75, 0.0, 0.0], LengthUnit::Millimeter)
        .build()
        .unwrap();
    assert_eq!(t.translation_given(), [120.75, 0.0, 0.0]);
    assert_eq!(t.translation_m().x, 0.12075);
    let inverse = t.inverse().unwrap();
    assert_eq!(inverse.unit(), LengthUnit::Millimeter);
    assert!(close(inverse.apply_point([0.12075, 0.0, 0.0]), [0.0; 3]));
}

#[test]
fn a_reflection_survives_construction_but_has_no_quaternion() {
    let mirrored = Transform::builder("a", "b")
        .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
        .build()
        .unwrap();
    assert_eq!(mirrored.linear().determinant(), -1.0);
    assert!(matches!(
        mirrored.rotation(),
        Err(TransformError::NotRigid { .. })
    ));
    assert_eq!(mirrored.inverse().unwrap().linear().determinant(), -1.0);
}

#[test]
fn compose_names_all_four_frames() {
    let a_from_b = Transform::builder("a", "b").build().unwrap();
    let c_from_d = Transform::builder("c", "d").build().unwrap();
    let error = a_from_b.compose(&c_from_d).unwrap_err();
    let text = error.to_string();
    for name in ["a_from_b", "c_from_d", "\"b\"", "\"c\""] {
        assert!(text.contains(name), "{text}");
    }
}

#[test]
fn points_use_translation_and_vectors_do_not() {
    let t = Transform::builder("a", "b")
        .translation_m([1.0, 2.0, 3.0])
        .build()
        .unwrap();
    assert_eq!(t.apply_point([0.0; 3]), [1.0, 2.0, 3.0]);
    assert_eq!(t.apply_vector([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]);
}

#[test]
fn nalgebra_and_glam_round_trip() {
    let t = Transform::builder("a", "b")
        .rpy(0.1, -0.7, 2.5)
        .translation_m([0.3, -1.0, 2.0])
        .build()
        .unwrap();
    let via_iso = Transform::builder("a", "b")
        .isometry(&t.to_isometry().unwrap())
        .build()
        .unwrap();
    let via_affine = Transform::builder("a", "b")
        .daffine3(&t.to_daffine3())
        .build()
        .unwrap();
    let via_mat4 = Transform::builder("a", "b")
        .dmat4(&t.to_dmat4())
        .build()
        .unwrap();
    let via_na_mat4 = Transform::builder("a", "b")
        .matrix4(&t.to_matrix4())
        .build()
        .unwrap();
    for other in [via_iso, via_affine, via_mat4, via_na_mat4] {
        assert!((other.to_matrix4() - t.to_matrix4()).norm() < 1e-12);
    }
}
