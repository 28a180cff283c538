//! `frame-audit export`: the case of an evidence record or a recording as a tf2/SciPy
//! script and a ROS 2 bag, run on the repository's robots (tree files with their classic
//! mistakes, real arms' URDFs) and on every shipped recording.
//!
//! The scripts run under the interpreter `tests/export/python.rs` finds
//! (`FRAME_AUDIT_TF2_PYTHON`, default Debian's `/usr/bin/python3` with `python3-tf2` and
//! `python3-scipy`).

mod common;
#[path = "../../tests/export/python.rs"]
mod python;

use std::path::{Path, PathBuf};

use common::{data, json, run};

fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn repository(relative: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
        .display()
        .to_string()
}

fn path(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

/// Records `frame-audit lookup FILE ARGS` as evidence in `dir`, exports it, and runs the
/// script; returns what the script printed (`None` without a usable interpreter).
fn lookup_exported(dir: &Path, name: &str, file: &str, args: &[&str]) -> Option<String> {
    let evidence = path(dir, &format!("{name}.json"));
    let mut lookup = vec!["--evidence", evidence.as_str(), "lookup", file];
    lookup.extend_from_slice(args);
    let looked = run(&lookup);
    assert_eq!(looked.status, 0, "{}", looked.stderr);
    let script = path(dir, &format!("{name}.py"));
    let exported = run(&["export", &evidence, "--tf2", &script]);
    assert_eq!(exported.status, 0, "{}", exported.stderr);
    assert!(
        exported
            .stdout
            .contains(&format!("run it with `/usr/bin/python3 {script}`")),
        "{}",
        exported.stdout
    );
    let python = python::tf2_python()?;
    let ran = python::run(&python, &[&script]);
    assert_eq!(ran.status, 0, "{name}:\n{}\n{}", ran.stdout, ran.stderr);
    assert!(
        ran.stdout
            .contains("all 1 lookups agree: tf2, SciPy and frame-audit to 1e-09"),
        "{}",
        ran.stdout
    );
    Some(ran.stdout)
}

#[test]
fn the_robot_files_chains_agree_in_tf2_scipy_and_frame_audit() {
    let dir = scratch();
    let dir = dir.path();
    // A plain chain with an interpolated odometry hop, statics and a mount in millimetres.
    let robot = data("robot.yaml");
    if let Some(out) = lookup_exported(
        dir,
        "robot",
        &robot,
        &[
            "--target",
            "map",
            "--source",
            "camera_optical_frame",
            "--at",
            "1.15",
        ],
    ) {
        assert!(
            out.contains("map_from_camera_optical_frame, at 1.150000000 s, 4 edges"),
            "{out}"
        );
    }
    // The other way round: every hop from parent to child.
    lookup_exported(
        dir,
        "robot_down",
        &robot,
        &[
            "--target",
            "camera_optical_frame",
            "--source",
            "map",
            "--at",
            "1.05",
        ],
    );
    // A static edge alone, at tf2's latest time.
    lookup_exported(
        dir,
        "robot_static",
        &robot,
        &["--target", "base_link", "--source", "camera_optical_frame"],
    );
    // The classic mistakes: millimetres declared as metres, the optical frame read as a
    // body frame, odometry that stopped: tf2 computes the same wrong point.
    lookup_exported(
        dir,
        "mistakes",
        &data("mistakes.yaml"),
        &[
            "--target",
            "map",
            "--source",
            "camera_optical_frame",
            "--at",
            "1.0",
        ],
    );
    // Time travel: the camera at 1.05 s seen from the base at 1.15 s, through the fixed map
    // frame. The command records it (it used to write an empty evidence record), and tf2's
    // lookupTransform with a fixed frame gives the same point.
    if let Some(out) = lookup_exported(
        dir,
        "time_travel",
        &robot,
        &[
            "--target",
            "base_link",
            "--source",
            "camera_optical_frame",
            "--target-time",
            "1.15",
            "--source-time",
            "1.05",
            "--fixed",
            "map",
        ],
    ) {
        assert!(out.contains("fixed frame map"), "{out}");
    }
    // A camera mount stored inverted, at a time between two odometry samples.
    lookup_exported(
        dir,
        "inverted",
        &data("diagnose/inverted_mount.yaml"),
        &["--target", "odom", "--source", "camera_link", "--at", "1.5"],
    );
}

#[test]
fn real_arms_and_robots_from_their_urdfs_agree() {
    let dir = scratch();
    let dir = dir.path();
    for (urdf, target, source) in [
        ("urdf/real/panda.urdf", "panda_link0", "panda_rightfinger"),
        ("urdf/real/ur5.urdf", "world", "tool0"),
        (
            "urdf/real/pr2.urdf",
            "base_link",
            "r_forearm_cam_optical_frame",
        ),
        (
            "urdf/real/talos_full_v2.urdf",
            "torso_2_link",
            "right_sole_link",
        ),
    ] {
        let name = Path::new(urdf)
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        lookup_exported(
            dir,
            &name,
            &data(urdf),
            &["--target", target, "--source", source],
        );
    }
}

#[test]
fn every_shipped_recording_with_lookups_exports_and_agrees() {
    let dir = scratch();
    let dir = dir.path();
    let python = python::tf2_python();
    let mut recordings: Vec<PathBuf> = std::fs::read_dir(repository("recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rrd"))
        .collect();
    recordings.sort();
    let mut agreed = 0;
    let mut refused = 0;
    for rrd in &recordings {
        let name = rrd.file_stem().unwrap().to_string_lossy().into_owned();
        let script = path(dir, &format!("{name}.py"));
        let mcap = path(dir, &format!("{name}.mcap"));
        let exported = run(&[
            "--json",
            "export",
            rrd.to_str().unwrap(),
            "--tf2",
            &script,
            "--mcap",
            &mcap,
        ]);
        let answer = json(&exported);
        if exported.status == 2 {
            // A recording without lookups (a diagnosis): one clear sentence, no panic.
            assert_eq!(answer["ok"], false, "{name}");
            assert!(!exported.stderr.contains("panicked"), "{}", exported.stderr);
            assert!(
                exported.stderr.contains("no evidence record")
                    || exported.stderr.contains("no lookup"),
                "{name}: {}",
                exported.stderr
            );
            assert!(!Path::new(&script).exists());
            refused += 1;
            continue;
        }
        assert_eq!(exported.status, 0, "{name}: {}", exported.stderr);
        let lookups = answer["exported"].as_array().unwrap().len();
        assert!(lookups > 0, "{name}");
        assert_eq!(answer["tf2"], script.as_str());
        assert!(
            answer["mcap"]["tf_messages"].as_u64().unwrap() > 0,
            "{answer}"
        );
        let Some(python) = &python else {
            continue;
        };
        let ran = python::run(python, &[&script]);
        assert_eq!(ran.status, 0, "{name}:\n{}\n{}", ran.stdout, ran.stderr);
        assert!(
            ran.stdout.contains(&format!(
                "all {lookups} lookups agree: tf2, SciPy and frame-audit to 1e-09"
            )),
            "{name}: {}",
            ran.stdout
        );
        agreed += 1;
    }
    assert_eq!(refused, 1, "reach_diagnosis.rrd holds no lookups");
    if python.is_some() {
        assert_eq!(agreed, recordings.len() - 1);
    }
}

#[test]
fn a_tampered_record_makes_the_script_exit_1_naming_the_lookup() {
    let Some(python) = python::tf2_python() else {
        return;
    };
    let dir = scratch();
    let dir = dir.path();
    let evidence = path(dir, "demo.json");
    let replayed = run(&[
        "--evidence",
        &evidence,
        "replay",
        &repository("recordings/demo.rrd"),
    ]);
    assert_eq!(replayed.status, 0, "{}", replayed.stderr);
    let mut record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&evidence).unwrap()).unwrap();
    // Lookup #7's recorded point, 1 micrometre off in z.
    let z = &mut record["lookups"][6]["output"]["probe_in_target_m"][2];
    *z = serde_json::json!(z.as_f64().unwrap() + 1e-6);
    let tampered = path(dir, "tampered.json");
    std::fs::write(&tampered, record.to_string()).unwrap();
    let script = path(dir, "tampered.py");
    assert_eq!(run(&["export", &tampered, "--tf2", &script]).status, 0);
    let ran = python::run(&python, &[&script]);
    assert_eq!(ran.status, 1, "{}\n{}", ran.stdout, ran.stderr);
    assert!(
        ran.stdout.contains(
            "DISAGREE: lookup #7 (lookup, seq 7) odom_from_camera_optical_frame: the point from tf2"
        ),
        "{}",
        ran.stdout
    );
    assert!(
        ran.stdout.contains("differ by 1.000e-06 m"),
        "{}",
        ran.stdout
    );
    assert!(
        ran.stdout.contains("1 of 30 lookups disagree: #7"),
        "{}",
        ran.stdout
    );
}

