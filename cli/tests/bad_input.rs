//! Every kind of unusable input: one clear message naming the file (and the line and
//! column where the parser knows them) and exit status 2, with `--json` too.

mod common;

use common::{data, json, run};

/// (file under tests/data/bad, extra arguments, text the message must hold)
const CASES: &[(&str, &[&str], &str)] = &[
    (
        "malformed.yaml",
        &[],
        "malformed.yaml:5:10: unclosed bracket '['",
    ),
    (
        "malformed.json",
        &[],
        "malformed.json:2:0: EOF while parsing",
    ),
    (
        "unknown_field.yaml",
        &[],
        "unknown_field.yaml:5:5: unknown field `colour`, expected one of",
    ),
    (
        "missing_rotation.yaml",
        &[],
        "missing_rotation.yaml:3:5: edge base_link -> camera_link: no rotation: give exactly one of quat_xyzw",
    ),
    (
        "doubled_rotation.yaml",
        &[],
        "two rotations (quat_xyzw and rpy)",
    ),
    (
        "wrong_length.yaml",
        &[],
        "wrong_length.yaml:5:5: invalid length 3, expected an array of length 4",
    ),
    ("nan.yaml", &[], "rpy holds a value that is not finite"),
    (
        "infinity.yaml",
        &[],
        "translation holds a value that is not finite",
    ),
    (
        "unknown_unit.yaml",
        &[],
        "unknown_unit.yaml:5:11: unknown variant `km`, expected one of `m`, `cm`, `mm`, `in`, `ft`",
    ),
    (
        "unknown_convention.yaml",
        &[],
        "unknown variant `opencv`, expected one of `flu`, `optical`, `frd`, `enu`, `ned`",
    ),
    (
        "unknown_version.yaml",
        &[],
        "unknown_version.yaml:1:17: unknown schema_version 2; this frame-audit reads schema_version 1",
    ),
    (
        "cycle.yaml",
        &[],
        "cycle.yaml:3:5: edges[0] (a -> b): the edges close a cycle: b -> a -> c -> b",
    ),
    (
        "self_edge.yaml",
        &[],
        "self_edge.yaml:3:5: edges[0] (base_link -> base_link): the edge maps frame \"base_link\" to itself",
    ),
    (
        "two_parents.yaml",
        &[],
        "two_parents.yaml:4:5: edges[1] (tool0 -> camera_link): frame \"camera_link\" already has parent \"base_link\" (edges[0])",
    ),
    ("not_xml.urdf", &[], "not_xml.urdf:1:1: not a URDF (XML)"),
    (
        "undeclared_link.urdf",
        &[],
        "undeclared_link.urdf:3:3: joint j names link b, which is not declared",
    ),
];

#[test]
fn each_bad_file_is_one_clear_message_and_status_2() {
    for (file, extra, expected) in CASES {
        let path = data(&format!("bad/{file}"));
        for command in ["check", "tree"] {
            let mut args = vec![command, path.as_str()];
            args.extend_from_slice(extra);
            let out = run(&args);
            assert_eq!(
                out.status, 2,
                "{command} {file}: {}{}",
                out.stdout, out.stderr
            );
            assert!(
                out.stderr.contains(expected),
                "{command} {file}:\n{}\nwanted {expected:?}",
                out.stderr
            );
            assert_eq!(out.stderr.lines().count(), 1, "one message: {}", out.stderr);
            assert!(!out.stderr.contains("panicked"));
        }
        let mut args = vec![
            "lookup",
            path.as_str(),
            "--target",
            "a",
            "--source",
            "b",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert_eq!(out.status, 2, "{file}");
        let document = json(&out);
        assert_eq!(document["ok"], false);
        assert_eq!(document["error"]["kind"], "invalid_input");
        assert!(
            document["error"]["message"]
                .as_str()
                .unwrap()
                .contains(expected),
            "{document}"
        );
    }
}

#[test]
fn unknown_joints_and_bad_assignments_are_refused() {
    let arm = data("urdf/arm.urdf");
    let unknown = run(&["tree", &arm, "--joints", &data("bad/unknown_joint.yaml")]);
    assert_eq!(unknown.status, 2);
    assert!(
        unknown.stderr.contains(
            "unknown joint no_such_joint; the URDF's movable joints are: shoulder_pan_joint"
        ),
        "{}",
        unknown.stderr
    );
    let mimic = run(&["tree", &arm, "--joint", "right_finger_joint=0.01"]);
    assert_eq!(mimic.status, 2);
    assert!(
        mimic
            .stderr
            .contains("mimics left_finger_joint; set left_finger_joint instead"),
        "{}",
        mimic.stderr
    );
    let fixed = run(&["tree", &arm, "--joint", "tool0_joint=1"]);
    assert_eq!(fixed.status, 2);
    assert!(
        fixed.stderr.contains("joint tool0_joint is fixed"),
        "{}",
        fixed.stderr
    );
    let not_a_number = run(&["tree", &arm, "--joint", "elbow_joint=ninety"]);
    assert_eq!(not_a_number.status, 2);
    assert!(
        not_a_number.stderr.contains("is not a number"),
        "{}",
        not_a_number.stderr
    );
    let on_a_tree_file = run(&["tree", &data("robot.yaml"), "--joint", "elbow_joint=1"]);
    assert_eq!(on_a_tree_file.status, 2);
    assert!(on_a_tree_file.stderr.contains("apply to a URDF input only"));
}

#[test]
fn missing_file_unknown_extension_and_bad_flags() {
    let missing = run(&["tree", "/nonexistent/robot.yaml"]);
    assert_eq!(missing.status, 2);
    assert!(
        missing
            .stderr
            .contains("/nonexistent/robot.yaml: cannot read"),
        "{}",
        missing.stderr
    );
    let dir = tempfile::tempdir().unwrap();
    let odd = dir.path().join("robot.txt");
    std::fs::write(&odd, "schema_version: 1\nedges: []\n").unwrap();
    let unknown = run(&["tree", odd.to_str().unwrap()]);
    assert_eq!(unknown.status, 2);
    assert!(
        unknown.stderr.contains("unknown format \"txt\""),
        "{}",
        unknown.stderr
    );
    assert_eq!(
        run(&["tree", odd.to_str().unwrap(), "--format", "yaml"]).status,
        0
    );
    let bad_time = run(&[
        "lookup",
        &data("robot.yaml"),
        "--target",
        "map",
        "--source",
        "odom",
        "--at",
        "noon",
    ]);
    assert_eq!(bad_time.status, 2);
    assert!(
        bad_time
            .stderr
            .contains("expected `latest`, seconds (1.5) or nanoseconds"),
        "{}",
        bad_time.stderr
    );
    let bad_point = run(&[
        "trace",
        &data("robot.yaml"),
        "--target",
        "map",
        "--source",
        "odom",
        "--point",
        "1,2",
    ]);
    assert_eq!(bad_point.status, 2);
}

#[test]
fn random_bytes_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    // A small deterministic generator: the same bytes on every run.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for round in 0..40 {
        let bytes: Vec<u8> = (0..(round * 7 + 3))
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 24) as u8
            })
            .collect();
        for extension in ["yaml", "json", "urdf"] {
            let path = dir.path().join(format!("random.{extension}"));
            std::fs::write(&path, &bytes).unwrap();
            let out = run(&["check", path.to_str().unwrap()]);
            assert!(
                out.status == 0 || out.status == 2,
                "{extension} round {round}: {}",
                out.stderr
            );
            assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
        }
    }
}
