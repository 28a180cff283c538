//! `frame-audit diff A B` on the pairs `tests/diff/make_pairs.py` made with independent
//! tooling (yourdfpy for the URDF poses, rosbags for the bags): the kinds and the numbers
//! the script computed, the containers that must compare equal, and the exit status.

mod common;

use common::{data, json, run};
use serde_json::Value;

fn expected() -> Value {
    let text = std::fs::read_to_string(data("diff/expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn diff_json(args: &[&str]) -> (i32, Value) {
    let mut all = vec!["diff"];
    all.extend_from_slice(args);
    all.push("--json");
    let run = run(&all);
    assert!(
        run.status == 0 || run.status == 1,
        "{}\n{}",
        run.stdout,
        run.stderr
    );
    (run.status, json(&run))
}

fn pair(a: &str, b: &str) -> (String, String) {
    (data(&format!("diff/{a}")), data(&format!("diff/{b}")))
}

/// The differences' kinds and children, in order.
fn kinds(answer: &Value) -> Vec<(String, String)> {
    answer["differences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["kind"].as_str().unwrap().to_owned(),
                d["child"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

fn close(a: &Value, b: &Value, tolerance: f64) -> bool {
    (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() <= tolerance
}

#[test]
fn a_recalibrated_camera_is_one_static_change_with_the_scripts_numbers() {
    let (a, b) = pair("robot.urdf", "robot_recalibrated.urdf");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 1);
    assert_eq!(answer["equal"], false);
    assert_eq!(answer["left"]["kind"], "urdf");
    assert_eq!(answer["left"]["path"], a.as_str());
    assert_eq!(
        kinds(&answer),
        [("static_changed".into(), "camera_link".into())]
    );
    let d = &answer["differences"][0];
    let want = &expected()["recalibrated"];
    assert_eq!(d["parent"], want["parent"]);
    assert!(
        close(&d["translation_mm"], &want["translation_mm"], 1e-6),
        "{d}"
    );
    assert!(
        close(&d["rotation_deg"], &want["rotation_deg"], 1e-6),
        "{d}"
    );
    assert!(
        close(&d["rotation_axis"][2], &Value::from(1.0), 1e-9),
        "{d}"
    );
    assert!(close(
        &d["left"]["translation_m"][0],
        &Value::from(0.12),
        1e-12
    ));
    assert!(close(
        &d["right"]["translation_m"][0],
        &Value::from(0.123),
        1e-12
    ));
    assert_eq!(d["left"]["unit"], "m");
}

#[test]
fn tolerances_wider_than_the_recalibration_make_it_equal() {
    let (a, b) = pair("robot.urdf", "robot_recalibrated.urdf");
    let (status, answer) = diff_json(&[&a, &b, "--tolerance-mm", "3.5", "--tolerance-deg", "0.6"]);
    assert_eq!(status, 0);
    assert_eq!(answer["equal"], true);
    assert!(kinds(&answer).is_empty());
    // Tighter than the turn alone: still a change.
    let (status, _) = diff_json(&[&a, &b, "--tolerance-mm", "3.5", "--tolerance-deg", "0.4"]);
    assert_eq!(status, 1);
}

#[test]
fn a_renamed_optical_frame_is_a_rename() {
    let (a, b) = pair("robot.urdf", "robot_renamed.urdf");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 1);
    let want = &expected()["renamed"];
    assert_eq!(
        kinds(&answer),
        [("renamed".into(), want["left"].as_str().unwrap().to_owned())]
    );
    let d = &answer["differences"][0];
    assert_eq!(d["parent"], want["parent"]);
    assert_eq!(d["left"], want["left"]);
    assert_eq!(d["right"], want["right"]);
}

#[test]
fn a_reparented_sensor_names_both_parents() {
    let (a, b) = pair("robot.urdf", "robot_reparented.urdf");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 1);
    let want = &expected()["reparented"];
    assert_eq!(
        kinds(&answer),
        [(
            "reparented".into(),
            want["child"].as_str().unwrap().to_owned()
        )]
    );
    let d = &answer["differences"][0];
    assert_eq!(d["left"], want["left"]);
    assert_eq!(d["right"], want["right"]);
    assert_eq!(d["severity"], "error");
    assert_eq!(d["on_shared_path"], true);
}

#[test]
fn a_slowed_publisher_is_a_rate_change_with_the_bags_rates() {
    let (a, b) = pair("robot.mcap", "robot_slowed.mcap");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 1);
    assert_eq!(answer["left"]["kind"], "bag");
    let want = &expected()["slowed"];
    let child = want["child"].as_str().unwrap().to_owned();
    assert_eq!(
        kinds(&answer),
        [
            ("rate_changed".into(), child.clone()),
            ("gaps_changed".into(), child)
        ]
    );
    let rate = &answer["differences"][0];
    assert_eq!(rate["parent"], want["parent"]);
    assert_eq!(rate["unit"], "Hz");
    assert!(close(&rate["left"], &want["left_rate_hz"], 1e-6), "{rate}");
    assert!(
        close(&rate["right"], &want["right_rate_hz"], 1e-6),
        "{rate}"
    );
    let gaps = &answer["differences"][1];
    assert!(
        close(&gaps["left"], &want["left_max_gap_s"], 1e-9),
        "{gaps}"
    );
    assert!(
        close(&gaps["right"], &want["right_max_gap_s"], 1e-9),
        "{gaps}"
    );
    // Within a ratio of 3 the slower publisher is no difference.
    let (status, _) = diff_json(&[&a, &b, "--rate-ratio", "3"]);
    assert_eq!(status, 0);
}

#[test]
fn a_urdf_whose_fixed_joint_disagrees_with_tf_static() {
    let (a, b) = pair("robot_laser_off.urdf", "robot.mcap");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 1);
    let want = &expected()["laser_off"];
    let differences = answer["differences"].as_array().unwrap();
    let laser = &differences[0];
    assert_eq!(laser["kind"], "static_changed");
    assert_eq!(laser["child"], want["child"]);
    assert!(
        close(&laser["translation_mm"], &want["translation_mm"], 1e-6),
        "{laser}"
    );
    assert!(
        close(&laser["rotation_deg"], &want["rotation_deg"], 1e-6),
        "{laser}"
    );
    // The bag declares no unit; its authority is the topic.
    assert_eq!(laser["right"]["unit"], Value::Null);
    assert_eq!(laser["right"]["authority"], "/tf_static");
    // Every other line is a driver's frame the URDF lacks, and only informational.
    let mut driver_frames: Vec<&str> = Vec::new();
    for d in &differences[1..] {
        assert_eq!(d["severity"], "info", "{d}");
        driver_frames.push(d["child"].as_str().unwrap());
    }
    driver_frames.sort();
    // odom -> base_link joins the URDF's root to the drivers' frames.
    assert_eq!(driver_frames, ["base_link", "map", "odom"]);
    for frame in expected()["driver_frames"].as_array().unwrap() {
        assert!(driver_frames.contains(&frame.as_str().unwrap()));
    }
}

#[test]
fn the_urdf_a_bag_was_published_from_agrees_with_it() {
    // Every fixed joint matches /tf_static and the movable joint's edge is published and
    // dynamic: only the drivers' frames are named, as information, and the exit is 0.
    let (a, b) = pair("robot.urdf", "robot.mcap");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 0, "{answer}");
    assert_eq!(answer["equal"], true);
    assert!(
        answer["differences"]
            .as_array()
            .unwrap()
            .iter()
            .all(|d| d["severity"] == "info")
    );
}

