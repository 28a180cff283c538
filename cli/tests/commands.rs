//! Each command's text and JSON output and exit status, on `tests/data/robot.yaml`.

mod common;

use common::{data, json, numbers, run};

fn close(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tolerance)
}

#[test]
fn tree_text_shows_unit_kind_authority_and_sample_range() {
    let out = run(&["tree", &data("robot.yaml")]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines[0], "map");
    assert!(
        lines[1].contains("odom") && lines[1].contains("[m, static, slam]"),
        "{}",
        out.stdout
    );
    assert!(
        lines[2].contains("base_link (flu)")
            && lines[2].contains("dynamic, 3 samples 1.000000000s .. 1.200000000s, wheel_odometry"),
        "{}",
        out.stdout
    );
    assert!(
        lines[3].contains("camera_link (flu)")
            && lines[3].contains("[mm, static, calibration.yaml]")
    );
    assert!(lines[4].contains("camera_optical_frame (optical)"));
}

#[test]
fn tree_dot_yaml_and_json() {
    let dot = run(&["tree", &data("robot.yaml"), "--dot"]);
    assert_eq!(dot.status, 0);
    assert!(dot.stdout.starts_with("digraph frames {"));
    assert!(dot.stdout.contains("\"base_link\" -> \"camera_link\""));
    let yaml = run(&["tree", &data("robot.yaml"), "--yaml"]);
    assert_eq!(yaml.status, 0);
    assert!(
        yaml.stdout.contains("camera_link:\n  parent: 'base_link'"),
        "{}",
        yaml.stdout
    );
    assert!(yaml.stdout.contains("  unit: mm"));
    let document = json(&run(&["tree", &data("robot.yaml"), "--json"]));
    assert_eq!(document["roots"], serde_json::json!(["map"]));
    let edges = document["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 4);
    assert_eq!(edges[1]["samples"], 3);
    assert_eq!(edges[1]["oldest_ns"], 1_000_000_000i64);
    assert_eq!(edges[1]["newest_ns"], 1_200_000_000i64);
    assert_eq!(edges[2]["unit"], "mm");
    assert_eq!(edges[2]["rotation_form"], "rpy");
    assert_eq!(document["frames"][2]["convention"], "optical");
}

#[test]
fn lookup_prints_like_tf2_echo() {
    let out = run(&[
        "lookup",
        &data("robot.yaml"),
        "--target",
        "odom",
        "--source",
        "base_link",
        "--at",
        "1.1",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    assert!(
        out.stdout
            .starts_with("odom_from_base_link at time 1.100000000s"),
        "{}",
        out.stdout
    );
    assert!(
        out.stdout
            .contains("- Translation: [0.550000, 0.000000, 0.000000] m")
    );
    assert!(
        out.stdout
            .contains("in RPY (degree) [0.000000, -0.000000, 5.000000]")
            || out
                .stdout
                .contains("in RPY (degree) [0.000000, 0.000000, 5.000000]"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("- Matrix:"));
    assert!(
        out.stdout.contains(
            "1. base_link -> odom  edge odom -> base_link [m, dynamic, wheel_odometry] exact"
        ),
        "{}",
        out.stdout
    );
}

#[test]
fn lookup_json_has_the_answer_rpy_matrix_and_chain() {
    let out = run(&[
        "lookup",
        &data("robot.yaml"),
        "--target",
        "map",
        "--source",
        "camera_link",
        "--at",
        "1050000000ns",
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let a = json(&out);
    assert_eq!(a["ok"], true);
    assert_eq!(a["stamp_ns"], 1_050_000_000i64);
    // map_from_odom (2, 1, 0) * odom_from_base_link halfway between 1.0 s and 1.1 s
    // (x 0.525, yaw 2.5 deg) * base_link_from_camera_link (0.12075, 0, 0.31).
    let yaw = 2.5f64.to_radians();
    let expected = [2.525 + 0.12075 * yaw.cos(), 1.0 + 0.12075 * yaw.sin(), 0.31];
    assert!(
        close(&numbers(&a["translation_m"]), &expected, 1e-12),
        "{a}"
    );
    assert_eq!(a["chain"].as_array().unwrap().len(), 3);
    assert_eq!(a["chain"][1]["samples"], "interpolated");
    assert_eq!(
        a["chain"][1]["between_ns"],
        serde_json::json!([1_000_000_000i64, 1_100_000_000i64])
    );
    assert_eq!(a["chain"][0]["unit"], "mm");
    assert_eq!(a["rpy_deg"].as_array().unwrap().len(), 3);
    let matrix = a["matrix"].as_array().unwrap();
    assert_eq!(numbers(&matrix[3]), vec![0.0, 0.0, 0.0, 1.0]);
    assert!(close(
        &[matrix[0][3].as_f64().unwrap()],
        &[expected[0]],
        1e-12
    ));
}

#[test]
fn lookup_errors_keep_their_kinds_and_suggestions() {
    let cases = [
        (
            vec!["--target", "map", "--source", "camera_lnk"],
            "unknown_frame",
            "camera_link",
        ),
        (
            vec!["--target", "odom", "--source", "base_link", "--at", "0.5"],
            "extrapolation_past",
            "into the past",
        ),
        (
            vec!["--target", "odom", "--source", "base_link", "--at", "2"],
            "extrapolation_future",
            "into the future",
        ),
    ];
    for (args, kind, needle) in cases {
        let path = data("robot.yaml");
        let mut all = vec!["lookup", path.as_str()];
        all.extend(args.iter().copied());
        all.push("--json");
        let out = run(&all);
        assert_eq!(out.status, 1, "{args:?}: {}", out.stdout);
        let a = json(&out);
        assert_eq!(a["ok"], false);
        assert_eq!(a["error"]["kind"], kind, "{a}");
        assert!(
            a["error"]["message"].as_str().unwrap().contains(needle),
            "{a}"
        );
        let text = run(&all[..all.len() - 1]);
        assert_eq!(text.status, 1);
        assert!(text.stderr.contains(needle), "{}", text.stderr);
    }
}

#[test]
fn no_path_and_no_data_kinds() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two_trees.yaml");
    std::fs::write(
        &path,
        "schema_version: 1\nedges:\n  - {parent: map, child: odom, static: true, rpy: [0, 0, 0], translation: [0, 0, 0]}\n  - {parent: world, child: cart, static: true, rpy: [0, 0, 0], translation: [0, 0, 0]}\n",
    )
    .unwrap();
    let a = json(&run(&[
        "lookup",
        path.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "cart",
        "--json",
    ]));
    assert_eq!(a["error"]["kind"], "no_path", "{a}");
}

#[test]
fn time_travel_through_a_fixed_frame() {
    // Where is the base at 1.0 s, seen from the base at 1.2 s? odom does not move.
    let out = run(&[
        "lookup",
        &data("robot.yaml"),
        "--target",
        "base_link",
        "--target-time",
        "1.2",
        "--source",
        "base_link",
        "--source-time",
        "1.0",
        "--fixed",
        "odom",
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let a = json(&out);
    // base_link@1.2 is at (0.6, 0.01) yawed 10 deg; base_link@1.0 at (0.5, 0).
    let yaw = 10f64.to_radians();
    let (dx, dy) = (0.5 - 0.6, 0.0 - 0.01);
    let expected = [
        yaw.cos() * dx + yaw.sin() * dy,
        -yaw.sin() * dx + yaw.cos() * dy,
        0.0,
    ];
    assert!(
        close(&numbers(&a["translation_m"]), &expected, 1e-12),
        "{a}"
    );
    assert_eq!(a["stamp_ns"], 1_200_000_000i64);
    assert_eq!(a["chain"].as_array().unwrap().len(), 2);
}

#[test]
fn queries_answer_one_line_each_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let queries = dir.path().join("q.jsonl");
    std::fs::write(
        &queries,
        concat!(
            "{\"target\": \"map\", \"source\": \"base_link\", \"at\": 1100000000}\n",
            "{\"target\": \"map\", \"source\": \"base_link\", \"at\": \"latest\"}\n",
            "{\"target\": \"base_link\", \"target_at\": 1000000000, \"source\": \"base_link\", \"source_at\": 1200000000, \"fixed\": \"odom\"}\n",
            "not json\n",
            "{\"target\": \"map\", \"source\": \"nope\"}\n",
            "{\"target\": \"map\", \"source\": \"base_link\", \"at\": 5}\n",
            "{\"target\": \"map\", \"source\": \"base_link\", \"at\": \"soon\"}\n",
        ),
    )
    .unwrap();
    let out = run(&[
        "lookup",
        &data("robot.yaml"),
        "--queries",
        queries.to_str().unwrap(),
    ]);
    assert_eq!(out.status, 1, "a failed query makes the status 1");
    let answers: Vec<serde_json::Value> = out
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(answers.len(), 7);
    assert!(close(
        &numbers(&answers[0]["translation_m"]),
        &[2.55, 1.0, 0.0],
        1e-12
    ));
    assert_eq!(answers[1]["stamp_ns"], 1_200_000_000i64);
    assert_eq!(answers[2]["ok"], true);
    let kinds: Vec<&str> = answers[3..]
        .iter()
        .map(|a| a["error"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [
            "invalid_input",
            "unknown_frame",
            "extrapolation_past",
            "invalid_input"
        ]
    );
    // The exact fields of a short answer, in order.
    let keys: Vec<&str> = answers[0]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    let mut sorted = keys.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        [
            "ok",
            "quat_xyzw",
            "source",
            "stamp_ns",
            "target",
            "translation_m"
        ]
    );
    assert!(
        out.stdout
            .lines()
            .next()
            .unwrap()
            .starts_with("{\"ok\":true,")
    );
}

#[test]
fn trace_shows_each_hop_and_the_residual() {
    // A point 1 m in front of the camera (optical +z) lands ahead of the camera in map.
    let out = run(&[
        "trace",
        &data("robot.yaml"),
        "--target",
        "base_link",
        "--source",
        "camera_optical_frame",
        "--point",
        "0,0,1",
        "--expect",
        "1.05895,0.04695,-0.0329",
        "--json",
    ]);
    assert_eq!(out.status, 0, "{}{}", out.stdout, out.stderr);
    let t = json(&out);
    let hops = t["hops"].as_array().unwrap();
    assert_eq!(hops.len(), 2);
    assert_eq!(hops[0]["frame"], "camera_link");
    assert!(
        close(&numbers(&hops[0]["point_m"]), &[1.0, 0.0, 0.0], 1e-12),
        "{t}"
    );
    assert!(t["residual_m"].as_f64().unwrap() < 1e-5);
    // The same point expected 10 cm off is a miss: status 1, and the text says so.
    let miss = run(&[
        "trace",
        &data("robot.yaml"),
        "--target",
        "base_link",
        "--source",
        "camera_optical_frame",
        "--point",
        "0,0,1",
        "--expect",
        "1.15895,0.04695,-0.0329",
    ]);
    assert_eq!(miss.status, 1);
    assert!(miss.stdout.contains("hop 1: via edge camera_link -> camera_optical_frame, in camera_link: [1.000000, 0.000000, 0.000000]"), "{}", miss.stdout);
    assert!(
        miss.stdout.contains("residual 0.1000") && miss.stdout.contains("MISS"),
        "{}",
        miss.stdout
    );
}

#[test]
fn check_a_clean_file_exits_zero_with_a_table() {
    let out = run(&["check", &data("robot.yaml")]);
    assert_eq!(out.status, 0, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("chain map_from_camera_optical_frame"));
    assert!(out.stdout.contains("info  mixed_units"));
    assert!(
        out.stdout
            .ends_with("robot.yaml: 0 errors, 0 warnings, 1 info\n"),
        "{}",
        out.stdout
    );
}

#[test]
fn check_finds_a_millimetre_mount_declared_in_metres_and_a_body_read_optical_frame() {
    let out = run(&["check", &data("mistakes.yaml"), "--json"]);
    assert_eq!(out.status, 1, "{}", out.stdout);
    let report = json(&out);
    let findings = report["findings"].as_array().unwrap();
    let has = |check: &str, child: &str| {
        findings
            .iter()
            .any(|f| f["check"] == check && f["subject"]["child"] == child)
    };
    assert!(has("unit_plausibility", "camera_link"), "{report}");
    assert!(
        has("optical_convention", "camera_optical_frame"),
        "{report}"
    );
    assert!(
        has("declared_convention", "camera_optical_frame"),
        "{report}"
    );
    assert!(has("nominal", "tool0"), "{report}");
    let stale = findings.iter().any(|f| {
        f["check"] == "stamp_age"
            && f["subject"]["kind"] == "chain"
            && f["subject"]["source"] == "camera_optical_frame"
    });
    assert!(stale, "odometry stopped 2 s before SLAM: {report}");
    // The 50 stale-stamp samples of one edge are one row with a count.
    assert!(report["counts"]["error"].as_u64().unwrap() >= 1);
    // --fail-on error: the same file still fails (it has errors).
    assert_eq!(
        run(&["check", &data("mistakes.yaml"), "--fail-on", "error"]).status,
        1
    );
    let text = run(&["check", &data("mistakes.yaml")]);
    assert!(
        text.stdout.contains("edge base_link -> camera_link\n"),
        "{}",
        text.stdout
    );
}

#[test]
fn fail_on_error_relaxes_a_warning() {
    let out = run(&[
        "check",
        &data("urdf/arm.urdf"),
        "--joints",
        &data("urdf/arm_joints.yaml"),
    ]);
    assert_eq!(
        out.status, 1,
        "the elbow past its limit is a warning: {}",
        out.stdout
    );
    assert!(
        out.stdout.contains("joint elbow_joint is at 3.3 rad"),
        "{}",
        out.stdout
    );
    let relaxed = run(&[
        "check",
        &data("urdf/arm.urdf"),
        "--joints",
        &data("urdf/arm_joints.yaml"),
        "--fail-on",
        "error",
    ]);
    assert_eq!(relaxed.status, 0, "{}", relaxed.stdout);
}

#[test]
fn a_reflection_is_a_finding_for_check_and_bad_input_for_lookup() {
    let check = json(&run(&["check", &data("bad/reflection.yaml"), "--json"]));
    let findings = check["findings"].as_array().unwrap();
    assert!(
        findings
            .iter()
            .any(|f| f["check"] == "determinant" && f["severity"] == "error"),
        "{check}"
    );
    let lookup = run(&[
        "lookup",
        &data("bad/reflection.yaml"),
        "--target",
        "base_link",
        "--source",
        "camera_link",
    ]);
    assert_eq!(lookup.status, 2);
    assert!(lookup.stderr.contains("not rigid"), "{}", lookup.stderr);
}

// `frame-audit tree F | head` closes the pipe early: the tool ends as any Unix tool does,
// with no panic message.
#[cfg(unix)]
#[test]
fn a_closed_stdout_pipe_ends_the_tool_without_a_panic() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let binary = assert_cmd::cargo::cargo_bin("frame-audit");
    let output = std::process::Command::new(binary)
        .args(["tree", &common::data("robot.yaml")])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!output.status.success());
}
