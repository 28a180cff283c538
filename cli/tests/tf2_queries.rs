//! `lookup --queries` against Debian's tf2 0.7.6: every scenario of the committed fixture
//! (`tests/fixtures/tf2_reference.json`, made by `tests/tf2/generate_fixtures.py`) whose
//! inserts a tree file can state is written as a tree file, its lookups as a queries file,
//! and each answer line must match tf2's to 1e-9, stamp and error kind included.

mod common;

use std::collections::BTreeMap;

use common::{numbers, run};
use serde_json::{Value, json};

const TOLERANCE: f64 = 1e-9;

fn fixture() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/tf2_reference.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The accepted inserts as a tree file: one edge per parent/child pair, a static edge
/// with its last value (tf2 replaces static values), a dynamic edge with all samples.
fn tree_file(scenario: &Value) -> Value {
    let mut edges: BTreeMap<(String, String), (bool, Vec<Value>)> = BTreeMap::new();
    let mut order: Vec<(String, String)> = Vec::new();
    for insert in scenario["inserts"].as_array().unwrap() {
        if insert["accepted"] != true {
            continue;
        }
        let key = (
            insert["parent"].as_str().unwrap().to_owned(),
            insert["child"].as_str().unwrap().to_owned(),
        );
        let is_static = insert["static"].as_bool().unwrap();
        let sample = json!({
            "stamp_ns": insert["stamp_ns"],
            "quat_xyzw": insert["rotation_xyzw"],
            "translation": insert["translation"],
        });
        let entry = edges.entry(key.clone()).or_insert_with(|| {
            order.push(key.clone());
            (is_static, Vec::new())
        });
        if is_static {
            entry.1 = vec![sample];
        } else {
            entry.1.push(sample);
        }
    }
    let edges: Vec<Value> = order
        .iter()
        .map(|key| {
            let (is_static, samples) = &edges[key];
            let mut edge = json!({"parent": key.0, "child": key.1, "authority": "gen"});
            if *is_static {
                let sample = &samples[0];
                edge["static"] = json!(true);
                edge["quat_xyzw"] = sample["quat_xyzw"].clone();
                edge["translation"] = sample["translation"].clone();
                edge["stamp_ns"] = sample["stamp_ns"].clone();
            } else {
                edge["samples"] = json!(samples);
            }
            edge
        })
        .collect();
    json!({"schema_version": 1, "edges": edges})
}

/// tf2 spells "latest" as time 0.
fn at(time_ns: &Value) -> Value {
    if time_ns == 0 {
        json!("latest")
    } else {
        time_ns.clone()
    }
}

/// The query line for a fixture lookup, or None for what is not a lookup or hits a
/// documented difference from tf2 (leading slashes; an unknown frame against itself).
fn query_line(q: &Value, known: &[String]) -> Option<Value> {
    let kind = q["kind"].as_str()?;
    let frames: Vec<&str> = ["target", "source", "fixed"]
        .iter()
        .filter_map(|k| q.get(*k).and_then(Value::as_str))
        .collect();
    if frames
        .iter()
        .any(|f| f.starts_with('/') || f.contains("double_slash"))
    {
        return None;
    }
    if q["target"] == q["source"] && !known.iter().any(|k| q["target"] == k.as_str()) {
        return None;
    }
    match kind {
        "lookup" => {
            Some(json!({"target": q["target"], "source": q["source"], "at": at(&q["time_ns"])}))
        }
        "lookup_full" => Some(json!({
            "target": q["target"], "target_at": at(&q["target_time_ns"]),
            "source": q["source"], "source_at": at(&q["source_time_ns"]), "fixed": q["fixed"],
        })),
        _ => None,
    }
}

fn kinds_for(tf2_error: &str) -> &'static [&'static str] {
    match tf2_error {
        "lookup" => &["unknown_frame"],
        "connectivity" => &["no_path"],
        "extrapolation_past" => &["extrapolation_past"],
        "extrapolation_future" => &["extrapolation_future"],
        // tf2's single-sample case does not say which side.
        "extrapolation" => &["extrapolation_past", "extrapolation_future"],
        "invalid_argument" => &["invalid_input", "unknown_frame"],
        _ => &[],
    }
}

#[test]
fn queries_match_tf2() {
    let fixture = fixture();
    let dir = tempfile::tempdir().unwrap();
    let mut compared = 0;
    for name in [
        "chain_10",
        "branching_tree",
        "static_only",
        "interpolation",
        "time_travel",
        "errors",
        "wide_tree",
    ] {
        let scenario = fixture["scenarios"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["name"] == name)
            .unwrap();
        let file = tree_file(scenario);
        let known: Vec<String> = file["edges"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|e| {
                [
                    e["parent"].as_str().unwrap().to_owned(),
                    e["child"].as_str().unwrap().to_owned(),
                ]
            })
            .collect();
        let tree_path = dir.path().join(format!("{name}.json"));
        std::fs::write(&tree_path, file.to_string()).unwrap();
        let asked: Vec<(&Value, Value)> = scenario["queries"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|q| query_line(q, &known).map(|line| (q, line)))
            .collect();
        let queries_path = dir.path().join(format!("{name}.jsonl"));
        let lines: Vec<String> = asked.iter().map(|(_, line)| line.to_string()).collect();
        std::fs::write(&queries_path, lines.join("\n") + "\n").unwrap();
        let out = run(&[
            "lookup",
            tree_path.to_str().unwrap(),
            "--queries",
            queries_path.to_str().unwrap(),
        ]);
        assert!(out.status == 0 || out.status == 1, "{name}: {}", out.stderr);
        let answers: Vec<Value> = out
            .stdout
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(answers.len(), asked.len(), "{name}: one answer per query");
        for ((q, line), answer) in asked.iter().zip(&answers) {
            let expect = &q["expect"];
            let context = format!("{name}: {line} -> {answer} (tf2: {expect})");
            if expect["ok"] == true {
                assert_eq!(answer["ok"], true, "{context}");
                assert_eq!(answer["stamp_ns"], expect["stamp_ns"], "{context}");
                let t = numbers(&answer["translation_m"]);
                let t2 = numbers(&expect["translation"]);
                assert!(
                    t.iter().zip(&t2).all(|(a, b)| (a - b).abs() < TOLERANCE),
                    "{context}"
                );
                let r = numbers(&answer["quat_xyzw"]);
                let r2 = numbers(&expect["rotation_xyzw"]);
                let same = r.iter().zip(&r2).all(|(a, b)| (a - b).abs() < TOLERANCE);
                let opposite = r.iter().zip(&r2).all(|(a, b)| (a + b).abs() < TOLERANCE);
                assert!(same || opposite, "{context}");
            } else {
                assert_eq!(answer["ok"], false, "{context}");
                let kind = answer["error"]["kind"].as_str().unwrap();
                assert!(
                    kinds_for(expect["error"].as_str().unwrap()).contains(&kind),
                    "{context}"
                );
            }
            compared += 1;
        }
    }
    assert!(compared > 300, "only {compared} queries compared");
}
