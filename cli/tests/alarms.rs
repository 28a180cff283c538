//! No false alarms, no silent faults: correct real robots get no warning from `check`,
//! `lookup` and `trace`; a joint nobody set sits at its limit nearest 0 with a note; values
//! the user gave are judged (limits, degrees); a lookup's chain is judged as its recording
//! judges it; degrees written as radians in a file are named; `--robot-extent`,
//! `--world-frame` and `--tolerances` change what `check` and `bag` conclude.

mod common;

use common::{data, json, numbers, run};
use serde_json::Value;

const REAL_ROBOTS: [&str; 6] = [
    "ur5.urdf",
    "panda.urdf",
    "anymal_c.urdf",
    "talos_full_v2.urdf",
    "tiago.urdf",
    "pr2.urdf",
];

fn real(name: &str) -> String {
    data(&format!("urdf/real/{name}"))
}

fn findings(document: &Value) -> Vec<Value> {
    document["findings"]
        .as_array()
        .unwrap_or_else(|| panic!("no findings array: {document}"))
        .clone()
}

fn with_check(findings: &[Value], check: &str) -> Vec<Value> {
    findings
        .iter()
        .filter(|f| f["check"] == check)
        .cloned()
        .collect()
}

fn warnings(findings: &[Value]) -> Vec<&Value> {
    findings
        .iter()
        .filter(|f| f["severity"] == "warn" || f["severity"] == "error")
        .collect()
}

/// `tests/data/robot.yaml` with the camera mount's millimetres declared as metres.
fn millimetres_as_metres(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(data("robot.yaml")).unwrap();
    assert!(
        text.contains("unit: mm"),
        "the fixture has a millimetre mount"
    );
    let path = dir.join("mm_as_m.yaml");
    std::fs::write(&path, text.replace("unit: mm", "unit: m")).unwrap();
    path.display().to_string()
}

#[test]
fn every_real_robot_passes_check_without_a_warning() {
    for robot in REAL_ROBOTS {
        let out = run(&["check", &real(robot), "--json"]);
        let document = json(&out);
        assert_eq!(out.status, 0, "{robot}: {document}");
        assert_eq!(document["counts"]["warn"], 0, "{robot}: {document}");
        assert_eq!(document["counts"]["error"], 0, "{robot}: {document}");
        assert!(out.stderr.is_empty(), "{robot}: {}", out.stderr);
    }
}

#[test]
fn every_real_robot_passes_lookup_and_trace_to_each_leaf_without_a_warning() {
    for robot in REAL_ROBOTS {
        let path = real(robot);
        let tree = json(&run(&["tree", &path, "--json"]));
        let edges = tree["edges"].as_array().unwrap();
        let frame = |e: &Value, side: &str| e[side].as_str().unwrap().to_owned();
        let children: Vec<String> = edges.iter().map(|e| frame(e, "child")).collect();
        let parents: Vec<String> = edges.iter().map(|e| frame(e, "parent")).collect();
        let roots: Vec<&String> = parents.iter().filter(|p| !children.contains(p)).collect();
        let leaves: Vec<&String> = children.iter().filter(|c| !parents.contains(c)).collect();
        let root = roots[0];
        assert!(!leaves.is_empty(), "{robot}");
        for leaf in &leaves {
            let out = run(&[
                "lookup", &path, "--target", root, "--source", leaf, "--json",
            ]);
            assert_eq!(out.status, 0, "{robot} {root}_from_{leaf}: {}", out.stdout);
            let answer = json(&out);
            assert!(
                warnings(&findings(&answer)).is_empty(),
                "{robot} {root}_from_{leaf}: {answer}"
            );
        }
        let leaf = leaves[leaves.len() / 2];
        let trace = run(&[
            "trace", &path, "--target", root, "--source", leaf, "--point", "0,0,0",
        ]);
        assert_eq!(trace.status, 0, "{robot}: {}", trace.stdout);
        assert!(
            !trace.stderr.contains("warn:") && !trace.stderr.contains("error:"),
            "{robot} {root}_from_{leaf}: {}",
            trace.stderr
        );
    }
}

