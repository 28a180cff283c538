//! `frame-audit compare A B`: evidence JSON pairs that are equal, made on different
//! inputs, or with different outputs; recordings; bad input. Exit 0 equal, 1 differ, 2
//! bad input.

mod common;

use std::path::{Path, PathBuf};

use common::{json, run};
use frame_audit::check::Tolerances;
use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
use frame_audit::tree::FrameTree;
use frame_audit::{Stamp, Transform};

/// The evidence of one lookup `odom <- camera_link` on a tree whose mount is at `mount_x_m`.
fn record(mount_x_m: f64) -> EvidenceRecord {
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation_m([mount_x_m, 0.0, 0.3])
            .static_edge()
            .authority("robot.urdf")
            .build()
            .unwrap(),
    )
    .unwrap();
    for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
        tree.set_transform(
            &Transform::builder("odom", "base_link")
                .translation_m([x, 0.0, 0.0])
                .stamp(Stamp::from_secs_f64(t_s).unwrap())
                .build()
                .unwrap(),
        )
        .unwrap();
    }
    let at = Stamp::from_secs_f64(1.5).unwrap();
    let probe = [0.5, 0.4, 1.0];
    let trace = tree.lookup_traced("odom", "camera_link", at).unwrap();
    let mut record = EvidenceRecord::new(Tolerances::default(), probe);
    record.lookups.push(LookupEvidence::from_trace(
        &trace,
        QueryTime::At(at.nanos()),
        probe,
        &[],
    ));
    record
}

fn write(dir: &Path, name: &str, record: &EvidenceRecord) -> String {
    let path: PathBuf = dir.join(name);
    record.write_file(&path).unwrap();
    path.display().to_string()
}

#[test]
fn equal_records_exit_zero() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.json", &record(0.12));
    let b = write(dir.path(), "b.json", &record(0.12));
    let out = run(&["compare", &a, &b]);
    assert_eq!(out.status, 0, "{}\n{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("same inputs and configuration: yes"));
    let doc = json(&run(&["compare", "--json", &a, &b]));
    assert_eq!(doc["equal"], true);
    assert_eq!(doc["same_inputs_and_configuration"], true);
    assert_eq!(doc["differences"].as_array().unwrap().len(), 0);
}

#[test]
fn different_inputs_are_named_and_exit_one() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.json", &record(0.12));
    let b = write(dir.path(), "b.json", &record(0.13));
    let out = run(&["compare", &a, &b]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    assert!(
        out.stdout.contains("same inputs and configuration: no"),
        "{}",
        out.stdout
    );
    let doc = json(&run(&["compare", "--json", &a, &b]));
    assert_eq!(doc["equal"], false);
    assert_eq!(doc["same_inputs_and_configuration"], false);
    let kinds: Vec<&str> = doc["differences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"inputs"), "{kinds:?}");
    assert!(kinds.contains(&"outputs"), "{kinds:?}");
    // The mount moved 1 cm: the probe point lands 1 cm apart.
    let outputs = doc["differences"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["kind"] == "outputs")
        .unwrap();
    let distance = outputs["probe_distance_m"].as_f64().unwrap();
    assert!((distance - 0.01).abs() < 1e-9, "{distance}");
}

#[test]
fn different_outputs_on_the_same_inputs_exit_one() {
    let dir = tempfile::tempdir().unwrap();
    let a = record(0.12);
    let mut b = a.clone();
    let output = b.lookups[0].output.as_mut().unwrap();
    output.probe_in_target_m[0] += 0.25;
    let (a, b) = (
        write(dir.path(), "a.json", &a),
        write(dir.path(), "b.json", &b),
    );
    let out = run(&["compare", &a, &b]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    assert!(
        out.stdout.contains("same inputs and configuration: yes"),
        "{}",
        out.stdout
    );
    assert!(out.stdout.contains("outputs: lookup #1"), "{}", out.stdout);
    let doc = json(&run(&["compare", "--json", &a, &b]));
    assert_eq!(doc["same_inputs_and_configuration"], true);
    assert_eq!(doc["equal"], false);
    let differences = doc["differences"].as_array().unwrap();
    assert_eq!(differences.len(), 1, "{differences:?}");
    assert_eq!(differences[0]["kind"], "outputs");
    assert!((differences[0]["probe_distance_m"].as_f64().unwrap() - 0.25).abs() < 1e-12);
}

#[test]
fn other_tolerances_are_a_configuration_difference() {
    let dir = tempfile::tempdir().unwrap();
    let a = record(0.12);
    let mut b = a.clone();
    b.configuration.tolerances.nominal_m = 0.5;
    let (a, b) = (
        write(dir.path(), "a.json", &a),
        write(dir.path(), "b.json", &b),
    );
    let doc = json(&run(&["compare", "--json", &a, &b]));
    assert_eq!(doc["same_inputs_and_configuration"], false);
    assert_eq!(doc["differences"][0]["kind"], "configuration");
}

#[test]
fn bad_input_exits_two() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "good.json", &record(0.12));
    let garbage = dir.path().join("garbage.json");
    std::fs::write(&garbage, "{ not json").unwrap();
    let garbage = garbage.display().to_string();
    let missing = dir.path().join("missing.json").display().to_string();
    for (a, b) in [(&good, &garbage), (&missing, &good)] {
        let out = run(&["compare", a, b]);
        assert_eq!(out.status, 2, "{}", out.stderr);
        assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
        let doc = json(&run(&["compare", "--json", a, b]));
        assert_eq!(doc["ok"], false);
    }
}