#[test]
fn a_movable_joint_must_be_published_and_dynamic() {
    let urdf = data("diff/robot.urdf");
    // Published once on /tf_static, as if the joint were fixed.
    let (status, answer) = diff_json(&[&urdf, &data("diff/robot_pan_static.mcap")]);
    assert_eq!(status, 1);
    let d = &answer["differences"][0];
    assert_eq!(
        (d["kind"].as_str(), d["child"].as_str()),
        (Some("kind_changed"), Some("pan_link"))
    );
    assert_eq!(
        (d["left"].as_str(), d["right"].as_str()),
        (Some("dynamic"), Some("static"))
    );
    // Never published: a frame the URDF has that nobody published.
    let (status, answer) = diff_json(&[&urdf, &data("diff/robot_pan_absent.mcap")]);
    assert_eq!(status, 1);
    let d = &answer["differences"][0];
    assert_eq!(
        (d["kind"].as_str(), d["child"].as_str()),
        (Some("frame_removed"), Some("pan_link"))
    );
    assert_eq!(d["severity"], "warn");
}

#[test]
fn a_tree_file_and_the_bag_it_was_published_into_are_equal() {
    let (a, b) = pair("robot_published.json", "robot.mcap");
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 0, "{answer}");
    assert_eq!(answer["equal"], true);
    assert!(kinds(&answer).is_empty());
    assert_eq!(answer["left"]["kind"], "tree_file");
    // And at one stamp both give the dynamic edges the same values.
    let (status, _) = diff_json(&[&a, &b, "--at", "1700000001.5"]);
    assert_eq!(status, 0);
    // At two different stamps odometry moved: 0.1 m/s for half a second.
    let (status, answer) = diff_json(&[
        &a,
        &b,
        "--left-at",
        "1700000001.5",
        "--right-at",
        "1700000001.0",
    ]);
    assert_eq!(status, 1);
    let odom = answer["differences"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["child"] == "base_link")
        .unwrap()
        .clone();
    assert_eq!(odom["kind"], "value_changed");
    assert!(
        close(&odom["translation_mm"], &Value::from(50.0), 1e-6),
        "{odom}"
    );
}

