//! The diff on trees built in code.

use super::*;
use crate::LengthUnit;
use crate::check::Severity;
use crate::tree::Pose;

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose {
        translation_m: [x, y, z],
        ..Pose::IDENTITY
    }
}

fn turned_about_z(pose: Pose, deg: f64) -> Pose {
    let half = deg.to_radians() / 2.0;
    Pose {
        rotation_xyzw: [0.0, 0.0, half.sin(), half.cos()],
        ..pose
    }
}

/// map -> odom -> base_link -> {camera_link -> camera_color_optical_frame, laser}.
fn robot(kind: SideKind) -> TreeSide {
    let mut side = TreeSide::new(kind);
    let mut odom = SideEdge::moving("odom", "base_link");
    odom.rate_hz = Some(50.0);
    odom.delay_mean_s = Some(0.002);
    odom.max_gap_s = Some(0.02);
    side.push(SideEdge::fixed("map", "odom", Pose::IDENTITY));
    side.push(odom);
    side.push(SideEdge::fixed(
        "base_link",
        "camera_link",
        at(0.1, 0.0, 0.3),
    ));
    side.push(SideEdge::fixed(
        "camera_link",
        "camera_color_optical_frame",
        Pose {
            rotation_xyzw: [-0.5, 0.5, -0.5, 0.5],
            translation_m: [0.0; 3],
        },
    ));
    side.push(SideEdge::fixed("base_link", "laser", at(0.2, 0.0, 0.1)));
    side
}

fn kinds(differences: &[Difference]) -> Vec<(DifferenceKind, &str)> {
    differences
        .iter()
        .map(|d| (d.kind, d.child.as_str()))
        .collect()
}

#[test]
fn the_same_tree_has_no_difference() {
    let left = robot(SideKind::TreeFile);
    assert!(trees(&left, &left.clone(), &DiffOptions::default()).is_empty());
}

#[test]
fn a_recalibrated_camera_is_a_static_change_with_its_numbers() {
    let left = robot(SideKind::TreeFile);
    let mut right = left.clone();
    let moved = turned_about_z(at(0.1, 0.003, 0.3), 0.5);
    right.edges.get_mut("camera_link").unwrap().value = Some(moved);
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [(DifferenceKind::StaticChanged, "camera_link")]
    );
    let d = &differences[0];
    assert!((d.translation_mm.unwrap() - 3.0).abs() < 1e-9);
    assert!((d.rotation_deg.unwrap() - 0.5).abs() < 1e-9);
    let axis = d.rotation_axis.unwrap();
    assert!((axis[2] - 1.0).abs() < 1e-9, "{axis:?}");
    assert_eq!(d.parent, "base_link");
    assert!(matches!(&d.left, Some(SideValue::Edge(e)) if e.translation_m == [0.1, 0.0, 0.3]));
}

#[test]
fn nothing_inside_the_tolerances_is_a_difference() {
    let left = robot(SideKind::TreeFile);
    let mut right = left.clone();
    let close = turned_about_z(at(0.1, 0.0009, 0.3), 0.09);
    right.edges.get_mut("camera_link").unwrap().value = Some(close);
    right.edges.get_mut("base_link").unwrap().rate_hz = Some(40.0); // x1.25 < 1.5
    assert!(trees(&left, &right, &DiffOptions::default()).is_empty());
    let tight = DiffOptions {
        tolerance_mm: 0.5,
        ..DiffOptions::default()
    };
    assert_eq!(
        kinds(&trees(&left, &right, &tight)),
        [(DifferenceKind::StaticChanged, "camera_link")]
    );
}

fn rename(side: &mut TreeSide, from: &str, to: &str) {
    let mut edge = side.edges.remove(from).unwrap();
    edge.child = to.to_owned();
    for other in side.edges.values_mut() {
        if other.parent == from {
            other.parent = to.to_owned();
        }
    }
    side.push(edge);
}

#[test]
fn a_renamed_optical_frame_is_one_rename_not_a_removal_and_an_addition() {
    let left = robot(SideKind::Bag);
    let mut right = left.clone();
    rename(
        &mut right,
        "camera_color_optical_frame",
        "camera_colour_optical_frame",
    );
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [(DifferenceKind::Renamed, "camera_color_optical_frame")]
    );
    assert_eq!(
        differences[0].right,
        Some(SideValue::Text("camera_colour_optical_frame".into()))
    );
}

#[test]
fn a_renamed_frame_with_another_value_is_removed_and_added() {
    let left = robot(SideKind::Bag);
    let mut right = left.clone();
    rename(
        &mut right,
        "camera_color_optical_frame",
        "camera_colour_optical_frame",
    );
    right
        .edges
        .get_mut("camera_colour_optical_frame")
        .unwrap()
        .value = Some(Pose::IDENTITY);
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [
            (DifferenceKind::FrameRemoved, "camera_color_optical_frame"),
            (DifferenceKind::FrameAdded, "camera_colour_optical_frame"),
        ]
    );
}

#[test]
fn a_slash_or_a_namespace_on_a_middle_frame_renames_it_and_not_its_children() {
    let left = robot(SideKind::Bag);
    for new_name in ["/camera_link", "robot1/camera_link"] {
        let mut right = left.clone();
        rename(&mut right, "camera_link", new_name);
        let differences = trees(&left, &right, &DiffOptions::default());
        assert_eq!(
            kinds(&differences),
            [(DifferenceKind::Renamed, "camera_link")],
            "{new_name}"
        );
    }
    let mut right = left.clone();
    let mut map = right.edges.remove("odom").unwrap();
    map.parent = "/map".into();
    right.push(map);
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(kinds(&differences), [(DifferenceKind::Renamed, "map")]);
    assert_eq!(differences[0].parent, "");
}

