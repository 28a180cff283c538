//! `frame-audit replay`: a recorded case (evidence JSON or the recording itself) re-run
//! with the recorded tolerances reproduces (exit 0); other tolerances change exactly their
//! findings (exit 1); bad input is named (exit 2). `--evidence PATH` writes the JSON.

#![cfg(feature = "rerun")]

mod common;

use std::path::{Path, PathBuf};

use common::{data, json, run};

fn rerun_cli() -> Option<PathBuf> {
    let beside = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/tools/rerun");
    std::env::var_os("FRAME_AUDIT_RERUN_CLI")
        .map(PathBuf::from)
        .into_iter()
        .chain([beside, PathBuf::from("/work/shared/tools/rerun")])
        .find(|p| p.is_file())
}

fn verify(path: &Path) {
    let Some(cli) = rerun_cli() else {
        eprintln!("no Rerun CLI here: {} was not verified", path.display());
        return;
    };
    let out = std::process::Command::new(cli)
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `check` on the tree file with one of each mistake, recorded with its evidence.
fn recorded(dir: &Path) -> (String, String) {
    let rrd = dir.join("check.rrd").display().to_string();
    let evidence = dir.join("check.json").display().to_string();
    let out = run(&[
        "check",
        &data("mistakes.yaml"),
        "--rrd",
        &rrd,
        "--evidence",
        &evidence,
    ]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    (rrd, evidence)
}

#[test]
fn a_replay_of_the_json_or_the_recording_reproduces() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, evidence) = recorded(dir.path());
    let again = dir.path().join("again.rrd");
    let out = run(&[
        "replay",
        &evidence,
        "--json",
        "--rrd",
        &again.display().to_string(),
    ]);
    assert_eq!(out.status, 0, "{}{}", out.stdout, out.stderr);
    let answer = json(&out);
    assert_eq!(answer["reproduced"], true);
    assert!(answer["replayed"].as_u64().unwrap() >= 5, "{answer}");
    verify(&again);
    let out = run(&["replay", &rrd]);
    assert_eq!(out.status, 0, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("reproduced"), "{}", out.stdout);
}

#[test]
fn other_tolerances_change_exactly_their_findings() {
    let dir = tempfile::tempdir().unwrap();
    let (_, evidence) = recorded(dir.path());
    let tolerances = dir.path().join("raise.yaml");
    std::fs::write(&tolerances, "robot_extent_m: 1000.0\n").unwrap();
    let out = run(&[
        "replay",
        &evidence,
        "--tolerances",
        &tolerances.display().to_string(),
        "--json",
    ]);
    assert_eq!(out.status, 1, "{}{}", out.stdout, out.stderr);
    let answer = json(&out);
    let differences = answer["differences"].as_array().unwrap();
    assert!(differences.iter().any(|d| d["kind"] == "configuration"));
    let findings: Vec<&serde_json::Value> = differences
        .iter()
        .filter(|d| d["kind"] == "findings")
        .collect();
    assert!(!findings.is_empty(), "{answer}");
    for d in &findings {
        assert_eq!(d["only_right"].as_array().unwrap().len(), 0, "{d}");
        for gone in d["only_left"].as_array().unwrap() {
            assert_eq!(gone[0], "unit_plausibility", "{d}");
        }
    }
    assert!(
        differences
            .iter()
            .all(|d| d["kind"] == "configuration" || d["kind"] == "findings"),
        "{answer}"
    );
}

#[test]
fn bad_input_is_named_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let (_, evidence) = recorded(dir.path());
    let typo = dir.path().join("typo.yaml");
    std::fs::write(&typo, "robot_extend_m: 1000.0\n").unwrap();
    let out = run(&[
        "replay",
        &evidence,
        "--tolerances",
        &typo.display().to_string(),
    ]);
    assert_eq!(out.status, 2);
    assert!(
        out.stderr.contains("typo.yaml") && out.stderr.contains("robot_extend_m"),
        "{}",
        out.stderr
    );
    let wrong_type = dir.path().join("wrong.json");
    std::fs::write(&wrong_type, "{\"max_age_ns\": \"soon\"}").unwrap();
    let out = run(&[
        "replay",
        &evidence,
        "--tolerances",
        &wrong_type.display().to_string(),
    ]);
    assert_eq!(out.status, 2);
    assert!(out.stderr.contains("max_age_ns"), "{}", out.stderr);
    for (name, text) in [
        ("newer.json", "{\"schema_version\": 9}"),
        ("broken.json", "{\"schema_version\": 1, "),
        ("empty.json", ""),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let out = run(&["replay", &path.display().to_string()]);
        assert_eq!(out.status, 2, "{name}: {}", out.stderr);
        assert!(out.stderr.contains(name), "{name}: {}", out.stderr);
    }
    let out = run(&[
        "replay",
        &dir.path().join("missing.json").display().to_string(),
    ]);
    assert_eq!(out.status, 2);
}

#[test]
fn an_incomplete_or_empty_record_is_not_called_reproduced() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, evidence) = recorded(dir.path());
    // Cut: what was read is replayed, and the exit says the input was incomplete.
    let bytes = std::fs::read(&rrd).unwrap();
    let cut = dir.path().join("cut.rrd");
    std::fs::write(&cut, &bytes[..bytes.len() * 9 / 10]).unwrap();
    let out = run(&["replay", cut.to_str().unwrap(), "--json"]);
    assert_eq!(out.status, 2, "{}{}", out.stdout, out.stderr);
    let answer = json(&out);
    let incomplete = answer["incomplete"].as_array().unwrap();
    assert!(
        incomplete[0].as_str().unwrap().contains("truncated"),
        "{answer}"
    );
    assert!(
        out.stderr.contains("replayed what was read"),
        "{}",
        out.stderr
    );
    // A record with no lookups: nothing reproduced, exit 1.
    let mut record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&evidence).unwrap()).unwrap();
    record["lookups"] = serde_json::json!([]);
    let empty = dir.path().join("no_lookups.json");
    std::fs::write(&empty, record.to_string()).unwrap();
    let out = run(&["replay", empty.to_str().unwrap()]);
    assert_eq!(out.status, 1, "{}{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("nothing replayed"), "{}", out.stdout);
    let out = run(&["replay", empty.to_str().unwrap(), "--json"]);
    assert_eq!(json(&out)["reproduced"], false);
}
