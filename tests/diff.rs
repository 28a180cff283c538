//! `diff::trees` as a program would call it in its own tests: its URDF against the bag its
//! robot recorded (the pairs of `tests/diff/make_pairs.py`, made with yourdfpy and
//! rosbags), and every real robot's URDF against itself.

use std::path::{Path, PathBuf};

use frame_audit::bag::BagOptions;
use frame_audit::check::Severity;
use frame_audit::diff::{self, DiffOptions, DifferenceKind, EdgeKind, SideKind, TreeSide};
use frame_audit::spec::{self, JointValues, urdf};

fn data(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(relative)
}

fn urdf_side(path: &Path) -> TreeSide {
    let robot = urdf::read_urdf_path(path, &JointValues::default()).unwrap();
    let tree = spec::to_tree(&robot.file, &path.display().to_string()).unwrap();
    TreeSide::from_tree(&tree, SideKind::Urdf, None)
}

fn bag_side(name: &str) -> TreeSide {
    diff::read_bag(&data(name), None, &BagOptions::default())
        .unwrap()
        .0
}

fn expected() -> serde_json::Value {
    let text = std::fs::read_to_string(data("diff/expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn a_bag_side_holds_the_static_values_and_the_dynamic_timing() {
    let bag = bag_side("diff/robot.mcap");
    assert_eq!(bag.kind, SideKind::Bag);
    let laser = &bag.edges["laser"];
    assert_eq!(laser.kind, EdgeKind::Static);
    assert_eq!(laser.value.unwrap().translation_m, [0.2, 0.0, 0.15]);
    assert_eq!(laser.static_changes, 0);
    assert_eq!(laser.authority.as_deref(), Some("/tf_static"));
    assert_eq!(laser.unit, None);
    let odom = &bag.edges["base_link"];
    let want = &expected()["slowed"];
    assert!((odom.rate_hz.unwrap() - want["left_rate_hz"].as_f64().unwrap()).abs() < 1e-6);
    assert!((odom.delay_mean_s.unwrap() - 0.002).abs() < 1e-9);
    // 0.1 m/s at 50 Hz for 2 s: x from 0 to 0.198 m (the last sample at 1.98 s).
    let range = odom.translation_range_m.unwrap();
    assert!(
        range[0][0].abs() < 1e-12 && (range[1][0] - 0.198).abs() < 1e-9,
        "{range:?}"
    );
    assert_eq!(odom.value, None, "no time was asked");
}

#[test]
fn the_urdf_agrees_with_its_bag_and_a_moved_joint_does_not() {
    let bag = bag_side("diff/robot.mcap");
    let options = DiffOptions::default();
    let agreeing = diff::trees(&urdf_side(&data("diff/robot.urdf")), &bag, &options);
    assert!(
        agreeing.iter().all(|d| d.severity == Severity::Info),
        "{agreeing:#?}"
    );
    let off = diff::trees(
        &urdf_side(&data("diff/robot_laser_off.urdf")),
        &bag,
        &options,
    );
    let first = &off[0];
    assert_eq!(first.kind, DifferenceKind::StaticChanged);
    assert_eq!(first.child, "laser");
    let want = expected()["laser_off"]["translation_mm"].as_f64().unwrap();
    assert!((first.translation_mm.unwrap() - want).abs() < 1e-6);
    assert!(off[1..].iter().all(|d| d.severity == Severity::Info));
}

#[test]
fn every_real_robot_equals_itself() {
    // A correct robot gets no line: each real URDF (hundreds of joints for talos) read
    // twice, so no name is taken for a rename of another and no value is off by rounding.
    let dir = data("urdf/real");
    let mut read = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "urdf") {
            continue;
        }
        let left = urdf_side(&path);
        let right = urdf_side(&path);
        assert!(left.edges.len() > 5, "{}", path.display());
        let differences = diff::trees(&left, &right, &DiffOptions::default());
        assert!(
            differences.is_empty(),
            "{}: {differences:#?}",
            path.display()
        );
        read += 1;
    }
    assert!(read >= 5);
}

#[test]
fn a_static_edge_republished_twice_keeps_both_changes_with_their_log_times() {
    let bag = bag_side("diff/robot_laser_republished.mcap");
    let laser = &bag.edges["laser"];
    assert_eq!(laser.kind, EdgeKind::Static);
    assert_eq!(laser.static_changes, 2);
    assert_eq!(laser.static_history_dropped, 0);
    // The first value and the two changes, as the script published them.
    let want = expected()["laser_republished"].as_array().unwrap().clone();
    assert_eq!(laser.static_history.len(), want.len());
    for (kept, want) in laser.static_history.iter().zip(&want) {
        assert_eq!(
            kept.log_time_ns,
            want["log_time_ns"].as_i64().unwrap(),
            "{kept:?}"
        );
        for axis in 0..3 {
            let w = want["translation_m"][axis].as_f64().unwrap();
            assert!(
                (kept.value.translation_m[axis] - w).abs() < 1e-12,
                "{kept:?}"
            );
        }
    }
    assert_eq!(laser.value, Some(laser.static_history[2].value));
    // The bag it was copied from never changed its laser: no history.
    let nominal = bag_side("diff/robot.mcap");
    assert!(nominal.edges["laser"].static_history.is_empty());
    // Against it, the last value is 10 mm off, and the right side's value carries the
    // history into the difference (and so into the JSON).
    let differences = diff::trees(&nominal, &bag, &DiffOptions::default());
    assert_eq!(differences.len(), 1, "{differences:#?}");
    let moved = &differences[0];
    assert_eq!(moved.kind, DifferenceKind::StaticChanged);
    assert!((moved.translation_mm.unwrap() - 10.0).abs() < 1e-6);
    match (&moved.left, &moved.right) {
        (Some(diff::SideValue::Edge(left)), Some(diff::SideValue::Edge(right))) => {
            assert!(left.static_history.is_empty());
            assert_eq!(right.static_history, laser.static_history);
            assert_eq!(right.static_changes, 2);
        }
        other => panic!("{other:?}"),
    }
}
