//! `check`'s latency budget on the repository's robots: the stale odometry of
//! `mistakes.yaml` moves the probe point 0.4 m (0.2 m/s for 2 s) and is named; every
//! correct robot of `tests/data` (the tree files and the real URDFs) gets no such finding.

mod common;

use common::{data, json, run};
use serde_json::Value;

fn latency_findings(file: &str) -> Vec<Value> {
    let out = run(&["check", &data(file), "--json"]);
    let doc = json(&out);
    doc["findings"]
        .as_array()
        .unwrap_or_else(|| panic!("{file}: {doc}"))
        .iter()
        .filter(|f| f["check"] == "latency_budget")
        .cloned()
        .collect()
}

#[test]
fn stale_odometry_moves_the_probe_point_and_is_named() {
    let found = latency_findings("mistakes.yaml");
    assert!(!found.is_empty());
    for f in &found {
        assert_eq!(f["severity"], "warn");
        assert!((f["measured"].as_f64().unwrap() - 0.4).abs() < 1e-6, "{f}");
        assert_eq!(f["threshold"], 0.01);
        let message = f["message"].as_str().unwrap();
        assert!(
            message.contains("odom_from_base_link is 2000 ms old"),
            "{message}"
        );
    }
}

#[test]
fn a_correct_robot_gets_no_latency_finding() {
    let mut files = vec!["robot.yaml".to_owned()];
    for dir in ["urdf", "urdf/real", "diagnose"] {
        let root = std::path::Path::new(&data(dir)).to_path_buf();
        for entry in std::fs::read_dir(&root).unwrap() {
            let name = entry.unwrap().file_name().to_string_lossy().into_owned();
            // The diagnosis fixtures with a deliberate mistake say so in their names.
            let correct =
                name.ends_with(".urdf") || name.starts_with("correct") || name == "bag_truth.yaml";
            if correct {
                files.push(format!("{dir}/{name}"));
            }
        }
    }
    // robot.yaml, 2 URDFs, 6 real robots' URDFs, 2 correct diagnosis trees.
    assert!(files.len() >= 11, "{files:?}");
    for file in &files {
        assert_eq!(latency_findings(file), Vec::<Value>::new(), "{file}");
    }
}
