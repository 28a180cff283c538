//! `frame-audit compare` pairs lookups by what they asked (kind, target, source, time), not
//! by position: two records holding the same lookups in another order are equal, a lookup
//! only one side asked is named by its number (1-based, in recorded order) on that side,
//! and an output that differs names the edge whose value differs.

mod common;

use std::path::Path;

use common::{json, run};
use frame_audit::check::Tolerances;
use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
use frame_audit::tree::FrameTree;
use frame_audit::{Stamp, Transform};

/// A camera on a mount at `mount_x_m` on a base driving along x.
fn tree(mount_x_m: f64) -> FrameTree {
    let tree = FrameTree::new();
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation_m([mount_x_m, 0.0, 0.3])
            .static_edge()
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
    tree
}

/// The evidence of the lookups `(target, source, time_s)`, in this order.
fn record(mount_x_m: f64, queries: &[(&str, &str, f64)]) -> EvidenceRecord {
    let tree = tree(mount_x_m);
    let probe = [0.5, 0.4, 1.0];
    let mut record = EvidenceRecord::new(Tolerances::default(), probe);
    for &(target, source, t_s) in queries {
        let at = Stamp::from_secs_f64(t_s).unwrap();
        let trace = tree.lookup_traced(target, source, at).unwrap();
        record.lookups.push(LookupEvidence::from_trace(
            &trace,
            QueryTime::At(at.nanos()),
            probe,
            &[],
        ));
    }
    record
}

fn write(dir: &Path, name: &str, record: &EvidenceRecord) -> String {
    let path = dir.join(name);
    record.write_file(&path).unwrap();
    path.display().to_string()
}

const CAMERA_IN_ODOM: (&str, &str, f64) = ("odom", "camera_link", 1.5);
const BASE_IN_ODOM: (&str, &str, f64) = ("odom", "base_link", 1.25);
const CAMERA_ON_BASE: (&str, &str, f64) = ("base_link", "camera_link", 1.5);
const CAMERA_IN_ODOM_LATER: (&str, &str, f64) = ("odom", "camera_link", 1.75);

#[test]
fn the_same_lookups_in_another_order_are_equal() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(
        dir.path(),
        "a.json",
        &record(0.12, &[CAMERA_IN_ODOM, BASE_IN_ODOM, CAMERA_ON_BASE]),
    );
    let b = write(
        dir.path(),
        "b.json",
        &record(0.12, &[CAMERA_ON_BASE, CAMERA_IN_ODOM, BASE_IN_ODOM]),
    );
    let out = run(&["compare", &a, &b]);
    assert_eq!(out.status, 0, "{}\n{}", out.stdout, out.stderr);
    assert!(
        out.stdout
            .contains("paired by query: 3 lookups; only left: 0; only right: 0"),
        "{}",
        out.stdout
    );
    let doc = json(&run(&["compare", "--json", &a, &b]));
    assert_eq!(doc["equal"], true);
    // Left #1 (camera in odom) is right #2; left #3 (camera on base) is right #1.
    let pairs: Vec<(u64, u64)> = doc["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["left"].as_u64().unwrap(), p["right"].as_u64().unwrap()))
        .collect();
    assert_eq!(pairs, vec![(1, 2), (2, 3), (3, 1)]);
}

#[test]
fn a_lookup_on_one_side_only_is_named_and_the_moved_edge_too() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(
        dir.path(),
        "a.json",
        &record(0.12, &[CAMERA_IN_ODOM, BASE_IN_ODOM]),
    );
    // The right run asks one more lookup first, the others in another order, on a mount
    // moved 1 cm.
    let b = write(
        dir.path(),
        "b.json",
        &record(0.13, &[CAMERA_IN_ODOM_LATER, BASE_IN_ODOM, CAMERA_IN_ODOM]),
    );
    let out = run(&["compare", &a, &b]);
    assert_eq!(out.status, 1, "{}\n{}", out.stdout, out.stderr);
    let text = &out.stdout;
    assert!(text.contains("only on the right: lookup #1"), "{text}");
    assert!(
        text.contains("#1: odom <- camera_link at 1.750000000 s"),
        "{text}"
    );
    assert!(!text.contains("only on the left"), "{text}");
    // Left #1 is right #3, and the mount is the edge that moved.
    assert!(
        text.contains(
            "edge base_link -> camera_link differs in 1 lookup: parent_from_child, source \
             (up to 0.010000 m, 0.000 deg apart)"
        ),
        "{text}"
    );
    assert!(
        text.contains("#1 (right #3) odom <- camera_link at 1.500000000 s (lookup)\n"),
        "{text}"
    );
    let doc = json(&run(&["compare", "--json", &a, &b]));
    assert_eq!(doc["left_lookups"], 2);
    assert_eq!(doc["right_lookups"], 3);
    assert_eq!(doc["left_only"], serde_json::json!([]));
    assert_eq!(doc["right_only"], serde_json::json!([1]));
    let differences = doc["differences"].as_array().unwrap();
    let outputs: Vec<&serde_json::Value> = differences
        .iter()
        .filter(|d| d["kind"] == "outputs")
        .collect();
    // Only the lookup through the mount has another answer; base in odom is the same.
    assert_eq!(outputs.len(), 1, "{differences:?}");
    assert_eq!(outputs[0]["lookup"], 1);
    assert_eq!(outputs[0]["right_lookup"], 3);
    let edges = outputs[0]["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 1, "{edges:?}");
    assert_eq!(edges[0]["parent"], "base_link");
    assert_eq!(edges[0]["child"], "camera_link");
    assert_eq!(edges[0]["side"], "both");
    let apart = edges[0]["translation_apart_m"].as_f64().unwrap();
    assert!((apart - 0.01).abs() < 1e-12, "{apart}");
    assert!(
        differences
            .iter()
            .all(|d| d["lookup"] != 2 || d["kind"] == "unpaired"),
        "base in odom (left #2, right #2) is the same on both sides: {differences:?}"
    );
}