#[test]
fn a_bag_and_its_own_recording_are_equal() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("robot.rrd");
    let rrd = rrd.to_str().unwrap();
    let bag = data("diff/robot.mcap");
    let recorded = run(&["bag", &bag, "--rrd", rrd]);
    assert_eq!(recorded.status, 0, "{}", recorded.stderr);
    let (status, answer) = diff_json(&[&bag, rrd]);
    assert_eq!(status, 0, "{answer}");
    assert_eq!(answer["right"]["kind"], "recording");
    assert!(kinds(&answer).is_empty());
    // The recording is not the slowed bag.
    let (status, answer) = diff_json(&[&data("diff/robot_slowed.mcap"), rrd]);
    assert_eq!(status, 1);
    assert!(kinds(&answer).contains(&("rate_changed".into(), "base_link".into())));
}

#[test]
fn human_output_is_one_line_per_difference() {
    let (a, b) = pair("robot.mcap", "robot_slowed.mcap");
    let out = run(&["diff", &a, &b]);
    assert_eq!(out.status, 1);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines.len(), 3, "{}", out.stdout);
    assert!(
        lines[1].starts_with("warn rate_changed: odom -> base_link: rate 50.00 Hz -> 20.00 Hz")
    );
    assert!(lines[2].starts_with("warn gaps_changed: odom -> base_link"));
    let same = run(&["diff", &a, &a]);
    assert_eq!(same.status, 0);
    assert!(same.stdout.contains("equal within 1 mm"), "{}", same.stdout);
}

#[test]
fn bad_input_exits_2_with_a_sentence_naming_the_file() {
    let (a, _) = pair("robot.urdf", "robot.mcap");
    let missing = data("diff/no_such.urdf");
    let out = run(&["diff", &a, &missing]);
    assert_eq!(out.status, 2);
    assert!(out.stderr.contains("no_such.urdf"), "{}", out.stderr);
    let readme = data("diff/../../../README.md");
    let out = run(&["diff", &a, &readme]);
    assert_eq!(out.status, 2);
    assert!(
        out.stderr.contains("README.md: not a tree file"),
        "{}",
        out.stderr
    );
    let bag = data("diff/robot.mcap");
    let out = run(&["diff", &bag, &a, "--left-joint", "pan_joint=0.1"]);
    assert_eq!(out.status, 2);
    assert!(
        out.stderr
            .contains("robot.mcap: --left-joints and --left-joint apply to a URDF only")
    );
    let out = run(&["diff", &a, &a, "--tolerance-mm", "-1"]);
    assert_eq!(out.status, 2);
    assert!(out.stderr.contains("--tolerance-mm -1"), "{}", out.stderr);
    let out = run(&["diff", &a, &a, "--json", "--evidence", "x.json"]);
    assert_eq!(out.status, 2);
}