#[test]
fn joints_whose_limits_exclude_zero_sit_at_the_nearest_limit_with_a_note() {
    for (robot, joints) in [
        ("panda.urdf", &["panda_joint4"][..]),
        (
            "talos_full_v2.urdf",
            &["arm_left_2_joint", "arm_right_2_joint"][..],
        ),
    ] {
        let document = json(&run(&["check", &real(robot), "--json"]));
        let notes = with_check(&findings(&document), "joint_default");
        assert_eq!(notes.len(), joints.len(), "{robot}: {document}");
        for (note, joint) in notes.iter().zip(joints) {
            assert_eq!(note["severity"], "info", "{note}");
            let message = note["message"].as_str().unwrap();
            assert!(
                message.contains(joint) && message.contains("limit nearest 0"),
                "{message}"
            );
        }
    }
    // The default is the limit itself: the same pose as giving -0.0698 by hand, and not
    // the pose at 0.
    let lookup = |extra: &[&str]| {
        let mut args = vec![
            "lookup",
            "--json",
            "--target",
            "panda_link3",
            "--source",
            "panda_link4",
        ];
        let panda = real("panda.urdf");
        args.insert(1, &panda);
        args.extend_from_slice(extra);
        json(&run(&args))
    };
    let defaulted = lookup(&[]);
    let at_limit = lookup(&["--joint", "panda_joint4=-0.0698"]);
    let at_zero = lookup(&["--joint", "panda_joint4=0"]);
    assert_eq!(
        numbers(&defaulted["quat_xyzw"]),
        numbers(&at_limit["quat_xyzw"])
    );
    assert_ne!(
        numbers(&defaulted["quat_xyzw"]),
        numbers(&at_zero["quat_xyzw"])
    );
    // The note is on this chain; the user set nothing, so nothing warns.
    let notes = findings(&defaulted);
    assert_eq!(with_check(&notes, "joint_default").len(), 1, "{defaulted}");
    assert!(warnings(&notes).is_empty(), "{defaulted}");
}

#[test]
fn a_value_the_user_gave_past_a_limit_warns_in_check_lookup_and_trace() {
    let panda = real("panda.urdf");
    let given = ["--joint", "panda_joint4=0"];
    let check = run(&["check", &panda, given[0], given[1]]);
    assert_eq!(check.status, 1, "{}", check.stdout);
    assert!(
        check
            .stdout
            .contains("joint panda_joint4 is at 0 rad (given by --joint)"),
        "{}",
        check.stdout
    );
    let lookup = run(&[
        "lookup",
        &panda,
        "--target",
        "panda_link0",
        "--source",
        "panda_link8",
        given[0],
        given[1],
    ]);
    assert_eq!(lookup.status, 0, "answered: {}", lookup.stderr);
    let lines: Vec<&str> = lookup
        .stderr
        .lines()
        .filter(|l| l.contains("joint_limit"))
        .collect();
    assert_eq!(lines.len(), 1, "one line: {}", lookup.stderr);
    assert!(lines[0].starts_with("warn:"), "{}", lines[0]);
    let trace = json(&run(&[
        "trace",
        &panda,
        "--target",
        "panda_link0",
        "--source",
        "panda_link8",
        "--point",
        "0,0,0",
        "--json",
        given[0],
        given[1],
    ]));
    let limit = with_check(&findings(&trace), "joint_limit");
    assert_eq!(limit.len(), 1, "{trace}");
    assert_eq!(limit[0]["severity"], "warn");
}

