//! The sensor audit against ROS tf2 itself: `tests/data/bags/sensors/expected.json` holds,
//! for bags made with rosbags and mcap (not frame-audit), the `"sensors"` entries that
//! Debian's tf2 `BufferCore` gives when the same bags are replayed into it
//! (`tests/bags/tf2_sensor_reference.py`). `frame-audit bag FILE --json`, with the options
//! of each run, must give the same entries: integers and names exactly, milliseconds to
//! 1e-6.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn sensors_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/bags/sensors")
}

/// Where two JSON values differ (`path` names the place), or nothing.
fn differences(path: &str, ours: &Value, tf2: &Value, out: &mut Vec<String>) {
    match (ours, tf2) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for key in keys {
                match (a.get(key), b.get(key)) {
                    (Some(x), Some(y)) => differences(&format!("{path}.{key}"), x, y, out),
                    (x, y) => out.push(format!("{path}.{key}: ours {x:?}, tf2 {y:?}")),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!("{path}: {} entries, tf2 {}", a.len(), b.len()));
            }
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let exact = a.as_i64().zip(b.as_i64()).map(|(x, y)| x == y);
            let close = || {
                a.as_f64()
                    .zip(b.as_f64())
                    .is_some_and(|(x, y)| (x - y).abs() <= 1e-6)
            };
            // Integers (counts, log times) exactly; an integer against a float, or two
            // floats (milliseconds), to 1e-6.
            let same = match (a.is_f64() || b.is_f64(), exact) {
                (false, Some(same)) => same,
                _ => close(),
            };
            if !same {
                out.push(format!("{path}: ours {a}, tf2 {b}"));
            }
        }
        (a, b) => {
            if a != b {
                out.push(format!("{path}: ours {a}, tf2 {b}"));
            }
        }
    }
}

#[test]
fn every_sensor_entry_matches_tf2_replayed_on_the_same_bag() {
    let dir = sensors_dir();
    let text = std::fs::read_to_string(dir.join("expected.json")).expect("expected.json");
    let expected: Value = serde_json::from_str(&text).expect("expected.json is JSON");
    let runs = expected["bags"].as_object().expect("bags");
    assert!(runs.len() >= 10, "{} runs", runs.len());
    let (mut entries, mut messages, mut reasons) = (0, 0, std::collections::BTreeSet::new());
    let mut failures = Vec::new();
    for (key, run) in runs {
        let file = key.split('?').next().unwrap_or(key);
        let mut command = Command::new(env!("CARGO_BIN_EXE_frame-audit"));
        command.arg("bag").arg("--json").arg(dir.join(file));
        command.arg("--wait").arg(run["wait_ms"].to_string());
        command.arg("--cache").arg(run["cache_s"].to_string());
        for target in run["target_frames"].as_array().expect("target_frames") {
            command
                .arg("--target-frame")
                .arg(target.as_str().expect("a frame name"));
        }
        let out = command.output().expect("the binary runs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let report: Value = serde_json::from_str(&stdout)
            .unwrap_or_else(|e| panic!("{key}: not JSON ({e}): {stdout}"));
        let tf2 = &run["sensors"];
        for entry in tf2.as_array().expect("sensors") {
            entries += 1;
            messages += entry["messages"].as_u64().expect("messages");
            for reason in entry["never"].as_object().expect("never").keys() {
                reasons.insert(reason.clone());
            }
        }
        let mut found = Vec::new();
        differences("sensors", &report["sensors"], tf2, &mut found);
        failures.extend(found.into_iter().map(|d| format!("{key}: {d}")));
    }
    eprintln!(
        "compared {entries} entries ({messages} message outcomes) of {} runs with tf2",
        runs.len()
    );
    assert!(failures.is_empty(), "{:#?}", failures);
    // The reference covers every reason tf2 can give, so each was compared.
    for reason in [
        "unknown_frame",
        "no_path",
        "extrapolation_past",
        "extrapolation_future",
        "no_data",
    ] {
        assert!(reasons.contains(reason), "no run shows {reason}");
    }
}

#[test]
fn the_clean_sensor_bags_are_all_ready_with_no_sensor_finding() {
    for file in ["clean.mcap", "clean.db3"] {
        let out = Command::new(env!("CARGO_BIN_EXE_frame-audit"))
            .args(["bag", "--json"])
            .arg(sensors_dir().join(file))
            .output()
            .expect("the binary runs");
        assert_eq!(out.status.code(), Some(0), "{file}");
        let report: Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let sensors = report["sensors"].as_array().expect("sensors");
        assert!(sensors.len() >= 4, "{file}: {sensors:#?}");
        for entry in sensors {
            assert_eq!(entry["ready"], entry["messages"], "{file}: {entry}");
        }
        let findings = report["findings"].as_array().expect("findings");
        assert!(findings.is_empty(), "{file}: {findings:#?}");
    }
}

#[test]
fn bad_sensor_options_are_refused_with_the_flag_and_value() {
    let bag = sensors_dir().join("clean.mcap");
    for (flag, value) in [
        ("--wait", "-5"),
        ("--wait", "NaN"),
        ("--cache", "-1"),
        ("--cache", "inf"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_frame-audit"))
            .arg("bag")
            .arg(&bag)
            .arg(format!("{flag}={value}"))
            .output()
            .expect("the binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {stderr}");
        assert!(
            stderr.contains(flag) && stderr.to_lowercase().contains(&value.to_lowercase()),
            "{flag} {value}: {stderr}"
        );
    }
}
