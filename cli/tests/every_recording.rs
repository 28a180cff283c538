//! Every recording any command writes reads back: `inspect` accepts each and shows what
//! it holds (a bag audit's findings, a diagnosis's edge and mistake), exiting as the
//! command did for findings vs clean; `replay` and `compare` accept those that carry an
//! evidence record and refuse a bag audit's and a diff's with exit 2 and a sentence that
//! says what the file is. And one numbering: `inspect` and `replay` name a lookup by the same number,
//! its place in the evidence record.
#![cfg(feature = "rerun")]

mod common;

use std::path::{Path, PathBuf};

use common::{Run, data, json, run};

/// What a recording-writing run is expected to leave.
struct Case {
    name: &'static str,
    /// The command and its arguments (the recording is given with the global `--rrd`,
    /// or with `--out` for the demo).
    args: Vec<String>,
    /// `recorder`, `bag_audit`, `diagnosis` or `diff`.
    kind: &'static str,
    /// How `inspect` exits on it: as the command did, where the command's exit says
    /// findings vs clean.
    inspect_status: i32,
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| (*x).to_owned()).collect()
}

/// Where the true position of `point_csv` is in `base_link`, from the correct mount.
fn true_point(point_csv: &str) -> String {
    let out = run(&[
        "--json",
        "trace",
        &data("diagnose/correct_mount.yaml"),
        "--target",
        "base_link",
        "--source",
        "camera_link",
        "--point",
        point_csv,
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let landed = &json(&out)["landed_m"];
    (0..3)
        .map(|k| format!("{:.17}", landed[k].as_f64().unwrap()))
        .collect::<Vec<_>>()
        .join(",")
}

fn diagnose_args(file: &str, expect: &str) -> Vec<String> {
    s(&[
        "diagnose",
        &data(file),
        "--target",
        "base_link",
        "--source",
        "camera_link",
        "--point",
        "1,0.2,0.5",
        "--expect",
        expect,
    ])
}

/// `diagnose` on a bag of `tests/bags/make_diagnose_bag.py` (its camera mount in
/// millimetres, or right), with the true point from its robot's true tree.
fn diagnose_bag_args(bag: &str) -> Vec<String> {
    let at = "1700000002000000000ns";
    let out = run(&[
        "--json",
        "trace",
        &data("diagnose/bag_truth.yaml"),
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--at",
        at,
        "--point",
        "0.2,-0.1,2",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let landed = &json(&out)["landed_m"];
    let expect = (0..3)
        .map(|k| format!("{:.17}", landed[k].as_f64().unwrap()))
        .collect::<Vec<_>>()
        .join(",");
    s(&[
        "diagnose",
        &data(bag),
        "--target",
        "map",
        "--source",
        "camera_optical_frame",
        "--at",
        at,
        "--point",
        "0.2,-0.1,2",
        "--expect",
        &expect,
    ])
}

fn cases() -> Vec<Case> {
    let robot = data("robot.yaml");
    let expect = true_point("1,0.2,0.5");
    let lookup = |file: &str| {
        s(&[
            "lookup",
            file,
            "--target",
            "map",
            "--source",
            "camera_optical_frame",
        ])
    };
    vec![
        Case {
            name: "lookup",
            args: lookup(&robot),
            kind: "recorder",
            inspect_status: 0,
        },
        Case {
            name: "check_mistakes",
            args: s(&["check", &data("mistakes.yaml")]),
            kind: "recorder",
            inspect_status: 1,
        },
        Case {
            name: "check_robot",
            args: s(&["check", &robot]),
            kind: "recorder",
            inspect_status: 0,
        },
        Case {
            name: "check_urdf_arm",
            args: s(&["check", &data("urdf/arm.urdf")]),
            kind: "recorder",
            inspect_status: 0,
        },
        Case {
            name: "trace",
            args: s(&[
                "trace",
                &robot,
                "--target",
                "map",
                "--source",
                "camera_optical_frame",
                "--point",
                "0,0,1",
            ]),
            kind: "recorder",
            inspect_status: 0,
        },
        Case {
            name: "tree",
            args: s(&["tree", &robot]),
            kind: "recorder",
            inspect_status: 0,
        },
        Case {
            name: "diagnose_inverted",
            args: diagnose_args("diagnose/inverted_mount.yaml", &expect),
            kind: "diagnosis",
            inspect_status: 1,
        },
        Case {
            name: "diagnose_correct",
            args: diagnose_args("diagnose/correct_mount.yaml", &expect),
            kind: "diagnosis",
            inspect_status: 0,
        },
        Case {
            name: "diagnose_bag",
            args: diagnose_bag_args("bags/diagnose_mm_mount.mcap"),
            kind: "diagnosis",
            inspect_status: 1,
        },
        Case {
            name: "diagnose_bag_correct",
            args: diagnose_bag_args("bags/diagnose_stale_odom.mcap"),
            kind: "diagnosis",
            inspect_status: 0,
        },
        Case {
            name: "bag_clean",
            args: s(&["bag", &data("bags/clean.mcap")]),
            kind: "bag_audit",
            inspect_status: 0,
        },
        Case {
            name: "bag_stall",
            args: s(&["bag", &data("bags/fault_stall.mcap")]),
            kind: "bag_audit",
            inspect_status: 1,
        },
        // A tree file against the bag it was published into: equal, exit 0.
        Case {
            name: "diff_equal",
            args: s(&[
                "diff",
                &data("diff/robot_published.json"),
                &data("diff/robot.mcap"),
            ]),
            kind: "diff",
            inspect_status: 0,
        },
        // A recalibrated camera: a static change, exit 1.
        Case {
            name: "diff_recalibrated",
            args: s(&[
                "diff",
                &data("diff/robot.urdf"),
                &data("diff/robot_recalibrated.urdf"),
            ]),
            kind: "diff",
            inspect_status: 1,
        },
    ]
}

/// Runs `args` recording to `rrd`.
fn record(args: &[String], rrd: &Path) -> Run {
    let mut all = vec!["--rrd".to_owned(), rrd.display().to_string()];
    all.extend(args.iter().cloned());
    let refs: Vec<&str> = all.iter().map(String::as_str).collect();
    run(&refs)
}

fn demo(dir: &Path, mistake: &str) -> PathBuf {
    let path = dir.join(format!("demo_{mistake}.rrd"));
    let out = run(&[
        "demo",
        "--mistake",
        mistake,
        "--out",
        path.to_str().unwrap(),
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    path
}

/// `replay` and `compare` on `rrd` of `kind`: refused with a sentence for a bag audit's
/// and a diff's, accepted otherwise (a recording with lookups reproduces and equals
/// itself).
fn replay_and_compare(name: &str, rrd: &Path, kind: &str, lookups: u64) {
    let file = rrd.to_str().unwrap();
    let replayed = run(&["replay", file]);
    let compared = run(&["compare", file, file]);
    let refused_as = match kind {
        "bag_audit" => Some("a bag audit's recording"),
        "diff" => Some("a diff's recording"),
        _ => None,
    };
    if let Some(what) = refused_as {
        for (command, out) in [("replay", &replayed), ("compare", &compared)] {
            assert_eq!(out.status, 2, "{name} {command}: {}", out.stderr);
            for words in [file, what, "no evidence record", "inspect"] {
                assert!(
                    out.stderr.contains(words),
                    "{name} {command}: {words}: {}",
                    out.stderr
                );
            }
            assert!(
                !out.stderr.contains("not one frame-audit made"),
                "{}",
                out.stderr
            );
        }
        return;
    }
    let replay_status = if lookups > 0 { 0 } else { 1 };
    assert_eq!(
        replayed.status, replay_status,
        "{name} replay: {}{}",
        replayed.stdout, replayed.stderr
    );
    assert_eq!(
        compared.status, 0,
        "{name} compare: {}{}",
        compared.stdout, compared.stderr
    );
}

#[test]
fn inspect_reads_every_commands_recording_and_exits_as_the_command_did() {
    let dir = tempfile::tempdir().unwrap();
    for case in cases() {
        let rrd = dir.path().join(format!("{}.rrd", case.name));
        let made = record(&case.args, &rrd);
        assert!(
            rrd.exists(),
            "{}: no recording: {}{}",
            case.name,
            made.stdout,
            made.stderr
        );
        let file = rrd.to_str().unwrap();
        let text = run(&["inspect", file]);
        assert_eq!(
            text.status, case.inspect_status,
            "{}: {}{}",
            case.name, text.stdout, text.stderr
        );
        // Where the command's exit tells findings from clean, inspect agrees with it.
        assert_eq!(made.status, case.inspect_status, "{}", case.name);
        let out = run(&["inspect", "--json", file]);
        assert_eq!(out.status, case.inspect_status, "{}", case.name);
        let doc = json(&out);
        assert_eq!(doc["ok"], true, "{}", case.name);
        assert_eq!(doc["kind"], case.kind, "{}: {doc}", case.name);
        assert!(
            !doc["frames"].as_array().unwrap().is_empty(),
            "{}: no frames",
            case.name
        );
        // A diff's recording draws its two trees; it holds no tree rows of edges.
        assert_eq!(
            doc["edges"].as_array().unwrap().is_empty(),
            case.kind == "diff",
            "{}: edges",
            case.name
        );
        assert_eq!(doc["diff"].is_null(), case.kind != "diff", "{}", case.name);
        let lookups = doc["lookups"].as_u64().unwrap();
        // `diagnose` records the lookup it diagnoses, so its hops are on the first screen.
        let expect_lookups = matches!(case.name, "lookup" | "trace")
            || case.name.starts_with("check")
            || case.name.starts_with("diagnose");
        assert_eq!(
            lookups > 0,
            expect_lookups,
            "{}: {lookups} lookups",
            case.name
        );
        replay_and_compare(case.name, &rrd, case.kind, lookups);
    }
}

#[test]
fn inspect_reads_the_demos_and_a_replays_recording() {
    let dir = tempfile::tempdir().unwrap();
    for (mistake, status) in [("mm", 1), ("none", 0)] {
        let path = demo(dir.path(), mistake);
        let out = run(&["inspect", "--json", path.to_str().unwrap()]);
        assert_eq!(out.status, status, "{mistake}: {}", out.stderr);
        assert_eq!(json(&out)["kind"], "recorder");
        replay_and_compare(mistake, &path, "recorder", 30);
        // The replay's own recording reads back the same, and replays again.
        let again = dir.path().join(format!("replayed_{mistake}.rrd"));
        let replayed = run(&[
            "--rrd",
            again.to_str().unwrap(),
            "replay",
            path.to_str().unwrap(),
        ]);
        assert_eq!(replayed.status, 0, "{}{}", replayed.stdout, replayed.stderr);
        let out = run(&["inspect", "--json", again.to_str().unwrap()]);
        assert_eq!(out.status, status, "{mistake} replayed: {}", out.stderr);
        assert_eq!(json(&out)["lookups"], 30);
        replay_and_compare(mistake, &again, "recorder", 30);
    }
}

/// The fields a bag finding has in `bag --json` and in `inspect --json`'s `bag_findings`.
fn finding_key(f: &serde_json::Value) -> (String, String, String, String, u64, String, i64) {
    (
        f["check"].as_str().unwrap().to_owned(),
        f["severity"].as_str().unwrap().to_owned(),
        f["parent"].as_str().unwrap().to_owned(),
        f["child"].as_str().unwrap().to_owned(),
        f["count"].as_u64().unwrap(),
        f["message"].as_str().unwrap().to_owned(),
        f["first_log_time_ns"].as_i64().unwrap(),
    )
}

#[test]
fn a_bag_recording_shows_the_audits_findings_and_edges() {
    let dir = tempfile::tempdir().unwrap();
    let bags = [
        "clean.mcap",
        "fault_stall.mcap",
        "fault_cycle.mcap",
        "fault_static_and_dynamic.mcap",
        "fault_frame_not_in_tree.mcap",
        "fault_clock_domain.mcap",
        "static_changed_db3.db3",
    ];
    for bag in bags {
        let rrd = dir.path().join(format!("{bag}.rrd"));
        let audit = run(&[
            "--json",
            "--rrd",
            rrd.to_str().unwrap(),
            "bag",
            &data(&format!("bags/{bag}")),
        ]);
        assert!(audit.status <= 1, "{bag}: {}", audit.stderr);
        let audit_doc = json(&audit);
        let inspected = run(&["inspect", "--json", rrd.to_str().unwrap()]);
        assert_eq!(
            inspected.status, audit.status,
            "{bag}: {}",
            inspected.stderr
        );
        let doc = json(&inspected);
        let mut want: Vec<_> = audit_doc["findings"]
            .as_array()
            .unwrap()
            .iter()
            .map(finding_key)
            .collect();
        let mut got: Vec<_> = doc["bag_findings"]
            .as_array()
            .unwrap()
            .iter()
            .map(finding_key)
            .collect();
        want.sort();
        got.sort();
        assert_eq!(got, want, "{bag}");
        // The clean robot has only advice (its points wait for their tf: sensor_late at
        // info), every fault bag a warning.
        assert_eq!(audit.status == 0, bag == "clean.mcap", "{bag}");
        let mut want_edges: Vec<(String, String, u64)> = audit_doc["edges"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                (
                    e["parent"].as_str().unwrap().to_owned(),
                    e["child"].as_str().unwrap().to_owned(),
                    e["count"].as_u64().unwrap(),
                )
            })
            .collect();
        let mut got_edges: Vec<(String, String, u64)> = doc["edges"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                (
                    e["parent"].as_str().unwrap().to_owned(),
                    e["child"].as_str().unwrap().to_owned(),
                    e["inserts"].as_u64().unwrap(),
                )
            })
            .collect();
        want_edges.sort();
        got_edges.sort();
        assert_eq!(got_edges, want_edges, "{bag}");
        // The text names each finding's check and edge.
        let text = run(&["inspect", rrd.to_str().unwrap()]);
        for f in audit_doc["findings"].as_array().unwrap() {
            assert!(
                text.stdout.contains(f["check"].as_str().unwrap()),
                "{bag}: {}",
                text.stdout
            );
        }
    }
}

#[test]
fn a_diagnosis_recording_names_the_edge_and_the_mistake() {
    let dir = tempfile::tempdir().unwrap();
    let expect = true_point("1,0.2,0.5");
    let rrd = dir.path().join("diagnosis.rrd");
    let mut args = vec!["--json".to_owned()];
    args.extend(diagnose_args("diagnose/inverted_mount.yaml", &expect));
    let diagnosed = record(&args, &rrd);
    assert_eq!(diagnosed.status, 1, "{}", diagnosed.stderr);
    let best = json(&diagnosed)["hypotheses"][0].clone();
    let out = run(&["inspect", "--json", rrd.to_str().unwrap()]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    let doc = json(&out);
    let diagnosis = &doc["diagnosis"];
    assert_eq!(diagnosis["severity"], "warn", "{diagnosis}");
    let first = &diagnosis["hypotheses"][0];
    for key in ["parent", "child", "mistake"] {
        assert_eq!(first[key], best[key], "{key}: {diagnosis}");
    }
    let text = run(&["inspect", rrd.to_str().unwrap()]);
    let named = format!(
        "the edge: {} -> {}, the mistake: {}",
        best["parent"].as_str().unwrap(),
        best["child"].as_str().unwrap(),
        best["mistake"].as_str().unwrap()
    );
    assert!(text.stdout.contains(&named), "{}", text.stdout);

    // The same point through the correct mount: no diagnosis, a clean recording.
    let clean = dir.path().join("no_diagnosis.rrd");
    let out = record(
        &diagnose_args("diagnose/correct_mount.yaml", &expect),
        &clean,
    );
    assert_eq!(out.status, 0, "{}", out.stderr);
    let out = run(&["inspect", "--json", clean.to_str().unwrap()]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    assert_eq!(json(&out)["diagnosis"]["severity"], "info");
}

#[test]
fn inspect_and_replay_name_the_same_lookup_by_the_same_number() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("check.rrd");
    let evidence = dir.path().join("check.json");
    let out = run(&[
        "--rrd",
        rrd.to_str().unwrap(),
        "--evidence",
        evidence.to_str().unwrap(),
        "check",
        &data("mistakes.yaml"),
    ]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    // The numbers by definition: 1-based positions in the evidence record of the lookups
    // with the unit mistake.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&evidence).unwrap()).unwrap();
    let by_record: Vec<i64> = record["lookups"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            l["failures"]
                .as_array()
                .unwrap()
                .iter()
                .any(|f| f["check"] == "unit_plausibility")
        })
        .map(|(i, _)| i as i64 + 1)
        .collect();
    assert!(!by_record.is_empty());

    let inspected = json(&run(&["inspect", "--json", rrd.to_str().unwrap()]));
    let by_inspect: Vec<i64> = inspected["failing_lookups"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| {
            l["checks"]
                .as_array()
                .unwrap()
                .iter()
                .any(|c| c == "unit_plausibility")
        })
        .map(|l| l["lookup"].as_i64().unwrap())
        .collect();
    assert_eq!(by_inspect, by_record);

    // A robot large enough for the mistaken mount: the replay no longer finds it, and
    // names the lookups it changed.
    let tolerances = dir.path().join("large.yaml");
    std::fs::write(&tolerances, "robot_extent_m: 1000.0\n").unwrap();
    let args = [
        "replay",
        rrd.to_str().unwrap(),
        "--tolerances",
        tolerances.to_str().unwrap(),
    ];
    let replayed = run(&args);
    assert_eq!(replayed.status, 1, "{}", replayed.stderr);
    let mut json_args = vec!["--json"];
    json_args.extend(args);
    let replayed_doc = json(&run(&json_args));
    let by_replay: Vec<i64> = replayed_doc["differences"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["kind"] == "findings")
        .map(|d| d["lookup"].as_i64().unwrap())
        .collect();
    assert_eq!(by_replay, by_record);
    let text = run(&["inspect", rrd.to_str().unwrap()]);
    for n in &by_record {
        assert!(
            replayed
                .stdout
                .contains(&format!("lookup #{n}: no longer found: unit_plausibility")),
            "{}",
            replayed.stdout
        );
        assert!(text.stdout.contains(&format!("#{n} at")), "{}", text.stdout);
    }
}

#[test]
fn recordings_without_evidence_are_refused_with_what_they_are() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // A diagnosis logged by a program without a recorder, and a recorder's from a
    // version that wrote no evidence rows: both read back with inspect.
    for (file, what) in [
        ("recordings/reach_diagnosis.rrd", "a diagnosis recording"),
        (
            "tests/data/rrd/correct_before_evidence.rrd",
            "without the evidence record",
        ),
    ] {
        let path = root.join(file);
        let path = path.to_str().unwrap();
        let inspected = run(&["inspect", path]);
        assert!(inspected.status <= 1, "{file}: {}", inspected.stderr);
        for out in [run(&["replay", path]), run(&["compare", path, path])] {
            assert_eq!(out.status, 2, "{file}: {}", out.stderr);
            for words in [path, what, "frame-audit inspect"] {
                assert!(
                    out.stderr.contains(words),
                    "{file}: {words}: {}",
                    out.stderr
                );
            }
        }
    }
}

#[test]
fn a_file_finding_in_a_recording_makes_inspect_exit_as_check_did() {
    // A joint the user set past its limit is a finding of the file, logged as the
    // program's own line: `check` exits 1 on it, and so must `inspect` of its recording.
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("arm_joint.rrd");
    let args = s(&[
        "check",
        &data("urdf/arm.urdf"),
        "--joint",
        "shoulder_pan_joint=6.29",
    ]);
    let made = record(&args, &rrd);
    assert_eq!(made.status, 1, "{}", made.stderr);
    let rrd = rrd.display().to_string();
    let out = run(&["inspect", "--json", &rrd]);
    assert_eq!(out.status, 1, "{}", out.stdout);
    let doc = json(&out);
    let lines = doc["program_lines"].as_array().expect("program_lines");
    assert!(
        lines
            .iter()
            .any(|l| l["severity"] == "warn" && l["text"].as_str().unwrap().contains("joint_limit")),
        "{doc}"
    );
    // The same file without the joint is clean on both sides.
    let clean = dir.path().join("arm.rrd");
    assert_eq!(
        record(&s(&["check", &data("urdf/arm.urdf")]), &clean).status,
        0
    );
    assert_eq!(run(&["inspect", &clean.display().to_string()]).status, 0);
}

#[test]
fn checks_the_command_runs_itself_reach_its_recording() {
    // `check` compares a sample with its `composed_from` product (the `nominal` check)
    // outside the recorder; the recording must still hold what the report says.
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("mistakes.rrd");
    let made = record(&s(&["check", &data("mistakes.yaml"), "--json"]), &rrd);
    let printed = json(&made).to_string();
    assert!(printed.contains("\"nominal\""), "{printed}");
    let doc = json(&run(&["inspect", "--json", &rrd.display().to_string()]));
    let checks: Vec<&str> = doc["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|g| g["check"].as_str())
        .collect();
    assert!(checks.contains(&"nominal"), "{checks:?}");
}

#[test]
fn a_file_whose_only_fault_is_an_angle_in_degrees_inspects_as_check_exited() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("degrees.yaml");
    std::fs::write(
        &file,
        "schema_version: 1\nedges:\n\
         \x20 - {parent: base_link, child: camera_link, static: true, rpy: [0, 15, 0], translation: [0.1, 0, 0.3]}\n",
    )
    .unwrap();
    let rrd = dir.path().join("degrees.rrd");
    let made = record(&s(&["check", file.to_str().unwrap()]), &rrd);
    assert_eq!(made.status, 1, "{}{}", made.stdout, made.stderr);
    let out = run(&["inspect", "--json", &rrd.display().to_string()]);
    assert_eq!(out.status, 1, "{}", out.stdout);
    assert!(out.stdout.contains("degrees_as_radians"), "{}", out.stdout);
}

#[test]
fn a_diff_recording_shows_its_sides_and_the_lines_diff_printed() {
    let dir = tempfile::tempdir().unwrap();
    let (left, right) = (
        data("diff/robot_recalibrated.urdf"),
        data("diff/robot_reparented.urdf"),
    );
    let rrd = dir.path().join("diff.rrd");
    let file = rrd.to_str().unwrap();
    let made = run(&["--json", "--rrd", file, "diff", &left, &right]);
    assert_eq!(made.status, 1, "{}", made.stderr);
    let answer = json(&made);
    let out = run(&["inspect", "--json", file]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    let doc = json(&out);
    assert_eq!(doc["kind"], "diff");
    let diff = &doc["diff"];
    for side in ["left", "right"] {
        assert_eq!(diff[side]["path"], answer[side]["path"], "{diff}");
        assert_eq!(diff[side]["kind"], "urdf", "{diff}");
        let frames = diff[side]["frames"].as_array().unwrap();
        assert!(frames.contains(&"laser".into()), "{side}: {frames:?}");
    }
    // The lines are the differences diff gave, in its order, with its words.
    let fields = |list: &serde_json::Value| -> Vec<(String, String, String)> {
        list.as_array()
            .unwrap()
            .iter()
            .map(|d| {
                let text = |k: &str| d[k].as_str().unwrap().to_owned();
                (text("severity"), text("kind"), text("message"))
            })
            .collect()
    };
    let lines = fields(&diff["differences"]);
    assert_eq!(lines, fields(&answer["differences"]));
    assert_eq!(lines[0].1, "reparented", "{lines:?}");
    // A person sees the sides and the lines.
    let text = run(&["inspect", file]);
    assert_eq!(text.status, 1);
    for words in [
        left.as_str(),
        right.as_str(),
        "differences: 2",
        "reparented",
        "static_changed",
        &lines[1].2,
    ] {
        assert!(text.stdout.contains(words), "{words}: {}", text.stdout);
    }
    // An equal pair's recording: no line, exit 0.
    let same = dir.path().join("same.rrd");
    let made = run(&["--rrd", same.to_str().unwrap(), "diff", &left, &left]);
    assert_eq!(made.status, 0, "{}", made.stderr);
    let out = run(&["inspect", "--json", same.to_str().unwrap()]);
    assert_eq!(out.status, 0, "{}", out.stdout);
    assert_eq!(json(&out)["diff"]["differences"], serde_json::json!([]));
}

#[test]
fn a_recording_of_rerun_entities_only_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.rrd");
    {
        let rec = rerun::RecordingStreamBuilder::new("some_other_app")
            .save(&path)
            .unwrap();
        rec.flush_blocking().unwrap();
    }
    let out = run(&["inspect", path.to_str().unwrap()]);
    assert_eq!(out.status, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("not one frame-audit made"),
        "{}",
        out.stderr
    );
    assert!(!out.stderr.contains("for example"), "{}", out.stderr);
    assert!(out.stderr.contains("only Rerun's own"), "{}", out.stderr);
}