#[test]
fn a_joint_value_in_degrees_is_named_as_degrees() {
    let arm = data("urdf/arm.urdf");
    let lookup = run(&[
        "lookup",
        &arm,
        "--target",
        "base_link",
        "--source",
        "tool0",
        "--joint",
        "elbow_joint=90",
    ]);
    assert_eq!(lookup.status, 0, "{}", lookup.stderr);
    assert!(
        lookup.stderr.contains("90 rad") && lookup.stderr.contains("degrees?"),
        "{}",
        lookup.stderr
    );
    let check = json(&run(&[
        "check",
        &arm,
        "--joint",
        "elbow_joint=90",
        "--json",
    ]));
    let degrees = with_check(&findings(&check), "degrees_as_radians");
    assert_eq!(degrees.len(), 1, "{check}");
    assert_eq!(degrees[0]["severity"], "warn");
    // A whole number past the limits that fits them in degrees (5 deg on +-3.14 rad).
    let five = json(&run(&["check", &arm, "--joint", "elbow_joint=5", "--json"]));
    assert_eq!(with_check(&findings(&five), "degrees_as_radians").len(), 1);
    // A fraction just past a limit is a value past its limit, not degrees.
    let past = json(&run(&[
        "check",
        &arm,
        "--joint",
        "elbow_joint=3.3",
        "--json",
    ]));
    assert!(with_check(&findings(&past), "degrees_as_radians").is_empty());
    assert_eq!(with_check(&findings(&past), "joint_limit").len(), 1);
    // A value within the limits is just a value.
    let fine = run(&["check", &arm, "--joint", "elbow_joint=1.2"]);
    assert_eq!(fine.status, 0, "{}", fine.stdout);
}

#[test]
fn lookup_and_trace_name_a_millimetre_mount_declared_in_metres() {
    let dir = tempfile::tempdir().unwrap();
    let wrong = millimetres_as_metres(dir.path());
    let args = ["--target", "map", "--source", "camera_optical_frame"];
    let text = run(&[&["lookup", wrong.as_str()][..], &args].concat());
    assert_eq!(text.status, 0, "the lookup is answered: {}", text.stderr);
    let lines: Vec<&str> = text.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line per finding: {}", text.stderr);
    assert!(
        lines[0].starts_with("warn: unit_plausibility:")
            && lines[0].contains("base_link_from_camera_link is 332.6869 m long"),
        "{}",
        lines[0]
    );
    let document = json(&run(
        &[&["lookup", wrong.as_str(), "--json"][..], &args].concat()
    ));
    let found = findings(&document);
    assert_eq!(warnings(&found).len(), 1, "{document}");
    assert_eq!(found[0]["check"], "unit_plausibility");
    assert_eq!(found[0]["subject"], "base_link_from_camera_link");
    let trace = json(&run(&[
        &["trace", wrong.as_str(), "--point", "0,0,0", "--json"][..],
        &args,
    ]
    .concat()));
    assert_eq!(
        with_check(&findings(&trace), "unit_plausibility").len(),
        1,
        "{trace}"
    );
    // The correct file: the same lookup has no warning (its chain mixes mm and m: a note).
    let correct = json(&run(&[
        &["lookup", &data("robot.yaml"), "--json"][..],
        &args,
    ]
    .concat()));
    let notes = findings(&correct);
    assert!(warnings(&notes).is_empty(), "{correct}");
    assert_eq!(with_check(&notes, "mixed_units").len(), 1, "{correct}");
}

#[test]
fn lookup_judges_its_chain_as_its_recording_does() {
    let dir = tempfile::tempdir().unwrap();
    let wrong = millimetres_as_metres(dir.path());
    let rrd = dir.path().join("lookup.rrd").display().to_string();
    let answer = json(&run(&[
        "lookup",
        &wrong,
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--json",
        "--rrd",
        &rrd,
    ]));
    let inspected = json(&run(&["inspect", &rrd, "--json"]));
    let names = |found: &[Value]| {
        let mut names: Vec<String> = warnings(found)
            .iter()
            .map(|f| format!("{} {}", f["check"], f["severity"]))
            .collect();
        names.sort();
        names
    };
    let printed = names(&findings(&answer));
    // The mount's 450 m is a warning on both sides, not an agreement on saying nothing.
    assert!(
        printed.iter().any(|n| n.contains("unit_plausibility")),
        "{answer}"
    );
    assert_eq!(
        printed,
        names(&findings(&inspected)),
        "printed {answer}\nrecorded {inspected}"
    );
}

