//! The tree audit's second part (issue 17) on bags made by `tests/bags/make_split_bags.py`
//! (rosbags, not frame-audit), against the numbers that script computed from the messages
//! it wrote (`tests/data/bags/split_expected.json`): split bags, two publishers on one
//! edge, and a chain's net delay.
#![cfg(feature = "bag-sqlite")]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use frame_audit::bag::{BagError, BagFinding, BagOptions, BagReport, audit_bag, expand_bag_paths};
use frame_audit::check::Severity;

fn bags() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bags")
}

fn audit(name: &str) -> BagReport {
    audit_bag(&bags().join(name), &BagOptions::default())
        .unwrap_or_else(|e| panic!("{name} should be readable: {e}"))
}

fn expected() -> serde_json::Value {
    let text = std::fs::read_to_string(bags().join("split_expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The tree's findings: not the sensor audit's (the `/target` points of these bags wait
/// 90 ms for their tf, an informational `sensor_late`; `tests/bag_audit.rs` covers those).
fn tree_findings(report: &BagReport) -> Vec<&BagFinding> {
    report
        .findings
        .iter()
        .filter(|f| !f.check.name().starts_with("sensor_"))
        .collect()
}

fn checks(report: &BagReport) -> Vec<&'static str> {
    tree_findings(report)
        .iter()
        .map(|f| f.check.name())
        .collect()
}

#[test]
fn a_split_bag_carries_its_statics_to_the_later_files() {
    // The same robot as one file and cut into three: the same tree, the same counts, and
    // no finding that a missing static would cause (static_late, frame_not_in_tree, ...).
    let whole = audit("clean_dir");
    for name in ["split_statics_first", "split_statics_resent", "split_db3"] {
        let split = audit(name);
        assert_eq!(split.edges.len(), whole.edges.len(), "{name}");
        for (a, b) in split.edges.iter().zip(&whole.edges) {
            assert_eq!(
                (&a.parent, &a.child, a.is_static),
                (&b.parent, &b.child, b.is_static)
            );
            if !a.is_static {
                assert_eq!(a.count, b.count, "{name}: {} -> {}", a.parent, a.child);
            }
        }
        // The sensor audit sees the statics of the first file in the later ones too: the
        // split bag's sensor messages fare as the whole bag's.
        assert_eq!(split.sensors, whole.sensors, "{name}");
        assert!(
            split.findings.iter().all(|f| {
                f.check.name() == "static_not_in_later_file"
                    || f.check.name().starts_with("sensor_")
            }),
            "{name}: {:#?}",
            split.findings
        );
        assert!(!split.has_problems(), "{name}: informational only");
    }
}

#[test]
fn a_later_file_without_the_statics_is_named_with_the_edges_it_loses() {
    let expected = expected();
    for name in ["split_statics_first", "split_statics_resent", "split_db3"] {
        let report = audit(name);
        // Per static edge, the files the script says playing alone loses it in.
        let mut want: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for (file, edges) in expected["split"][name].as_object().unwrap() {
            for edge in edges.as_array().unwrap() {
                want.entry(edge.as_str().unwrap().to_owned())
                    .or_default()
                    .push(file.clone());
            }
        }
        let mut got: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for finding in tree_findings(&report) {
            assert_eq!(finding.severity, Severity::Info, "{finding}");
            let edge = format!("{} -> {}", finding.parent, finding.child);
            let lost = finding
                .message
                .split("play of")
                .nth(1)
                .and_then(|rest| rest.split("alone").next())
                .unwrap_or_default();
            let mut files: Vec<String> = std::fs::read_dir(bags().join(name))
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .filter(|f| !f.ends_with(".yaml") && lost.contains(f.as_str()))
                .collect();
            files.sort();
            assert_eq!(finding.count, files.len() as u64, "{finding}");
            got.insert(edge, files);
        }
        assert_eq!(got, want, "{name}");
    }
    // Sent again in every file: nothing to say.
    assert!(tree_findings(&audit("split_statics_resent")).is_empty());
}

#[test]
fn two_publishers_on_one_edge_are_found_with_both_groups() {
    let expected = expected();
    for (name, want) in expected["two_publishers"].as_object().unwrap() {
        let report = audit(&format!("{name}.mcap"));
        assert_eq!(checks(&report), ["two_publishers"], "{name}: {report}");
        let finding = tree_findings(&report)[0];
        assert_eq!(finding.parent, want["parent"].as_str().unwrap());
        assert_eq!(finding.child, want["child"].as_str().unwrap());
        assert_eq!(finding.severity, Severity::Warn);
        let samples: Vec<u64> = want["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_u64().unwrap())
            .collect();
        let text = format!("{} sample(s) (the latest at", samples[0]);
        assert!(finding.message.contains(&text), "{finding}");
        assert!(
            finding
                .message
                .contains(&format!("and {} (the latest at", samples[1])),
            "{finding}"
        );
        // Every sample of the minority publisher switches back once and out once.
        assert!(finding.count + 2 >= 2 * samples[1], "{finding}");
    }
}

#[test]
fn no_correct_bag_gets_a_new_finding() {
    // Every bag in the folder: two_publishers only on the two-publisher bags, and
    // static_not_in_later_file only on the split bags whose later files lack statics.
    for path in expand_bag_paths(&bags()).unwrap() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let Ok(report) = audit_bag(&path, &BagOptions::default()) else {
            continue; // garbage and empty files
        };
        for finding in &report.findings {
            match finding.check.name() {
                "two_publishers" => {
                    assert!(name.starts_with("two_publishers"), "{name}: {finding}")
                }
                "static_not_in_later_file" => {
                    assert!(
                        ["split_statics_first", "split_db3"].contains(&name.as_str()),
                        "{name}"
                    )
                }
                _ => {}
            }
        }
    }
    // A fast robot with a noisy odometry and a flapping steering joint: nothing at all.
    assert!(audit("fast_noisy.mcap").findings.is_empty());
}

#[test]
fn the_chain_delay_is_what_tf2_monitor_measures() {
    let expected = &expected()["chain"]["chain_delay"];
    let mut options = BagOptions::default();
    let (source, target) = (
        expected["source"].as_str().unwrap(),
        expected["target"].as_str().unwrap(),
    );
    options.chain = Some((source.to_owned(), target.to_owned()));
    let report = audit_bag(&bags().join("chain_delay.mcap"), &options).unwrap();
    let chain = report.chain.clone().expect("a chain");
    let close = |a: f64, b: &serde_json::Value| (a - b.as_f64().unwrap()).abs() < 1e-6;
    assert_eq!(chain.evaluations, expected["evaluations"].as_u64().unwrap());
    assert!(
        close(chain.net_delay_avg_ms.unwrap(), &expected["net_avg_ms"]),
        "{chain:?}"
    );
    assert!(
        close(chain.net_delay_max_ms.unwrap(), &expected["net_max_ms"]),
        "{chain:?}"
    );
    let order: Vec<(&str, &str)> = chain
        .edges
        .iter()
        .map(|e| (e.parent.as_str(), e.child.as_str()))
        .collect();
    assert_eq!(
        order,
        [
            ("base_link", "camera_link"),
            ("odom", "base_link"),
            ("map", "odom")
        ]
    );
    for edge in &chain.edges {
        let name = format!("{} -> {}", edge.parent, edge.child);
        match expected["edges"].get(&name) {
            Some(want) => {
                assert!(close(edge.delay_avg_ms.unwrap(), &want["avg_ms"]), "{name}");
                assert!(close(edge.delay_max_ms.unwrap(), &want["max_ms"]), "{name}");
            }
            None => assert!(edge.is_static && edge.delay_avg_ms.is_none(), "{name}"),
        }
    }
    // The JSON object and the human report.
    let json = serde_json::to_value(&report).unwrap();
    let mut keys: Vec<&str> = json["chain"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "edges",
            "evaluations",
            "net_delay_avg_ms",
            "net_delay_max_ms",
            "source",
            "target"
        ]
    );
    let mut edge_keys: Vec<&str> = json["chain"]["edges"][1]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    edge_keys.sort_unstable();
    assert_eq!(
        edge_keys,
        ["child", "delay_avg_ms", "delay_max_ms", "parent", "static"]
    );
    let text = report.to_string();
    assert!(
        text.contains("chain camera_link -> map: camera_link -> base_link -> odom -> map"),
        "{text}"
    );
    // Without --chain the JSON has no chain object.
    let plain = serde_json::to_value(audit("chain_delay.mcap")).unwrap();
    assert!(plain.get("chain").is_none());
}

#[test]
fn a_chain_without_a_path_is_an_error_naming_both_frames() {
    let mut options = BagOptions::default();
    options.chain = Some(("camera_optical_frame".into(), "robot2/base_link".into()));
    let error = audit_bag(&bags().join("fault_disconnected.mcap"), &options).unwrap_err();
    assert!(matches!(error, BagError::NoChain { .. }), "{error}");
    let text = error.to_string();
    assert!(
        text.contains("\"camera_optical_frame\" is connected to camera_link"),
        "{text}"
    );
    assert!(text.contains("rooted at \"map\""), "{text}");
    assert!(
        text.contains("\"robot2/base_link\" is connected to robot2/odom"),
        "{text}"
    );
    options.chain = Some(("camera_link".into(), "nowhere".into()));
    let error = audit_bag(&bags().join("clean.mcap"), &options).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("no transform in the bag names \"nowhere\""),
        "{error}"
    );
}
