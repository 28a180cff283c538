//! The tree file format: reading, writing, errors that name the place, and a tree that
//! goes to a file and back bit for bit.

use frame_audit::spec::{self, FileFormat, Rotation, SpecError, TreeFile};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{LengthUnit, Stamp, Transform};
use proptest::prelude::*;

fn yaml(text: &str) -> Result<TreeFile, SpecError> {
    spec::read_str("t.yaml", text, FileFormat::Yaml)
}

fn edge(body: &str) -> String {
    format!("schema_version: 1\nedges:\n  - parent: a\n    child: b\n{body}")
}

fn error_text(text: &str) -> String {
    yaml(text)
        .expect_err("the file must be refused")
        .to_string()
}

#[test]
fn the_issue_example_reads_and_keeps_every_form() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robot.yaml");
    let file = spec::read_path(std::path::Path::new(path)).unwrap();
    assert_eq!(file.frames.len(), 3);
    assert_eq!(file.edges.len(), 4);
    let camera = &file.edges[2];
    assert_eq!(camera.unit, LengthUnit::Millimeter);
    assert!(camera.is_static);
    assert_eq!(
        camera.samples[0].pose.rotation,
        Rotation::Rpy([0.0, 0.35, 0.05])
    );
    let odom = &file.edges[1];
    assert!(!odom.is_static);
    assert_eq!(odom.samples[1].stamp, Stamp::from_nanos(1_100_000_000));
    assert_eq!(
        odom.samples[1].pose.rotation,
        Rotation::RpyDeg([0.0, 0.0, 5.0])
    );
    let tree = spec::to_tree(&file, path).unwrap();
    let map_from_camera = tree
        .lookup("map", "camera_link", Stamp::from_nanos(1_000_000_000))
        .unwrap();
    let origin = map_from_camera.apply_point([0.0; 3]);
    assert!((origin[0] - 2.62075).abs() < 1e-12 && (origin[2] - 0.31).abs() < 1e-12);
}

#[test]
fn each_bad_input_names_the_place_and_what_was_expected() {
    let cases = [
        (
            "schema_version: 2\nedges: []\n",
            "t.yaml:1:17: unknown schema_version 2",
        ),
        (
            &edge("    rpy: [0, 0]\n    translation: [0, 0, 0]\n"),
            "t.yaml:5:",
        ),
        (
            &edge("    rpy: [0, 0, 0]\n    quat_xyzw: [0, 0, 0, 1]\n    translation: [0, 0, 0]\n"),
            "two rotations",
        ),
        (&edge("    translation: [0, 0, 0]\n"), "no rotation"),
        (&edge("    rpy: [0, 0, 0]\n"), "missing translation"),
        (
            &edge("    colour: red\n    rpy: [0, 0, 0]\n    translation: [0, 0, 0]\n"),
            "t.yaml:5:5: unknown field `colour`",
        ),
        (
            &edge("    unit: km\n    rpy: [0, 0, 0]\n    translation: [0, 0, 0]\n"),
            "unknown variant `km`",
        ),
        (
            &edge("    rpy: [0, .nan, 0]\n    translation: [0, 0, 0]\n"),
            "not finite",
        ),
        (
            &edge("    rpy: [0, 0, 0]\n    translation: [.inf, 0, 0]\n"),
            "not finite",
        ),
        (
            &edge("    matrix: [[1, 0], [0, 1]]\n    translation: [0, 0, 0]\n"),
            "expected 3 rows of 3 or 4 rows of 4",
        ),
        (
            &edge("    static: true\n    samples: []\n"),
            "static and has samples",
        ),
        (&edge("    samples: []\n"), "empty samples"),
        (
            &edge(
                "    stamp: 1.0\n    stamp_ns: 5\n    rpy: [0, 0, 0]\n    translation: [0, 0, 0]\n",
            ),
            "both stamp_ns and stamp",
        ),
        (
            "schema_version: 1\nframes: [{name: a, convention: nwu}]\n",
            "unknown variant `nwu`",
        ),
        (
            "schema_version: 1\nedges:\n  - {parent: a, child: a, rpy: [0, 0, 0], translation: [0, 0, 0]}\n",
            "t.yaml:3:5: edges[0] (a -> a)",
        ),
        (
            "schema_version: 1\nedges:\n  - {parent: a, child: b, rpy: [0, 0, 0], translation: [0, 0, 0]}\n  - {parent: c, child: b, rpy: [0, 0, 0], translation: [0, 0, 0]}\n",
            "t.yaml:4:5: edges[1] (c -> b): frame \"b\" already has parent \"a\"",
        ),
        (
            "schema_version: 1\nedges:\n  - {parent: a, child: b, rpy: [0, 0, 0], translation: [0, 0, 0]}\n  - {parent: b, child: a, rpy: [0, 0, 0], translation: [0, 0, 0]}\n",
            "cycle",
        ),
        ("edges: []\n", "missing field `schema_version`"),
        ("schema_version: 1\nedges: [\n", "t.yaml:2:"),
    ];
    for (text, expected) in cases {
        let message = error_text(text);
        assert!(
            message.contains(expected),
            "{text:?}\n gave {message:?}\n wanted {expected:?}"
        );
    }
}

