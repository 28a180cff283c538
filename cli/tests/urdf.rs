//! Two URDFs (a mobile base with a pan-tilt camera, an arm with a mimic gripper) against
//! link poses computed by yourdfpy (`tests/data/urdf/make_reference.py`).

mod common;

use common::{data, numbers, run};
use serde_json::Value;

fn reference() -> Value {
    let text = std::fs::read_to_string(data("urdf/reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// `--queries` lines asking for `root_from_link` of every link of the reference.
fn compare(urdf: &str, case: &str) {
    let reference = reference();
    let expected = &reference[urdf][case];
    let root = expected["root"].as_str().unwrap();
    let links: Vec<(&String, &Value)> = expected["links"].as_object().unwrap().iter().collect();
    let dir = tempfile::tempdir().unwrap();
    let queries = dir.path().join("q.jsonl");
    let lines: Vec<String> = links
        .iter()
        .map(|(link, _)| format!("{{\"target\": \"{root}\", \"source\": \"{link}\"}}"))
        .collect();
    std::fs::write(&queries, lines.join("\n")).unwrap();
    let urdf_path = data(&format!("urdf/{urdf}"));
    let mut args = vec![
        "lookup",
        urdf_path.as_str(),
        "--queries",
        queries.to_str().unwrap(),
    ];
    let joints_file = expected["joints_file"]
        .as_str()
        .map(|f| data(&format!("urdf/{f}")));
    if let Some(file) = &joints_file {
        args.extend(["--joints", file.as_str()]);
    }
    let out = run(&args);
    assert_eq!(out.status, 0, "{}{}", out.stdout, out.stderr);
    let answers: Vec<Value> = out
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(answers.len(), links.len());
    for ((link, matrix), answer) in links.iter().zip(&answers) {
        let rows: Vec<Vec<f64>> = matrix.as_array().unwrap().iter().map(numbers).collect();
        let t = numbers(&answer["translation_m"]);
        for (axis, value) in t.iter().enumerate() {
            assert!(
                (value - rows[axis][3]).abs() < 1e-9,
                "{urdf} {case} {link}: {t:?} vs {rows:?}"
            );
        }
        // The rotation: compare the quaternion's matrix with yourdfpy's.
        let q = numbers(&answer["quat_xyzw"]);
        let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
        let r = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ];
        for row in 0..3 {
            for col in 0..3 {
                assert!(
                    (r[row][col] - rows[row][col]).abs() < 1e-9,
                    "{urdf} {case} {link}: R[{row}][{col}]"
                );
            }
        }
    }
}

#[test]
fn mobile_base_at_zero() {
    compare("mobile_base.urdf", "zero");
}

#[test]
fn mobile_base_with_wheels_pan_and_an_oblique_tilt() {
    compare("mobile_base.urdf", "given");
}

#[test]
fn arm_at_zero() {
    compare("arm.urdf", "zero");
}

#[test]
fn arm_with_a_mimic_finger_and_an_elbow_past_its_limit() {
    compare("arm.urdf", "given");
}

#[test]
fn joint_flags_win_over_the_file_and_a_link_may_share_a_joints_name() {
    let arm = data("urdf/arm.urdf");
    let joints = data("urdf/arm_joints.yaml");
    let out = run(&[
        "lookup",
        &arm,
        "--joints",
        &joints,
        "--joint",
        "left_finger_joint=0.03",
        "--target",
        "tool0",
        "--source",
        "right_finger",
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let answer: Value = serde_json::from_str(out.stdout.trim()).unwrap();
    // right finger: origin y -0.01, axis -y, value 0.03 + 0.002 (mimic offset).
    let t = numbers(&answer["translation_m"]);
    assert!((t[1] - (-0.01 - 0.032)).abs() < 1e-12, "{t:?}");
    let base = data("urdf/mobile_base.urdf");
    let tree = run(&["tree", &base, "--json"]);
    let document: Value = serde_json::from_str(tree.stdout.trim()).unwrap();
    let mount = document["edges"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["child"] == "camera_mount")
        .unwrap();
    assert_eq!(mount["parent"], "base_link");
    assert_eq!(mount["static"], true);
    let check = run(&["check", &base]);
    assert_eq!(
        check.status, 0,
        "a correct URDF has no warning: {}",
        check.stdout
    );
}

#[test]
fn movable_joints_keep_their_factors_as_provenance() {
    let out = run(&["tree", &data("urdf/arm.urdf"), "--json"]);
    let document: Value = serde_json::from_str(out.stdout.trim()).unwrap();
    let edges = document["edges"].as_array().unwrap();
    let moving: Vec<&Value> = edges.iter().filter(|e| e["static"] == false).collect();
    assert_eq!(moving.len(), 8);
    assert!(moving.iter().all(|e| e["composed_from"] == true));
    assert!(
        edges
            .iter()
            .filter(|e| e["static"] == true)
            .all(|e| e["rotation_form"] == "rpy")
    );
}
