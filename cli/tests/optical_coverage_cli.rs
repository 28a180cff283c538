//! `check` says which optical frames the REP 103 optical check judged and which it did not,
//! and why (`"optical_frames"` in `--json`, a line in the human report); informational, so
//! a correct robot's exit status does not change.

mod common;

use common::{data, json, run};

const REAL_ROBOTS: [&str; 6] = [
    "ur5.urdf",
    "panda.urdf",
    "anymal_c.urdf",
    "talos_full_v2.urdf",
    "tiago.urdf",
    "pr2.urdf",
];

/// The links of a URDF whose names end in `_optical_frame` or `_optical`, read from its
/// text (not through frame-audit).
fn optical_links(urdf: &str) -> Vec<String> {
    let text = std::fs::read_to_string(urdf).unwrap();
    let mut names: Vec<String> = text
        .split("<link name=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .filter(|name| name.ends_with("_optical_frame") || name.ends_with("_optical"))
        .map(str::to_owned)
        .collect();
    names.sort();
    names
}

#[test]
fn every_optical_frame_of_the_real_robots_is_judged_and_none_skipped() {
    let mut judged_total = 0;
    for robot in REAL_ROBOTS {
        let urdf = data(&format!("urdf/real/{robot}"));
        let checked = run(&["check", "--json", &urdf]);
        assert_eq!(checked.status, 0, "{robot}: {}", checked.stderr);
        let document = json(&checked);
        let judged: Vec<String> = document["optical_frames"]["judged"]
            .as_array()
            .unwrap_or_else(|| panic!("{robot}: {document}"))
            .iter()
            .map(|v| v.as_str().unwrap().to_owned())
            .collect();
        assert_eq!(judged, optical_links(&urdf), "{robot}");
        assert_eq!(
            document["optical_frames"]["skipped"]
                .as_array()
                .unwrap()
                .len(),
            0,
            "{robot}: {document}"
        );
        judged_total += judged.len();
        let human = run(&["check", &urdf]).stdout;
        if !judged.is_empty() {
            let line = format!(
                "optical frames: {} judged against the REP 103 optical rotation, 0 not judged",
                judged.len()
            );
            assert!(human.contains(&line), "{robot}: {human}");
        }
    }
    // The six robots' 23 optical frames (the count), all judged now.
    assert_eq!(judged_total, 23);
}

#[test]
fn optical_frames_not_judged_are_named_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("optical-coverage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tree = dir.join("skipped.yaml");
    // REP 103 rotations everywhere: a correct robot, whose skipped frames are information.
    std::fs::write(
        &tree,
        "schema_version: 1\n\
         edges:\n\
         \x20 - {parent: base_link, child: camera_link, static: true, rpy: [0, 0, 0], translation: [0.1, 0, 0.3]}\n\
         \x20 - {parent: camera_link, child: camera_color_optical_frame, static: true, quat_xyzw: [-0.5, 0.5, -0.5, 0.5], translation: [0, 0, 0]}\n\
         \x20 - {parent: camera_color_optical_frame, child: camera_depth_optical_frame, static: true, rpy: [0, 0, 0], translation: [0.02, 0, 0]}\n\
         \x20 - {parent: base_link, child: camera_chin, static: true, rpy: [0, 0, 0], translation: [0.2, 0, 0.1]}\n\
         \x20 - {parent: camera_chin, child: camera_optical_chin, static: true, quat_xyzw: [-0.5, 0.5, -0.5, 0.5], translation: [0, 0, 0]}\n",
    )
    .unwrap();
    let path = tree.to_str().unwrap();
    let checked = run(&["check", "--json", path]);
    assert_eq!(checked.status, 0, "{} {}", checked.stdout, checked.stderr);
    let document = json(&checked);
    let optical = &document["optical_frames"];
    assert_eq!(
        optical["judged"],
        serde_json::json!(["camera_color_optical_frame"])
    );
    let skipped: Vec<(String, String, String)> = optical["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["frame"].as_str().unwrap().to_owned(),
                s["parent"].as_str().unwrap().to_owned(),
                s["reason"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    let expected = [
        (
            "camera_depth_optical_frame",
            "camera_color_optical_frame",
            "optical_parent",
        ),
        ("camera_optical_chin", "camera_chin", "unrecognised_name"),
    ];
    let expected: Vec<(String, String, String)> = expected
        .iter()
        .map(|(a, b, c)| ((*a).to_owned(), (*b).to_owned(), (*c).to_owned()))
        .collect();
    assert_eq!(skipped, expected);
    let human = run(&["check", path]).stdout;
    assert!(
        human.contains("1 judged against the REP 103 optical rotation, 2 not judged"),
        "{human}"
    );
    assert!(human.contains("not judged (optical_parent): camera_depth_optical_frame is under camera_color_optical_frame"), "{human}");
    std::fs::remove_dir_all(&dir).unwrap();
}