#[test]
fn json_errors_name_line_and_column() {
    let text = "{\"schema_version\": 1,\n \"edges\": [{\"parent\": \"a\", \"child\": \"b\", \"rpy\": [0, 0], \"translation\": [0, 0, 0]}]}";
    let message = spec::read_str("t.json", text, FileFormat::Json)
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("t.json:2:"), "{message}");
    assert!(message.contains("invalid length 2"), "{message}");
}

#[test]
fn a_non_rigid_matrix_is_refused_by_the_tree_but_kept_by_the_file() {
    let text = edge("    matrix: [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n    translation: [0, 0, 0]\n");
    let file = yaml(&text).unwrap();
    let transform = file.edges[0].transform(&file.edges[0].samples[0]).unwrap();
    assert!(transform.linear().determinant() < 0.0);
    let error = spec::to_tree(&file, "t.yaml").unwrap_err().to_string();
    assert!(error.contains("edges[0] (a -> b)"), "{error}");
}

#[test]
fn a_dynamic_edge_may_hold_one_inline_value() {
    let file = yaml(&edge(
        "    stamp: 2.5\n    quat_wxyz: [1, 0, 0, 0]\n    translation: [1, 2, 3]\n",
    ))
    .unwrap();
    assert_eq!(file.edges[0].samples.len(), 1);
    let tree = spec::to_tree(&file, "t.yaml").unwrap();
    assert_eq!(
        tree.latest_common_time("a", "b").unwrap(),
        Stamp::from_secs_f64(2.5).unwrap()
    );
}

#[test]
fn a_long_recording_keeps_every_sample() {
    // 60 s of samples: wider than tf2's 10 s window, which would drop the first 50 s.
    let mut text = edge("    samples:\n");
    for s in 0..=60 {
        text.push_str(&format!(
            "      - {{stamp: {s}, rpy: [0, 0, 0], translation: [{s}, 0, 0]}}\n"
        ));
    }
    let tree = spec::to_tree(&yaml(&text).unwrap(), "t.yaml").unwrap();
    let early = tree
        .lookup("a", "b", Stamp::from_secs_f64(0.5).unwrap())
        .unwrap();
    assert!((early.apply_point([0.0; 3])[0] - 0.5).abs() < 1e-12);
}

fn round_trip(tree: &FrameTree, format: FileFormat) -> FrameTree {
    let text = spec::to_string(&spec::from_tree(tree), format).unwrap();
    let file = spec::read_str("rt", &text, format).unwrap();
    spec::to_tree(&file, "rt").unwrap()
}

fn unit_strategy() -> impl Strategy<Value = LengthUnit> {
    prop::sample::select(LengthUnit::ALL.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn a_tree_goes_to_a_file_and_back_bit_for_bit(
        unit in unit_strategy(),
        mount in prop::array::uniform3(-2000.0f64..2000.0),
        rpy in prop::array::uniform3(-3.0f64..3.0),
        walk in prop::collection::vec((prop::array::uniform3(-50.0f64..50.0), -3.0f64..3.0, 1i64..50_000_000), 1..20),
    ) {
        let tree = FrameTree::new();
        tree.set_static_transform(
            &Transform::builder("base_link", "camera_link")
                .rpy(rpy[0], rpy[1], rpy[2])
                .translation(mount, unit)
                .authority("calibration")
                .build()
                .unwrap(),
        ).unwrap();
        let mut stamp_ns = 1_700_000_000_000_000_000i64;
        for (xyz, yaw, step_ns) in &walk {
            stamp_ns += step_ns;
            tree.set_transform(
                &Transform::builder("odom", "base_link")
                    .rpy(0.0, 0.0, *yaw)
                    .translation(*xyz, unit)
                    .stamp(Stamp::from_nanos(stamp_ns))
                    .authority("odometry")
                    .build()
                    .unwrap(),
            ).unwrap();
        }
        for format in [FileFormat::Yaml, FileFormat::Json] {
            let back = round_trip(&tree, format);
            prop_assert_eq!(back.export_edges(), tree.export_edges());
            prop_assert_eq!(back.edges(), tree.edges().into_iter().map(|mut e| {
                // Lifetime counters start afresh in a new tree; everything else must match.
                e.inserted = e.buffered as u64;
                e.first = e.oldest;
                e
            }).collect::<Vec<_>>());
        }
        let latest = tree.lookup("odom", "camera_link", LookupTime::Latest).unwrap();
        let again = round_trip(&tree, FileFormat::Yaml).lookup("odom", "camera_link", LookupTime::Latest).unwrap();
        prop_assert_eq!(latest, again);
    }
}

/// A two-joint URDF: `elbow` is limited to [lower, upper], `finger` mimics it.
fn limited_arm(lower: f64, upper: f64) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"/><link name="forearm"/><link name="finger"/>
  <joint name="elbow" type="revolute">
    <parent link="base"/><child link="forearm"/><axis xyz="0 0 1"/>
    <limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/>
  </joint>
  <joint name="finger" type="revolute">
    <parent link="forearm"/><child link="finger"/><axis xyz="0 0 1"/>
    <mimic joint="elbow" multiplier="2" offset="0"/>
    <limit lower="-10" upper="10" effort="1" velocity="1"/>
  </joint>
</robot>"#
    )
}