#[test]
fn per_side_joints_move_the_movable_joint() {
    let (a, _) = pair("robot.urdf", "robot.mcap");
    // Without a time asked, a movable joint's value is not compared...
    let (status, _) = diff_json(&[&a, &a, "--right-joint", "pan_joint=0.3"]);
    assert_eq!(status, 0);
    // ... with one, it is: 0.3 rad about z is 17.19 degrees.
    let (status, answer) = diff_json(&[&a, &a, "--right-joint", "pan_joint=0.3", "--at", "0"]);
    assert_eq!(status, 1);
    assert_eq!(
        kinds(&answer),
        [("value_changed".into(), "pan_link".into())]
    );
    let d = &answer["differences"][0];
    assert!(
        close(&d["rotation_deg"], &Value::from(0.3_f64.to_degrees()), 1e-9),
        "{d}"
    );
}

#[test]
fn a_recording_holds_the_static_values_its_evidence_holds() {
    // The robot's camera mount 5 mm further forward, looked up into a recording: the
    // recording's evidence carries the moved value, and the diff reads it back.
    let dir = tempfile::tempdir().unwrap();
    let original = data("robot.yaml");
    let text = std::fs::read_to_string(&original).unwrap();
    let moved_text = text.replace(
        "translation: [120.75, 0.0, 310.0]",
        "translation: [125.75, 0.0, 310.0]",
    );
    assert_ne!(text, moved_text);
    let moved = dir.path().join("moved.yaml");
    std::fs::write(&moved, moved_text).unwrap();
    let rrd = dir.path().join("moved.rrd");
    let (moved, rrd) = (moved.to_str().unwrap(), rrd.to_str().unwrap());
    let looked = run(&[
        "lookup",
        moved,
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--at",
        "1.1",
        "--rrd",
        rrd,
    ]);
    assert_eq!(looked.status, 0, "{}", looked.stderr);
    let (status, answer) = diff_json(&[moved, rrd]);
    assert_eq!(status, 0, "{answer}");
    let (status, answer) = diff_json(&[&original, rrd]);
    assert_eq!(status, 1);
    assert_eq!(
        kinds(&answer),
        [("static_changed".into(), "camera_link".into())]
    );
    let d = &answer["differences"][0];
    assert!(close(&d["translation_mm"], &Value::from(5.0), 1e-6), "{d}");
    assert!(d["rotation_deg"].as_f64().unwrap() < 1e-6, "{d}");
    assert_eq!(d["rotation_axis"], Value::Null);
    assert_eq!(d["left"]["unit"], "mm");
}

#[test]
fn a_child_with_two_parents_in_a_bag_is_named_on_stderr() {
    let clean = data("bags/clean.mcap");
    let out = run(&["diff", &clean, &data("bags/fault_two_parents.mcap")]);
    assert!(
        out.stderr
            .contains("is published under a second parent or kind too"),
        "{}",
        out.stderr
    );
    let out = run(&["diff", &clean, &clean]);
    assert_eq!(out.status, 0);
    assert!(out.stderr.is_empty(), "{}", out.stderr);
}

