//! A tree file's `uncertainty: {translation_mm, rotation_deg}` on an edge: read, kept,
//! written back (YAML and JSON), and refused when it is not a standard deviation, with
//! the file, the edge and the value named.
#![cfg(feature = "spec")]

use frame_audit::spec::{self, FileFormat, Uncertainty};

const ROBOT: &str = "schema_version: 1
edges:
  - parent: base_link
    child: camera_link
    static: true
    unit: mm
    rpy: [0.0, 0.35, 0.05]
    translation: [120.75, 0.0, 310.0]
    uncertainty: {translation_mm: 1.5, rotation_deg: 0.25}
  - parent: odom
    child: base_link
    uncertainty: {rotation_deg: 2.0}
    samples:
      - {stamp_ns: 1000000000, quat_xyzw: [0, 0, 0, 1], translation: [0.5, 0, 0]}
      - {stamp_ns: 2000000000, quat_xyzw: [0, 0, 0, 1], translation: [0.6, 0, 0]}
  - parent: map
    child: odom
    static: true
    rpy: [0, 0, 0]
    translation: [1, 0, 0]
";

#[test]
fn uncertainty_is_read_kept_and_written_back() {
    let file = spec::read_str("robot.yaml", ROBOT, FileFormat::Yaml).unwrap();
    assert_eq!(
        file.edges[0].uncertainty,
        Some(Uncertainty {
            translation_mm: 1.5,
            rotation_deg: 0.25
        })
    );
    // A field left out is zero.
    assert_eq!(
        file.edges[1].uncertainty,
        Some(Uncertainty {
            translation_mm: 0.0,
            rotation_deg: 2.0
        })
    );
    assert_eq!(file.edges[2].uncertainty, None);
    for format in [FileFormat::Yaml, FileFormat::Json] {
        let text = spec::to_string(&file, format).unwrap();
        assert_eq!(text.matches("uncertainty").count(), 2, "{text}");
        let back = spec::read_str("back", &text, format).unwrap();
        assert_eq!(back, file, "{format:?}:\n{text}");
    }
    // The tree itself is unchanged by it.
    let tree = spec::to_tree(&file, "robot.yaml").unwrap();
    assert!(
        tree.lookup(
            "map",
            "camera_link",
            frame_audit::Stamp::from_nanos(1_500_000_000)
        )
        .is_ok()
    );
}

#[test]
fn a_negative_or_non_finite_uncertainty_is_refused_naming_file_edge_and_value() {
    for (bad, shown) in [
        ("{translation_mm: -1.0}", "uncertainty.translation_mm is -1"),
        ("{rotation_deg: .nan}", "uncertainty.rotation_deg is NaN"),
        ("{rotation_deg: .inf}", "uncertainty.rotation_deg is inf"),
    ] {
        let text = ROBOT.replace("{translation_mm: 1.5, rotation_deg: 0.25}", bad);
        let error = spec::read_str("robot.yaml", &text, FileFormat::Yaml)
            .unwrap_err()
            .to_string();
        assert!(error.contains("robot.yaml"), "{error}");
        assert!(error.contains("base_link -> camera_link"), "{error}");
        assert!(error.contains(shown), "{error}");
    }
    let unknown = ROBOT.replace("rotation_deg: 0.25", "rotation_rad: 0.25");
    let error = spec::read_str("robot.yaml", &unknown, FileFormat::Yaml)
        .unwrap_err()
        .to_string();
    assert!(error.contains("rotation_rad"), "{error}");
}