fn read_arm(lower: f64, upper: f64, given: &[&str]) -> Result<spec::urdf::UrdfTree, SpecError> {
    let mut values = spec::JointValues::default();
    for assignment in given {
        values.set_assignment(assignment)?;
    }
    spec::urdf::read_urdf_str("arm.urdf", &limited_arm(lower, upper), &values)
}

#[test]
fn a_joint_nobody_set_sits_at_the_limit_nearest_zero_with_a_note() {
    let robot = read_arm(-3.0718, -0.0698, &[]).unwrap();
    assert_eq!(robot.joints[0].value, -0.0698);
    // The mimic follows the default master.
    assert!((robot.joints[1].value - 2.0 * -0.0698).abs() < 1e-15);
    assert_eq!(robot.findings.len(), 1, "{:?}", robot.findings);
    assert_eq!(robot.findings[0].check, "joint_default");
    assert_eq!(
        robot.findings[0].severity,
        frame_audit::check::Severity::Info
    );
    // Zero within the limits: zero, and nothing to say.
    let straight = read_arm(-1.0, 1.0, &[]).unwrap();
    assert_eq!(straight.joints[0].value, 0.0);
    assert!(straight.findings.is_empty(), "{:?}", straight.findings);
    let above = read_arm(0.5, 2.0, &[]).unwrap();
    assert_eq!(above.joints[0].value, 0.5);
}

#[test]
fn only_values_the_user_gave_are_warned_about() {
    let past = read_arm(-3.0718, -0.0698, &["elbow=0"]).unwrap();
    assert_eq!(past.joints[0].value, 0.0, "a given value is used as given");
    assert_eq!(past.findings.len(), 1, "{:?}", past.findings);
    assert_eq!(past.findings[0].check, "joint_limit");
    assert_eq!(
        past.findings[0].severity,
        frame_audit::check::Severity::Warn
    );
    assert!(past.findings[0].message.contains("given by --joint"));
    let degrees = read_arm(-1.7, 1.7, &["elbow=90"]).unwrap();
    let checks: Vec<&str> = degrees.findings.iter().map(|f| f.check).collect();
    // The elbow's degrees once; the finger it drives to 180 rad is past its own limits.
    assert_eq!(
        checks,
        ["degrees_as_radians", "joint_limit"],
        "{:?}",
        degrees.findings
    );
    assert!(degrees.findings[0].message.contains("90 rad"));
    assert!(degrees.findings[1].message.contains("it mimics elbow"));
    let inside = read_arm(-1.7, 1.7, &["elbow=1.5"]).unwrap();
    assert!(inside.findings.is_empty(), "{:?}", inside.findings);
}

#[test]
fn an_rpy_in_degrees_is_a_file_finding() {
    let one_edge = |rpy: &str| {
        yaml(&format!(
            "schema_version: 1\nedges:\n  - {{parent: base_link, child: camera, static: true, \
             rpy: {rpy}, translation: [0.1, 0, 0.3]}}\n"
        ))
        .unwrap()
    };
    let file = one_edge("[0, 15, 0]");
    let findings = spec::degrees_as_radians_findings(&file, "robot.yaml");
    assert_eq!(findings.len(), 1);
    assert_eq!(findings[0].child.as_deref(), Some("camera"));
    assert_eq!(findings[0].measured, 15.0);
    for correct in [
        "[1.5708, 0, 0]",
        "[0, 0, 3.14159]",
        "[0, 0, 0]",
        "[0, 0, 1]",
    ] {
        assert!(
            spec::degrees_as_radians_findings(&one_edge(correct), "robot.yaml").is_empty(),
            "{correct}"
        );
    }
}