#[test]
fn the_mcap_reads_back_with_bag_with_the_records_edges() {
    let dir = scratch();
    let dir = dir.path();
    let mcap = path(dir, "stale.mcap");
    let exported = run(&[
        "export",
        &repository("recordings/stale_odometry.rrd"),
        "--mcap",
        &mcap,
    ]);
    assert_eq!(exported.status, 0, "{}", exported.stderr);
    assert!(
        exported.stdout.contains("ros2 bag play"),
        "{}",
        exported.stdout
    );
    let bag = json(&run(&["--json", "bag", &mcap]));
    let edges = bag["edges"].as_array().unwrap();
    let edge = |child: &str| {
        edges
            .iter()
            .find(|e| e["child"] == child)
            .unwrap_or_else(|| panic!("no edge to {child}: {bag}"))
    };
    assert_eq!(edges.len(), 3, "{bag}");
    assert_eq!(edge("camera_link")["static"], true);
    assert_eq!(edge("camera_optical_frame")["static"], true);
    // Odometry stops 1 s into the run (at 1.9 s): the record holds the ten samples its
    // lookups used, each once.
    let odometry = edge("base_link");
    assert_eq!(odometry["static"], false);
    assert_eq!(odometry["count"], 10, "{odometry}");
    assert_eq!(odometry["last_stamp_ns"], 1_900_000_000_i64, "{odometry}");
}