#[test]
fn check_names_an_rpy_written_in_degrees() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("degrees.yaml");
    std::fs::write(
        &path,
        "schema_version: 1\nedges:\n\
         \x20 - {parent: base_link, child: camera, static: true, rpy: [0, 15, 0], translation: [0.1, 0, 0.3]}\n\
         \x20 - {parent: base_link, child: imu, static: true, rpy: [0, 5, 0], translation: [0, 0, 0.1]}\n\
         \x20 - {parent: base_link, child: laser, static: true, rpy: [1.5708, 0, 3.14159], translation: [0.2, 0, 0.1]}\n\
         \x20 - {parent: base_link, child: sonar, static: true, rpy: [0, 0, 1], translation: [0.2, 0, 0.1]}\n",
    )
    .unwrap();
    let file = path.display().to_string();
    let out = run(&["check", &file, "--json"]);
    assert_eq!(out.status, 1);
    let document = json(&out);
    let degrees = with_check(&findings(&document), "degrees_as_radians");
    let children: Vec<&str> = degrees
        .iter()
        .map(|f| f["subject"]["child"].as_str().unwrap())
        .collect();
    assert_eq!(children, ["camera", "imu"], "{document}");
    let message = degrees[0]["message"].as_str().unwrap();
    assert!(
        message.contains(&file) && message.contains("[0, 15, 0]") && message.contains("0.261799"),
        "names the file, the edge and the numbers: {message}"
    );
    // A URDF origin written in degrees, on an otherwise correct arm.
    let urdf = std::fs::read_to_string(data("urdf/arm.urdf")).unwrap();
    let first_origin = urdf.find("<origin").unwrap();
    let end = first_origin + urdf[first_origin..].find("/>").unwrap();
    let degrees_origin = format!(
        "{}<origin xyz=\"0 0 0.1\" rpy=\"0 90 0\"{}",
        &urdf[..first_origin],
        &urdf[end..]
    );
    let urdf_path = dir.path().join("arm_degrees.urdf");
    std::fs::write(&urdf_path, degrees_origin).unwrap();
    let document = json(&run(&["check", &urdf_path.display().to_string(), "--json"]));
    assert_eq!(
        with_check(&findings(&document), "degrees_as_radians").len(),
        1,
        "{document}"
    );
    // No alarm on the correct files of the repository.
    for correct in [
        data("robot.yaml"),
        data("urdf/arm.urdf"),
        data("urdf/mobile_base.urdf"),
        data("diagnose/correct_mount.yaml"),
    ] {
        let document = json(&run(&["check", &correct, "--json"]));
        assert!(
            with_check(&findings(&document), "degrees_as_radians").is_empty(),
            "{correct}: {document}"
        );
    }
}

#[test]
fn robot_extent_world_frame_and_tolerances_change_what_check_concludes() {
    let dir = tempfile::tempdir().unwrap();
    let wrong = millimetres_as_metres(dir.path());
    let unit_findings = |extra: &[&str]| {
        let out = run(&[&["check", wrong.as_str(), "--json"][..], extra].concat());
        let document = json(&out);
        (
            out.status,
            with_check(&findings(&document), "unit_plausibility").len(),
        )
    };
    let (status, found) = unit_findings(&[]);
    assert_eq!(status, 1);
    assert!(found >= 1);
    assert_eq!(unit_findings(&["--robot-extent", "1000"]), (0, 0));
    // The recording judges with the same tolerances: clean with the flag, a warning without.
    for (extra, inspected_status) in [(&["--robot-extent", "1000"][..], 0), (&[][..], 1)] {
        let rrd = dir.path().join("check.rrd").display().to_string();
        run(&[&["check", wrong.as_str(), "--rrd", rrd.as_str()][..], extra].concat());
        let inspect = run(&["inspect", &rrd]);
        assert_eq!(
            inspect.status, inspected_status,
            "{extra:?}: {}",
            inspect.stdout
        );
    }
    assert_eq!(unit_findings(&["--world-frame", "base_link"]), (0, 0));
    let tolerances = dir.path().join("big.yaml");
    std::fs::write(&tolerances, "robot_extent_m: 1000.0\n").unwrap();
    let file = tolerances.display().to_string();
    assert_eq!(unit_findings(&["--tolerances", &file]), (0, 0));
    // The flag wins over the file.
    assert_eq!(
        unit_findings(&["--tolerances", &file, "--robot-extent", "2"]).1,
        found
    );
    // A field Tolerances does not have is bad input, named.
    std::fs::write(&tolerances, "robot_extend_m: 1000.0\n").unwrap();
    let typo = run(&["check", &wrong, "--tolerances", &file]);
    assert_eq!(typo.status, 2);
    assert!(typo.stderr.contains("robot_extend_m"), "{}", typo.stderr);
    let negative = run(&["check", &wrong, "--robot-extent", "-1"]);
    assert_eq!(negative.status, 2, "{}", negative.stderr);
}

