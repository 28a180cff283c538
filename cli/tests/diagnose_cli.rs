//! `frame-audit diagnose`: the real binary on small tree files. Exit 0 when the chain is
//! correct, 1 on a diagnosis, 2 on bad input; `--json` prints the library's `Diagnosis`.

use std::path::{Path, PathBuf};
use std::process::Command;

use frame_audit::Transform;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/diagnose")
        .join(name)
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_frame-audit"))
        .arg("diagnose")
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn csv(p: [f64; 3]) -> String {
    format!("{:.17},{:.17},{:.17}", p[0], p[1], p[2])
}

/// `odom_from_base_link` at its sample at `secs` (1.0 or 2.0), as the files hold it.
fn odom_from_base(secs: f64) -> Transform {
    let (yaw, x) = if secs < 1.5 { (0.0, 1.0) } else { (0.2, 1.5) };
    Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, yaw)
        .translation_m([x, 0.5, 0.0])
        .build()
        .unwrap()
}

/// The camera mount as calibrated, independent of the files.
fn base_from_camera() -> Transform {
    Transform::builder("base_link", "camera_link")
        .rpy(0.0, 0.3, 0.1)
        .translation_m([0.12, 0.0, 0.31])
        .build()
        .unwrap()
}

/// Where a point of the camera frame really is in odom at `secs`.
fn truth(secs: f64, point: [f64; 3]) -> [f64; 3] {
    odom_from_base(secs)
        .compose(&base_from_camera())
        .unwrap()
        .apply_point(point)
}

const MARKER: [f64; 3] = [1.5, 0.2, -0.1];
const SECOND: [f64; 3] = [0.8, -0.4, 0.3];

fn json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

#[test]
fn inverted_mount_is_named_with_exit_1() {
    let file = data("inverted_mount.yaml");
    let (code, stdout, stderr) = run(&[
        "--json",
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2.0",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
    ]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let doc = json(&stdout);
    let keys: Vec<&String> = doc.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["explained", "hypotheses"]);
    assert_eq!(doc["explained"], true);
    let best = &doc["hypotheses"][0];
    assert_eq!(best["parent"], "base_link");
    assert_eq!(best["child"], "camera_link");
    assert_eq!(best["mistake"], "inverted_edge");
    assert!(best["residual_after_m"].as_f64().unwrap() < 1e-6, "{best}");
    assert!(best["residual_before_m"].as_f64().unwrap() > 0.1, "{best}");
    for key in ["parameters", "confidence"] {
        assert!(best.get(key).is_some(), "{key} missing: {best}");
    }
}