#[test]
fn bad_input_is_refused_with_exit_2_and_a_sentence() {
    let dir = scratch();
    let dir = dir.path();
    let evidence = data("evidence/lookup_robot.json");
    let nothing = run(&["export", &evidence]);
    assert_eq!(nothing.status, 2);
    assert!(
        nothing.stderr.contains("give --tf2 FILE"),
        "{}",
        nothing.stderr
    );

    let checks = run(&[
        "export",
        &data("evidence/check_mistakes.json"),
        "--tf2",
        &path(dir, "x.py"),
    ]);
    assert_eq!(checks.status, 2);
    assert!(
        checks
            .stderr
            .contains("holds no lookup to hand to tf2 (10 records: 8 check, 2 chain)"),
        "{}",
        checks.stderr
    );

    let unwritable = run(&["export", &evidence, "--tf2", "/no/such/dir/case.py"]);
    assert_eq!(unwritable.status, 2);
    assert!(
        unwritable
            .stderr
            .contains("cannot write /no/such/dir/case.py"),
        "{}",
        unwritable.stderr
    );

    let not_evidence = run(&["export", &data("robot.yaml"), "--tf2", &path(dir, "y.py")]);
    assert_eq!(not_evidence.status, 2);
    assert!(
        not_evidence.stderr.contains("not an evidence record"),
        "{}",
        not_evidence.stderr
    );

    for (option, file) in [
        ("--rrd", Some("z.rrd")),
        ("--spawn", None),
        ("--evidence", Some("z.json")),
    ] {
        let script = path(dir, "z.py");
        let mut argv = vec![option];
        let written = file.map(|f| path(dir, f));
        if let Some(written) = &written {
            argv.push(written);
        }
        argv.extend(["export", evidence.as_str(), "--tf2", script.as_str()]);
        let refused = run(&argv);
        assert_eq!(refused.status, 2, "{option}");
        assert!(
            refused
                .stderr
                .contains(&format!("`frame-audit export` cannot honour {option}: ")),
            "{}",
            refused.stderr
        );
        assert!(
            !Path::new(&script).exists(),
            "{option}: the script written anyway"
        );
    }

    let as_json = run(&[
        "--json",
        "export",
        &data("robot.yaml"),
        "--mcap",
        &path(dir, "j.mcap"),
    ]);
    assert_eq!(as_json.status, 2);
    let answer = json(&as_json);
    assert_eq!(answer["ok"], false);
    assert_eq!(answer["error"]["kind"], "invalid_input");
}

#[test]
fn a_truncated_recording_exports_what_was_read_and_exits_2() {
    let dir = scratch();
    let dir = dir.path();
    let bytes = std::fs::read(repository("recordings/demo.rrd")).unwrap();
    let cut = path(dir, "cut.rrd");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let script = path(dir, "cut.py");
    let exported = run(&["--json", "export", &cut, "--tf2", &script]);
    assert_eq!(exported.status, 2, "{}", exported.stderr);
    assert!(
        exported.stderr.contains("is truncated")
            && exported.stderr.contains("exported what was read"),
        "{}",
        exported.stderr
    );
    let answer = json(&exported);
    assert_eq!(answer["ok"], true);
    let lookups = answer["exported"].as_array().unwrap().len();
    assert!(lookups > 0, "{answer}");
    assert!(!answer["incomplete"].as_array().unwrap().is_empty());
    let Some(python) = python::tf2_python() else {
        return;
    };
    let ran = python::run(&python, &[&script]);
    assert_eq!(ran.status, 0, "{}\n{}", ran.stdout, ran.stderr);
}
