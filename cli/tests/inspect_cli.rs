//! `frame-audit inspect`: the real binary on recordings the demo writes (a unit mistake,
//! a correct run), on those cut at many offsets, random bytes, an empty file, a recording
//! made by Python's rerun-sdk, and the recordings committed from older runs.
#![cfg(feature = "rerun")]

mod common;

use std::path::{Path, PathBuf};

use common::{json, run};

fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary directory")
}

/// A demo recording with `mistake` injected (30 audited lookups).
fn demo(dir: &Path, mistake: &str) -> PathBuf {
    let path = dir.join(format!("{mistake}.rrd"));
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

fn repo(relative: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
        .display()
        .to_string()
}

#[test]
fn a_unit_mistake_is_one_line_per_check_and_names_the_faulty_hop() {
    let dir = temp_dir();
    let path = demo(dir.path(), "mm");
    let out = run(&["inspect", path.to_str().unwrap()]);
    assert_eq!(out.status, 1, "{}\n{}", out.stdout, out.stderr);
    assert!(out.stdout.contains("lookups: 30"), "{}", out.stdout);
    // Thirty repeats, one line, with the count.
    let unit_lines: Vec<&str> = out
        .stdout
        .lines()
        .filter(|l| l.contains("unit_plausibility") && l.contains("base_link_from_camera_link"))
        .filter(|l| !l.contains("first:"))
        .filter(|l| !l.contains("lookups ("))
        .collect();
    assert_eq!(unit_lines.len(), 1, "{}", out.stdout);
    assert!(unit_lines[0].contains(" 30 "), "{}", unit_lines[0]);
    assert!(
        out.stdout
            .contains("first faulty hop 2: base_link -> camera_link"),
        "{}",
        out.stdout
    );
    for frame in ["odom", "base_link", "camera_link", "camera_optical_frame"] {
        assert!(out.stdout.contains(frame), "{frame}");
    }
}

#[test]
fn json_holds_the_groups_and_every_failing_lookup() {
    let dir = temp_dir();
    let path = demo(dir.path(), "mm");
    let out = run(&["inspect", "--json", path.to_str().unwrap()]);
    assert_eq!(out.status, 1, "{}", out.stderr);
    let doc = json(&out);
    assert_eq!(doc["ok"], true);
    assert_eq!(doc["truncation"], serde_json::Value::Null);
    assert_eq!(doc["lookups"], 30);
    assert_eq!(doc["frames"].as_array().unwrap().len(), 4);
    assert_eq!(doc["edges"].as_array().unwrap().len(), 3);
    let groups = doc["findings"].as_array().unwrap();
    let unit = groups
        .iter()
        .find(|g| g["check"] == "unit_plausibility")
        .expect("a unit_plausibility group");
    assert_eq!(unit["child"], "camera_link");
    assert_eq!(unit["count"], 30);
    assert_eq!(unit["lookups"], 30);
    assert_eq!(unit["first"]["lookup"], 1);
    assert_eq!(unit["last"]["lookup"], 30);
    let failing = doc["failing_lookups"].as_array().unwrap();
    assert_eq!(failing.len(), 30);
    for lookup in failing {
        let hop = &lookup["faulty_hop"];
        assert_eq!(hop["parent"], "base_link", "{lookup}");
        assert_eq!(hop["child"], "camera_link", "{lookup}");
        // By residual, or as the recorder itself judged it (newer recordings say).
        assert!(
            hop["basis"] == "residual" || hop["basis"] == "recorded",
            "{lookup}"
        );
        assert!(hop["residual_m"].as_f64().unwrap() > 1.0, "{lookup}");
    }
    assert!(doc["evidence_rows"].as_u64().unwrap() > 30);
}

#[test]
fn a_correct_run_exits_zero() {
    let dir = temp_dir();
    let path = demo(dir.path(), "none");
    let out = run(&["inspect", "--json", path.to_str().unwrap()]);
    assert_eq!(out.status, 0, "{}\n{}", out.stdout, out.stderr);
    let doc = json(&out);
    assert_eq!(doc["lookups"], 30);
    assert_eq!(doc["failing_lookups"].as_array().unwrap().len(), 0);
}

#[test]
fn a_truncated_recording_reports_what_was_read_and_exits_two() {
    let dir = temp_dir();
    let path = demo(dir.path(), "mm");
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.rrd");
    let mut previous = 0;
    let mut partial = 0;
    for i in 0..10 {
        let offset = bytes.len() * (2 * i + 1) / 20;
        std::fs::write(&cut, &bytes[..offset]).unwrap();
        let out = run(&["inspect", "--json", cut.to_str().unwrap()]);
        assert_eq!(out.status, 2, "at {offset}: {}", out.stderr);
        assert!(
            !out.stderr.contains("panicked"),
            "at {offset}: {}",
            out.stderr
        );
        assert!(
            out.stderr.contains("truncated"),
            "at {offset}: {}",
            out.stderr
        );
        let doc = json(&out);
        if doc["ok"] == true {
            let lookups = doc["lookups"].as_u64().unwrap();
            assert!(
                lookups <= 30 && lookups >= previous,
                "at {offset}: {lookups}"
            );
            previous = lookups;
            assert_eq!(doc["truncation"]["total_bytes"], offset);
            assert!(doc["truncation"]["read_bytes"].as_u64().unwrap() <= offset as u64);
            partial += 1;
        } else {
            assert_eq!(doc["error"]["kind"], "truncated", "at {offset}");
            assert_eq!(previous, 0, "at {offset}");
        }
    }
    assert!(partial >= 5, "{partial} of 10 cuts gave a partial report");
    // The text form says it too.
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).unwrap();
    let out = run(&["inspect", cut.to_str().unwrap()]);
    assert_eq!(out.status, 2);
    assert!(out.stdout.contains("TRUNCATED"), "{}", out.stdout);
}