/// The text of `component` in each chunk of the recording at `path`, by entity.
fn recorded_strings(path: &std::path::Path, component: &str) -> Vec<(String, String)> {
    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::external::re_log_types::LogMsg;
    use rerun::log::Chunk;
    let bytes = std::fs::read(path).unwrap();
    let mut found = Vec::new();
    for message in DecoderApp::decode_lazy(bytes.as_slice()) {
        let LogMsg::ArrowMsg(store, arrow) = message.unwrap() else {
            continue;
        };
        if store.is_blueprint() {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        let Some(descriptor) = chunk
            .component_descriptors()
            .find(|d| d.component.as_str() == component)
        else {
            continue;
        };
        let entity = chunk.entity_path().to_string();
        for batch in chunk.iter_slices::<String>(descriptor.component) {
            for text in batch {
                found.push((entity.clone(), text.to_string()));
            }
        }
    }
    found
}

#[test]
fn the_recording_draws_both_trees_and_logs_the_differences() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("diff.rrd");
    let (a, b) = pair("robot_recalibrated.urdf", "robot_reparented.urdf");
    let out = run(&["diff", &a, &b, "--rrd", rrd.to_str().unwrap()]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    // Each side's frames, labelled.
    let frames = recorded_strings(&rrd, "Points3D:labels");
    for side in ["/diff/left/frames", "/diff/right/frames"] {
        let on_side: Vec<&str> = frames
            .iter()
            .filter(|(e, _)| e == side)
            .map(|(_, t)| t.as_str())
            .collect();
        assert!(
            on_side.contains(&"laser") && on_side.contains(&"camera_link"),
            "{side}: {frames:?}"
        );
    }
    // The changed edges, labelled with their difference: the laser's new edge (its old one
    // drawn unlabelled) and the camera's.
    let labels: Vec<String> = recorded_strings(&rrd, "LineStrips3D:labels")
        .into_iter()
        .filter(|(e, _)| e == "/diff/changed")
        .map(|(_, t)| t)
        .collect();
    assert_eq!(labels.len(), 4, "{labels:?}");
    assert!(labels[0].starts_with("reparented: laser: parent base_link -> camera_link"));
    assert!(labels[2].starts_with("static_changed: base_link -> camera_link: moved 3.00 mm"));
    // The difference list as log lines, most consequential first.
    let lines: Vec<String> = recorded_strings(&rrd, "TextLog:text")
        .into_iter()
        .map(|(_, t)| t)
        .collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].starts_with("error reparented: laser"));
    assert!(lines[1].starts_with("warn static_changed: base_link -> camera_link"));
}

#[test]
fn a_republished_static_edge_shows_its_changes_under_its_line() {
    let (a, b) = pair("robot.mcap", "robot_laser_republished.mcap");
    let out = run(&["diff", &a, &b]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.contains("static_changed") && l.contains("laser"))
        .unwrap_or_else(|| panic!("{}", out.stdout));
    assert!(
        lines[at + 1].contains("right: base_link -> laser changed 2 times while published"),
        "{}",
        out.stdout
    );
    // The first value and each change, with their exact log times.
    let want = expected()["laser_republished"].as_array().unwrap().clone();
    for (i, value) in want.iter().enumerate() {
        let ns = value["log_time_ns"].as_i64().unwrap();
        let time = format!("{}.{:09} s", ns / 1_000_000_000, ns % 1_000_000_000);
        let y = value["translation_m"][1].as_f64().unwrap();
        let line = lines[at + 2 + i];
        assert!(line.contains(&time), "{time}: {line}");
        assert!(line.contains(&format!("{y:.4}")), "{y}: {line}");
    }
    // The left side never changed its laser: nothing under it for the left.
    assert!(
        !out.stdout.contains("left: base_link -> laser"),
        "{}",
        out.stdout
    );
    let (status, answer) = diff_json(&[&a, &b]);
    assert_eq!(status, 1);
    let right = &answer["differences"][0]["right"];
    assert_eq!(right["static_changes"], 2);
    assert_eq!(right["static_history_dropped"], 0);
    let history = right["static_history"].as_array().unwrap();
    assert_eq!(history.len(), want.len(), "{right}");
    for (got, want) in history.iter().zip(&want) {
        assert_eq!(got["log_time_ns"], want["log_time_ns"]);
        assert_eq!(got["translation_m"], want["translation_m"]);
    }
    assert_eq!(
        answer["differences"][0]["left"]["static_history"],
        serde_json::json!([])
    );
}

#[test]
fn a_diffs_own_recording_is_no_side() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("diff.rrd");
    let rrd = rrd.to_str().unwrap();
    let (a, b) = pair("robot.urdf", "robot_recalibrated.urdf");
    assert_eq!(run(&["--rrd", rrd, "diff", &a, &b]).status, 1);
    let out = run(&["diff", &a, rrd]);
    assert_eq!(out.status, 2, "{}{}", out.stdout, out.stderr);
    for words in [rrd, "a diff's recording", "no tree of its own"] {
        assert!(out.stderr.contains(words), "{words}: {}", out.stderr);
    }
}