#[test]
fn robot_extent_world_frame_and_tolerances_change_what_bag_concludes() {
    let unit = data("bags/fault_unit_plausibility.mcap");
    let bag = |path: &str, extra: &[&str]| {
        let out = run(&[&["bag", path, "--json"][..], extra].concat());
        let document = json(&out);
        // The tree's findings: these bags' `/target` points wait 90 ms for their tf, an
        // informational `sensor_late` that no tree flag changes.
        let checks: Vec<String> = findings(&document)
            .iter()
            .map(|f| f["check"].as_str().unwrap().to_owned())
            .filter(|check| !check.starts_with("sensor_"))
            .collect();
        (out.status, checks)
    };
    let (status, checks) = bag(&unit, &[]);
    assert_eq!(status, 1);
    assert!(
        checks.iter().any(|c| c == "unit_plausibility"),
        "{checks:?}"
    );
    assert_eq!(bag(&unit, &["--robot-extent", "1000"]), (0, vec![]));
    assert_eq!(bag(&unit, &["--world-frame", "base_link"]), (0, vec![]));
    let delay = data("bags/fault_delay.mcap");
    let (status, checks) = bag(&delay, &[]);
    assert_eq!(status, 1);
    assert!(checks.iter().any(|c| c == "delay"), "{checks:?}");
    let dir = tempfile::tempdir().unwrap();
    let tolerances = dir.path().join("slow.json");
    std::fs::write(&tolerances, r#"{"max_age_ns": 5000000000}"#).unwrap();
    // The delay is tolerated now; the exit stays 1 because tf2 still cannot place the
    // last points, whose tf comes 890 ms late (`sensor_not_transformable`, which no
    // tolerance of the tree changes).
    assert_eq!(
        bag(&delay, &["--tolerances", &tolerances.display().to_string()]),
        (1, vec![])
    );
}

#[test]
fn check_judges_an_optical_frame_under_a_body_frame_of_another_name() {
    // A driver's naming: the colour camera's optical frame under `camera_link`, written as
    // the identity (the optical frame read as a body frame).
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("realsense.yaml");
    std::fs::write(
        &path,
        "schema_version: 1\nedges:\n\
         \x20 - {parent: base_link, child: camera_link, static: true, rpy: [0, 0, 0], translation: [0.2, 0, 0.3]}\n\
         \x20 - {parent: camera_link, child: camera_color_optical_frame, static: true, rpy: [0, 0, 0], translation: [0, 0.015, 0]}\n",
    )
    .unwrap();
    let out = run(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status, 1, "{}", out.stdout);
    assert!(out.stdout.contains("optical_convention"), "{}", out.stdout);
    // With the REP 103 rotation it is clean.
    std::fs::write(
        &path,
        "schema_version: 1\nedges:\n\
         \x20 - {parent: base_link, child: camera_link, static: true, rpy: [0, 0, 0], translation: [0.2, 0, 0.3]}\n\
         \x20 - {parent: camera_link, child: camera_color_optical_frame, static: true, rpy: [-1.5707963267948966, 0, -1.5707963267948966], translation: [0, 0.015, 0]}\n",
    )
    .unwrap();
    let out = run(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status, 0, "{}", out.stdout);
}