#[test]
fn human_output_names_the_edge_and_two_points_work() {
    let file = data("inverted_mount.yaml");
    let (code, stdout, stderr) = run(&[
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2000000000ns",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
        "--point",
        &csv(SECOND),
        "--expect",
        &csv(truth(2.0, SECOND)),
    ]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(stdout.contains("2 known points"), "{stdout}");
    assert!(
        stdout.contains("base_link -> camera_link: inverted_edge explains"),
        "{stdout}"
    );
}

#[test]
fn correct_chain_gives_no_diagnosis_and_exit_0() {
    let file = data("correct_mount.yaml");
    let (code, stdout, stderr) = run(&[
        "--json",
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let doc = json(&stdout);
    assert_eq!(doc["hypotheses"], serde_json::json!([]));
    let (code, stdout, _) = run(&[
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
    ]);
    assert_eq!(code, 0);
    assert!(stdout.contains("no diagnosis"), "{stdout}");
}

#[test]
fn stale_sample_is_found_from_the_observed_point() {
    // The program evaluated odom -> base_link at its older sample (1.0 s) for a 2.0 s query.
    let file = data("correct_mount.yaml");
    let (code, stdout, stderr) = run(&[
        "--json",
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2.0",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
        "--observed",
        &csv(truth(1.0, MARKER)),
    ]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let doc = json(&stdout);
    assert_eq!(doc["explained"], true, "{doc}");
    let best = &doc["hypotheses"][0];
    assert_eq!(best["parent"], "odom");
    assert_eq!(best["child"], "base_link");
    assert_eq!(best["mistake"], "stale_timestamp");
    assert_eq!(best["parameters"]["stored_chain"], "correct");
    assert_eq!(best["parameters"]["stamp_used_ns"], 1_000_000_000_i64);
}

#[test]
fn bad_input_exits_2() {
    let file = data("inverted_mount.yaml");
    let file = file.to_str().unwrap();
    let point = csv(MARKER);
    let expect = csv(truth(2.0, MARKER));
    let base = [
        file,
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2",
    ];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        // No --expect at all (clap refuses it).
        (vec!["--point", &point], "--expect"),
        // One --expect for two points.
        (
            vec!["--point", &point, "--point", &point, "--expect", &expect],
            "--expect",
        ),
        // An --observed for one of two points.
        (
            vec![
                "--point",
                &point,
                "--expect",
                &expect,
                "--point",
                &point,
                "--expect",
                &expect,
                "--observed",
                &expect,
            ],
            "--observed",
        ),
        // A malformed point.
        (vec!["--point", "1,2", "--expect", &expect], "X,Y,Z"),
        (vec!["--point", "1,nan,2", "--expect", &expect], "X,Y,Z"),
        (
            vec!["--point", &point, "--expect", &expect, "--top", "0"],
            "--top",
        ),
        // A bad tolerance.
        (
            vec!["--point", &point, "--expect", &expect, "--tolerance", "0"],
            "tolerance",
        ),
    ];
    for (extra, needle) in cases {
        let args: Vec<&str> = base.iter().copied().chain(extra.iter().copied()).collect();
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 2, "{args:?}: {stdout}{stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    // An unknown frame, also with --json (an error document on stdout).
    let (code, stdout, stderr) = run(&[
        "--json",
        file,
        "--target",
        "odom",
        "--source",
        "no_such_frame",
        "--point",
        &point,
        "--expect",
        &expect,
    ]);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(stderr.contains("no_such_frame"), "{stderr}");
    let doc = json(&stdout);
    assert!(doc.is_object(), "{doc}");
    // A file that does not exist.
    let (code, _, stderr) = run(&[
        "missing.yaml",
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--point",
        &point,
        "--expect",
        &expect,
    ]);
    assert_eq!(code, 2, "{stderr}");
}

#[cfg(not(feature = "rerun"))]
#[test]
fn rrd_without_the_feature_is_a_clear_error() {
    let file = data("inverted_mount.yaml");
    let (code, _, stderr) = run(&[
        "--rrd",
        "/tmp/never-written.rrd",
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("rerun feature"), "{stderr}");
}

#[cfg(feature = "rerun")]
#[test]
fn rrd_writes_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("diagnosis.rrd");
    let file = data("inverted_mount.yaml");
    let (code, stdout, stderr) = run(&[
        "--rrd",
        rrd.to_str().unwrap(),
        file.to_str().unwrap(),
        "--target",
        "odom",
        "--source",
        "camera_link",
        "--at",
        "2",
        "--point",
        &csv(MARKER),
        "--expect",
        &csv(truth(2.0, MARKER)),
    ]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(std::fs::metadata(&rrd).unwrap().len() > 0);
}

#[test]
fn urdf_input_is_diagnosed() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/urdf");
    let arm = urdf.join("arm.urdf");
    let joints = urdf.join("arm_joints.yaml");
    let input = [
        arm.to_str().unwrap(),
        "--joints",
        joints.to_str().unwrap(),
        "--target",
        "world",
        "--source",
        "tool0",
        "--point",
        "0.1,0,0",
    ];
    // Where the stored chain puts the point (the trace command), as the expected one:
    // the chain is correct.
    let out = Command::new(env!("CARGO_BIN_EXE_frame-audit"))
        .args(["trace", "--json"])
        .args(input)
        .output()
        .unwrap();
    let landed = json(&String::from_utf8_lossy(&out.stdout))["landed_m"].clone();
    let landed: Vec<f64> = serde_json::from_value(landed).unwrap();
    let landed = [landed[0], landed[1], landed[2]];
    let mut args: Vec<&str> = vec!["--json"];
    args.extend(input);
    let expect = csv(landed);
    let (code, stdout, stderr) = run(&[args.as_slice(), &["--expect", &expect]].concat());
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert_eq!(json(&stdout)["hypotheses"], serde_json::json!([]));
    // 30 cm off: a diagnosis, explained or not.
    let off = csv([landed[0] + 0.3, landed[1], landed[2]]);
    let (code, stdout, stderr) = run(&[args.as_slice(), &["--expect", &off]].concat());
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(!json(&stdout)["hypotheses"].as_array().unwrap().is_empty());
}

/// Two hypotheses the point cannot tell apart: an inverted odometry edge (224.775 m from
/// odom) and a camera mount in millimetres declared as metres (450 m for 0.45 m) both put
/// the camera's origin at 225.225 m. Both say "tie with", neither claims confidence 1, and
/// the mount, whose own unit check fails, ranks first.
#[test]
fn a_tie_is_named_and_broken_by_the_edges_checks() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tie.yaml");
    std::fs::write(
        &file,
        "schema_version: 1\nedges:\n\
         - {parent: odom, child: base_link, static: true, rpy: [0, 0, 0], translation: [224.775, 0, 0]}\n\
         - {parent: base_link, child: camera_link, static: true, rpy: [0, 0, 0], translation: [450, 0, 0]}\n",
    )
    .unwrap();
    let args = |json: bool| {
        let mut v = vec![
            file.to_str().unwrap().to_owned(),
            "--target".into(),
            "odom".into(),
            "--source".into(),
            "camera_link".into(),
            "--at".into(),
            "0".into(),
            "--point".into(),
            "0,0,0".into(),
            "--expect".into(),
            "225.225,0,0".into(),
        ];
        if json {
            v.push("--json".into());
        }
        v
    };
    let text_args = args(false);
    let (code, stdout, stderr) = run(&text_args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 1, "{stdout}{stderr}");
    let first = stdout.lines().nth(1).unwrap();
    assert!(
        first.starts_with("base_link -> camera_link: translation_mm_as_m explains"),
        "{stdout}"
    );
    assert!(first.contains("tie with #2"), "{stdout}");
    assert!(
        first.contains("ranked first as its edge's own checks fail: unit_plausibility"),
        "{stdout}"
    );
    assert!(
        stdout.contains("  2. odom -> base_link: inverted_edge"),
        "{stdout}"
    );
    assert!(!stdout.contains("confidence 1.00"), "{stdout}");
    let json_args = args(true);
    let (_, stdout, _) = run(&json_args.iter().map(String::as_str).collect::<Vec<_>>());
    let doc = json(&stdout);
    let hypotheses = doc["hypotheses"].as_array().unwrap();
    assert_eq!(hypotheses[0]["edge_findings"][0], "unit_plausibility");
    assert_eq!(hypotheses[0]["confidence"], 0.0);
    assert_eq!(hypotheses[1]["confidence"], 0.0);
    assert!(
        hypotheses[1]["tied_with"]
            .as_array()
            .unwrap()
            .contains(&serde_json::json!(1)),
        "{doc}"
    );
    // A robot 1 km across: a 450 m mount is no unit mistake to the checks, so they no
    // longer break the tie and the text says nothing of them.
    let mut big_robot = args(true);
    big_robot.extend(["--robot-extent".to_owned(), "1000".to_owned()]);
    let (_, stdout, _) = run(&big_robot.iter().map(String::as_str).collect::<Vec<_>>());
    let doc = json(&stdout);
    let hypotheses = doc["hypotheses"].as_array().unwrap();
    assert!(
        hypotheses.iter().all(|h| h.get("edge_findings").is_none()),
        "{doc}"
    );
}