#[test]
fn files_that_are_not_frame_audit_recordings_exit_two_with_a_clear_message() {
    let dir = temp_dir();
    let random = dir.path().join("random.rrd");
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let bytes: Vec<u8> = (0..2048)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 24) as u8
        })
        .collect();
    std::fs::write(&random, bytes).unwrap();
    let empty = dir.path().join("empty.rrd");
    std::fs::write(&empty, b"").unwrap();
    let other = repo("tests/data/rrd/other_program.rrd");
    let missing = dir.path().join("missing.rrd");
    for (path, kind, words) in [
        (
            random.display().to_string(),
            "not_rrd",
            "not a Rerun recording",
        ),
        (empty.display().to_string(), "not_rrd", "empty"),
        (other, "not_frame_audit", "not one frame-audit made"),
        (missing.display().to_string(), "unreadable", "cannot read"),
    ] {
        let out = run(&["inspect", &path]);
        assert_eq!(out.status, 2, "{path}: {}", out.stderr);
        assert!(out.stderr.contains(words), "{path}: {}", out.stderr);
        assert!(out.stderr.contains(&path), "{path}: {}", out.stderr);
        assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
        let out = run(&["inspect", "--json", &path]);
        assert_eq!(out.status, 2);
        let doc = json(&out);
        assert_eq!(doc["ok"], false);
        assert_eq!(doc["error"]["kind"], kind, "{path}");
    }
}

#[test]
fn the_committed_recordings_of_older_runs_are_inspected() {
    for (name, status) in [
        ("correct", 0),
        ("inverted_mount", 1),
        ("optical_as_body", 1),
        ("stale_odometry", 1),
        ("demo", 1),
    ] {
        let path = repo(&format!("recordings/{name}.rrd"));
        let out = run(&["inspect", "--json", &path]);
        assert_eq!(out.status, status, "{name}: {}", out.stderr);
        let doc = json(&out);
        assert_eq!(doc["lookups"], 30, "{name}");
        let failing = doc["failing_lookups"].as_array().unwrap();
        if status == 1 {
            assert!(!failing.is_empty(), "{name}");
            assert!(
                failing.iter().all(|l| !l["faulty_hop"].is_null()),
                "{name}: {failing:?}"
            );
        } else {
            assert!(failing.is_empty(), "{name}");
        }
    }
}

#[test]
fn recording_flags_are_refused_rather_than_ignored() {
    let path = repo("recordings/correct.rrd");
    let out = run(&["inspect", "--rrd", "/nonexistent/out.rrd", &path]);
    assert_eq!(out.status, 2);
    assert!(out.stderr.contains("cannot honour --rrd"), "{}", out.stderr);
}