#[test]
fn a_reparent_on_a_shared_path_ranks_before_a_small_move() {
    let left = robot(SideKind::TreeFile);
    let mut right = left.clone();
    // The laser now hangs from the camera; the camera moved 2 mm.
    right.edges.get_mut("laser").unwrap().parent = "camera_link".into();
    right.edges.get_mut("camera_link").unwrap().value = Some(at(0.102, 0.0, 0.3));
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [
            (DifferenceKind::Reparented, "laser"),
            (DifferenceKind::StaticChanged, "camera_link"),
        ]
    );
    let reparent = &differences[0];
    assert_eq!(reparent.left, Some(SideValue::Text("base_link".into())));
    assert_eq!(reparent.right, Some(SideValue::Text("camera_link".into())));
    assert!(reparent.on_shared_path);
    assert_eq!(reparent.severity, Severity::Error);
    assert_eq!(differences[1].severity, Severity::Warn);
}

#[test]
fn a_removed_edge_is_on_a_shared_path_when_it_joins_frames_both_sides_name() {
    let left = robot(SideKind::TreeFile);
    let mut right = left.clone();
    // camera_link loses its parent but keeps its child: base_link and the optical frame
    // are on both sides, and no lookup joins them on the right.
    right.edges.remove("camera_link");
    right.edges.remove("laser");
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [
            (DifferenceKind::EdgeRemoved, "camera_link"),
            (DifferenceKind::FrameRemoved, "laser"),
        ]
    );
    assert!(differences[0].on_shared_path);
    assert_eq!(differences[0].severity, Severity::Error);
    // A removed leaf joins nothing both sides name.
    assert!(!differences[1].on_shared_path);
}

#[test]
fn a_slowed_publisher_is_a_rate_change_and_its_gaps() {
    let left = robot(SideKind::Bag);
    let mut right = left.clone();
    let odom = right.edges.get_mut("base_link").unwrap();
    odom.rate_hz = Some(20.0);
    odom.max_gap_s = Some(0.05);
    odom.delay_mean_s = Some(0.0025); // 0.5 ms more: under the 1 ms floor
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [
            (DifferenceKind::RateChanged, "base_link"),
            (DifferenceKind::GapsChanged, "base_link"),
        ]
    );
    let rate = differences
        .iter()
        .find(|d| d.kind == DifferenceKind::RateChanged)
        .unwrap();
    assert_eq!(rate.left, Some(SideValue::Number(50.0)));
    assert_eq!(rate.right, Some(SideValue::Number(20.0)));
    assert_eq!(rate.unit, Some("Hz"));
}

#[test]
fn kind_unit_and_authority_changes() {
    let mut left = robot(SideKind::TreeFile);
    left.edges.get_mut("laser").unwrap().unit = Some(LengthUnit::Meter);
    left.edges.get_mut("laser").unwrap().authority = Some("calib.yaml".into());
    let mut right = left.clone();
    right.edges.get_mut("laser").unwrap().unit = Some(LengthUnit::Millimeter);
    right.edges.get_mut("laser").unwrap().authority = Some("calib_v2.yaml".into());
    right.edges.get_mut("camera_link").unwrap().kind = EdgeKind::Dynamic;
    let differences = trees(&left, &right, &DiffOptions::default());
    assert_eq!(
        kinds(&differences),
        [
            (DifferenceKind::KindChanged, "camera_link"),
            (DifferenceKind::UnitChanged, "laser"),
            (DifferenceKind::AuthorityChanged, "laser"),
        ]
    );
    // A bag's authority is a topic, a tree file's a file: not comparable.
    right.kind = SideKind::Bag;
    assert!(
        !trees(&left, &right, &DiffOptions::default())
            .iter()
            .any(|d| d.kind == DifferenceKind::AuthorityChanged)
    );
}

#[test]
fn against_a_bag_the_frames_drivers_add_are_informational() {
    let mut urdf = TreeSide::new(SideKind::Urdf);
    urdf.push(SideEdge::fixed(
        "base_link",
        "camera_link",
        at(0.1, 0.0, 0.3),
    ));
    urdf.push(SideEdge::fixed("base_link", "laser", at(0.2, 0.0, 0.1)));
    urdf.push(SideEdge::fixed("base_link", "imu_link", Pose::IDENTITY));
    let bag = robot(SideKind::Bag);
    let differences = trees(&urdf, &bag, &DiffOptions::default());
    // The URDF's imu nobody published is a warning; odometry (map -> odom -> base_link)
    // and the optical frame are the drivers' and only worth knowing.
    assert_eq!(
        kinds(&differences),
        [
            (DifferenceKind::FrameRemoved, "imu_link"),
            (DifferenceKind::EdgeAdded, "base_link"),
            (DifferenceKind::FrameAdded, "camera_color_optical_frame"),
            (DifferenceKind::FrameAdded, "map"),
            (DifferenceKind::FrameAdded, "odom"),
        ]
    );
    assert_eq!(differences[0].severity, Severity::Warn);
    assert!(
        differences[1..]
            .iter()
            .all(|d| d.severity == Severity::Info)
    );
}