#[cfg(feature = "rerun")]
#[test]
fn recordings_are_compared_through_their_evidence() {
    let dir = tempfile::tempdir().unwrap();
    let demo = |mistake: &str, name: &str| {
        let path = dir.path().join(format!("{name}.rrd"));
        let out = run(&[
            "demo",
            "--mistake",
            mistake,
            "--out",
            path.to_str().unwrap(),
        ]);
        assert_eq!(out.status, 0, "{}", out.stderr);
        path.display().to_string()
    };
    // Two runs of the same program on the same inputs.
    let (mm, mm_again, none) = (demo("mm", "mm"), demo("mm", "mm2"), demo("none", "none"));
    let out = run(&["compare", &mm, &mm_again]);
    assert_eq!(out.status, 0, "{}\n{}", out.stdout, out.stderr);
    let doc = json(&run(&["compare", "--json", &mm, &none]));
    assert_eq!(doc["equal"], false);
    assert_eq!(doc["same_inputs_and_configuration"], false);
    assert_eq!(doc["left_lookups"], 30);
    assert_eq!(run(&["compare", &mm, &none]).status, 1);
    // A cut recording: what was read is compared, and the exit says the input is bad.
    let bytes = std::fs::read(&mm).unwrap();
    let cut = dir.path().join("cut.rrd");
    std::fs::write(&cut, &bytes[..bytes.len() * 9 / 10]).unwrap();
    let out = run(&["compare", &mm, cut.to_str().unwrap()]);
    assert_eq!(out.status, 2, "{}", out.stderr);
    assert!(out.stderr.contains("truncated"), "{}", out.stderr);
    // Damaged but whole in length: a message that does not decode makes the record
    // incomplete too, or, when it held the evidence header or a stream header, unreadable with
    // the damage named. Which messages sit where depends on the SDK's batching, so several
    // offsets are tried.
    // (Damage inside a compressed payload can also decode into other values unnoticed:
    // Rerun's format has no checksum. Then the record reads whole.)
    let mut detected = 0;
    for percent in (1..50).step_by(4) {
        let mut damaged = bytes.clone();
        let at = damaged.len() * percent / 100;
        damaged[at..at + 64].fill(0xff);
        let damaged_path = dir.path().join(format!("damaged_{percent}.rrd"));
        std::fs::write(&damaged_path, &damaged).unwrap();
        let out = run(&["compare", "--json", &mm, damaged_path.to_str().unwrap()]);
        assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
        let doc = json(&out);
        match (out.status, doc["incomplete"].as_array()) {
            (2, Some(incomplete)) => {
                assert!(!incomplete.is_empty(), "{doc}");
                detected += 1;
            }
            (2, None) => {
                assert_eq!(doc["ok"], false, "{doc}");
                let message = doc["error"]["message"].as_str().unwrap_or_default();
                assert!(message.contains("damaged_"), "{doc}");
                // The damage took the evidence header, or the header of the recording's
                // stream after the blueprint's, where reading has to stop.
                assert!(
                    message.contains("did not decode") || message.contains("truncated after"),
                    "{doc}"
                );
                detected += 1;
            }
            (0, Some(incomplete)) => assert!(incomplete.is_empty() && doc["equal"] == true),
            (1, Some(incomplete)) => assert!(incomplete.is_empty() && doc["equal"] == false),
            (other, _) => panic!("exit {other} for damage at {percent} %: {doc}"),
        }
    }
    assert!(detected > 0, "no damaged message was reported");
    // A recording from before the evidence rows (`recordings/correct.rrd` as main shipped it
    // before issue 8).
    let older =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/rrd/correct_before_evidence.rrd");
    let out = run(&["compare", &mm, older.to_str().unwrap()]);
    assert_eq!(out.status, 2, "{}", out.stderr);
    assert!(
        out.stderr.contains("without the evidence record"),
        "{}",
        out.stderr
    );
}
