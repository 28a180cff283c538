//! The bag audit on committed bags made by `tests/bags/make_bags.py` (rosbags and mcap,
//! not frame-audit): the clean robot has no finding at all, and each fault bag reports its
//! fault on the edge and in the time range the script put it, and nothing else.

use std::path::{Path, PathBuf};

use frame_audit::bag::{BagError, BagFinding, BagOptions, BagReport, audit_bag, audit_bags};
use frame_audit::check::Severity;

/// Log time of the first message of every test bag (make_bags.py's START).
const START_NS: i64 = 1_700_000_000_000_000_000;

fn bag(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bags")
        .join(name)
}

fn audit(name: &str) -> BagReport {
    audit_bag(&bag(name), &BagOptions::default())
        .unwrap_or_else(|e| panic!("{name} should be readable: {e}"))
}

/// The findings about the tree, without the sensor audit's (`sensor_*`), which
/// `cli/tests/sensors_against_tf2.rs` checks against tf2: every bag here has a `/target`
/// topic whose points tf2 can only place some time after they arrive.
fn tree_findings(report: &BagReport) -> Vec<BagFinding> {
    report
        .findings
        .iter()
        .filter(|f| !f.check.name().starts_with("sensor_"))
        .cloned()
        .collect()
}

fn secs_after_start(ns: i64) -> f64 {
    (ns - START_NS) as f64 * 1e-9
}

/// The one finding of a fault bag, checked against its check, edge and log-time window
/// (seconds after the bag's start).
fn only_finding(
    name: &str,
    check: &str,
    parent: &str,
    child: &str,
    window_s: (f64, f64),
) -> BagFinding {
    let report = audit(name);
    let findings = tree_findings(&report);
    let names: Vec<String> = findings.iter().map(|f| f.to_string()).collect();
    assert_eq!(findings.len(), 1, "{name}: {names:#?}");
    let finding = findings[0].clone();
    assert_eq!(finding.check.name(), check, "{name}: {finding}");
    assert_eq!(
        (finding.parent.as_str(), finding.child.as_str()),
        (parent, child),
        "{name}"
    );
    let (first, last) = (
        secs_after_start(finding.first_log_time_ns),
        secs_after_start(finding.last_log_time_ns),
    );
    assert!(
        first >= window_s.0 - 1e-6 && last <= window_s.1 + 1e-6 && first <= last,
        "{name}: {finding} at {first}..{last} s, expected inside {window_s:?}"
    );
    assert!(finding.severity >= Severity::Warn, "{name}: {finding}");
    finding
}

#[test]
fn the_clean_robot_has_no_finding_in_any_storage_or_byte_order() {
    for name in [
        "clean.mcap",
        "clean_big_endian.mcap",
        "clean_zstd.mcap",
        "clean_lz4.mcap",
        "clean_db3.db3",
        "clean_dir",
    ] {
        let report = audit(name);
        assert!(
            tree_findings(&report).is_empty(),
            "{name}: {:#?}",
            report.findings
        );
        // Its points are stamped after the newest map -> odom at their arrival (10 Hz):
        // tf2 places them 90 ms later. At the default wait that is advice, not a warning;
        // with a 100 ms wait there is no finding at all.
        assert!(!report.has_problems(), "{name}: {:#?}", report.findings);
        let target = &report.sensors[0];
        assert_eq!(
            (target.topic.as_str(), target.target.as_deref()),
            ("/target", Some("map"))
        );
        assert_eq!((target.messages, target.late), (20, 20), "{name}");
        assert_eq!(target.suggested_wait_ms, 90.0, "{name}");
        let mut patient = BagOptions::default();
        patient.wait_ns = 100_000_000;
        let report = audit_bag(&bag(name), &patient).unwrap();
        assert!(report.findings.is_empty(), "{name}: {:#?}", report.findings);
        assert_eq!(report.sensors[0].ready, 20, "{name}");
        assert_eq!(report.edges.len(), 5, "{name}");
        assert_eq!(report.bag.transforms, 123, "{name}");
        let odom = report
            .edges
            .iter()
            .find(|e| e.parent == "odom" && e.child == "base_link")
            .expect("odom -> base_link");
        assert!(!odom.is_static);
        assert_eq!(odom.count, 80);
        let rate = odom.rate_hz.expect("a rate");
        assert!((rate - 20.0).abs() < 0.01, "{name}: {rate}");
        let delay = odom.delay_mean_s.expect("a delay");
        assert!((delay - 0.002).abs() < 1e-9, "{name}: {delay}");
        assert!((odom.max_gap_s.expect("a gap") - 0.05).abs() < 1e-9);
    }
    assert_eq!(audit("clean_db3.db3").bag.storage, "sqlite3");
    assert_eq!(audit("clean_dir").bag.storage, "mcap");
}

#[test]
fn samples_tf2_refuses_are_found_on_their_edge() {
    let f = only_finding(
        "fault_non_finite.mcap",
        "non_finite",
        "odom",
        "base_link",
        (2.0, 2.0),
    );
    assert_eq!((f.count, f.severity), (1, Severity::Error));
    let f = only_finding(
        "fault_quaternion_invalid.mcap",
        "quaternion_invalid",
        "odom",
        "base_link",
        (2.0, 2.0),
    );
    assert!(f.message.contains("1.210000"), "{}", f.message);
    only_finding(
        "fault_empty_frame.mcap",
        "empty_frame",
        "base_link",
        "",
        (2.0, 2.0),
    );
    only_finding(
        "fault_self_parent.mcap",
        "self_parent",
        "base_link",
        "base_link",
        (2.0, 2.0),
    );
    let f = only_finding(
        "fault_quaternion_untrusted.mcap",
        "quaternion_untrusted",
        "odom",
        "base_link",
        (2.0, 2.0),
    );
    assert_eq!(f.severity, Severity::Warn);
    assert!(f.message.contains("1.00e-4"), "{}", f.message);
}

#[test]
fn structure_faults_are_found_on_their_edge() {
    let f = only_finding(
        "fault_two_parents.mcap",
        "two_parents",
        "odom",
        "laser",
        (2.0, 2.9),
    );
    assert_eq!(f.count, 10);
    assert!(
        f.message.contains("\"base_link\" on /tf_static"),
        "{}",
        f.message
    );
    only_finding(
        "fault_disconnected.mcap",
        "disconnected",
        "map",
        "robot2/odom",
        (1.0, 2.9),
    );
    only_finding(
        "fault_leading_slash.mcap",
        "leading_slash",
        "/base_link",
        "base_link",
        (0.0, 0.0),
    );
    let f = only_finding(
        "fault_frame_not_in_tree.mcap",
        "frame_not_in_tree",
        "",
        "imu_link",
        (0.0, 4.0),
    );
    assert_eq!(f.count, 20);
}

#[test]
fn a_cycle_is_found_with_the_reparenting_that_closes_it() {
    // A cycle among frames that each have one parent has no root and is disconnected; this
    // one closes by re-parenting base_link, so the bag holds exactly these two findings.
    let report = audit("fault_cycle.mcap");
    let findings = tree_findings(&report);
    let mut checks: Vec<&str> = findings.iter().map(|f| f.check.name()).collect();
    checks.sort_unstable();
    assert_eq!(checks, ["cycle", "two_parents"], "{report}");
    for f in &findings {
        assert_eq!(
            (f.parent.as_str(), f.child.as_str()),
            ("camera_link", "base_link")
        );
        assert!((secs_after_start(f.first_log_time_ns) - 2.0).abs() < 1e-6);
    }
    let cycle = findings.iter().find(|f| f.check.name() == "cycle").unwrap();
    assert!(
        cycle
            .message
            .contains("base_link -> camera_link -> base_link"),
        "{}",
        cycle.message
    );
}

#[test]
fn time_faults_are_found_on_their_edge() {
    let f = only_finding("fault_stall.mcap", "stall", "odom", "base_link", (2.0, 3.0));
    assert_eq!(f.count, 1);
    assert!(f.message.contains("1.000 s"), "{}", f.message);
    only_finding(
        "fault_stamp_backwards.mcap",
        "stamp_backwards",
        "odom",
        "base_link",
        (2.0, 2.0),
    );
    only_finding(
        "fault_repeated_stamp.mcap",
        "repeated_stamp",
        "odom",
        "base_link",
        (2.0, 2.0),
    );
    let f = only_finding(
        "fault_stamp_ahead_of_log.mcap",
        "stamp_ahead_of_log",
        "map",
        "odom",
        (0.0, 3.9),
    );
    assert_eq!(f.count, 40);
    let f = only_finding("fault_delay.mcap", "delay", "map", "odom", (0.0, 3.9));
    assert!(f.message.contains("0.800 s"), "{}", f.message);
    let report = audit("fault_delay.mcap");
    let edge = report.edges.iter().find(|e| e.child == "odom").unwrap();
    assert!((edge.delay_mean_s.unwrap() - 0.8).abs() < 1e-9);
    assert!((edge.delay_max_s.unwrap() - 0.8).abs() < 1e-9);
    let f = only_finding(
        "fault_clock_domain.mcap",
        "clock_domain",
        "map",
        "odom",
        (0.0, 3.9),
    );
    assert_eq!((f.count, f.severity), (40, Severity::Error));
}

#[test]
fn static_faults_are_found_on_their_edge() {
    for name in ["fault_static_changed.mcap", "static_changed_db3.db3"] {
        let f = only_finding(name, "static_changed", "base_link", "laser", (2.0, 2.0));
        assert!(f.message.contains("0.100000 m"), "{}", f.message);
    }
    only_finding(
        "fault_static_late.mcap",
        "static_late",
        "base_link",
        "laser",
        (2.0, 2.0),
    );
    let f = only_finding(
        "fault_static_and_dynamic.mcap",
        "static_and_dynamic",
        "base_link",
        "laser",
        (2.0, 2.9),
    );
    assert_eq!(f.count, 10);
}

#[test]
fn geometry_faults_come_from_the_library_checks() {
    let f = only_finding(
        "fault_optical_convention.mcap",
        "optical_convention",
        "camera_link",
        "camera_optical_frame",
        (0.0, 0.0),
    );
    assert!(f.message.contains("read as a body frame"), "{}", f.message);
    let f = only_finding(
        "fault_unit_plausibility.mcap",
        "unit_plausibility",
        "base_link",
        "laser",
        (0.0, 0.0),
    );
    assert!(f.message.contains("mm"), "{}", f.message);
}

#[test]
fn broken_content_is_counted_not_fatal() {
    only_finding(
        "fault_unknown_schema.mcap",
        "unknown_schema",
        "",
        "/tf_static",
        (0.0, 0.0),
    );
    let f = only_finding(
        "fault_undecodable.mcap",
        "undecodable",
        "",
        "/tf",
        (2.0, 2.01),
    );
    assert!(f.message.contains("50 bytes"), "{}", f.message);
    only_finding(
        "fault_no_transforms.mcap",
        "no_transforms",
        "",
        "",
        (0.0, 0.1),
    );
}

#[test]
fn a_truncated_bag_is_audited_as_far_as_it_goes() {
    let full = audit("clean_zstd.mcap");
    let cut = audit("truncated.mcap");
    let f = only_finding("truncated.mcap", "truncated", "", "", (0.0, 4.0));
    assert!(f.message.contains("byte"), "{}", f.message);
    assert!(cut.bag.transforms > 0 && cut.bag.transforms < full.bag.transforms);
    assert!(cut.bag.duration_s < full.bag.duration_s);
    assert!(
        f.message
            .contains(&format!("{} message(s)", cut.bag.messages)),
        "{}",
        f.message
    );
}

#[test]
fn unreadable_files_are_typed_errors() {
    let options = BagOptions::default();
    assert!(matches!(
        audit_bag(&bag("empty.mcap"), &options),
        Err(BagError::Empty { .. })
    ));
    let garbage = audit_bag(&bag("garbage.mcap"), &options).unwrap_err();
    assert!(matches!(garbage, BagError::Mcap { .. }), "{garbage}");
    assert!(garbage.to_string().contains("garbage.mcap"), "{garbage}");
    let missing = audit_bag(&bag("no_such.mcap"), &options).unwrap_err();
    assert!(matches!(missing, BagError::Io { .. }), "{missing}");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bags/make_bags.py");
    let not_a_bag = audit_bag(&script, &options).unwrap_err();
    assert!(
        matches!(not_a_bag, BagError::UnknownFormat { .. }),
        "{not_a_bag}"
    );
}

#[test]
fn many_bags_give_one_combined_report() {
    let paths = vec![
        bag("clean.mcap"),
        bag("fault_stall.mcap"),
        bag("garbage.mcap"),
    ];
    let mut fleet = audit_bags(&paths, &BagOptions::default());
    assert_eq!(fleet.bags.len(), 2);
    assert_eq!(fleet.errors.len(), 1);
    assert!(fleet.errors[0].bag.ends_with("garbage.mcap"));
    fleet
        .findings
        .retain(|f| !f.finding.check.name().starts_with("sensor_"));
    assert_eq!(fleet.findings.len(), 1);
    assert!(fleet.findings[0].bag.ends_with("fault_stall.mcap"));
    // Each bag's report carries its own sensor entries.
    assert!(fleet.bags.iter().all(|b| b.sensors.len() == 1));
    let json = serde_json::to_value(&fleet).unwrap();
    assert_eq!(json["findings"][0]["check"], "stall");
    assert!(
        json["findings"][0]["bag"]
            .as_str()
            .unwrap()
            .ends_with("fault_stall.mcap")
    );
}

#[test]
fn json_has_exactly_the_documented_fields() {
    let report = audit("fault_stall.mcap");
    let json = serde_json::to_value(&report).unwrap();
    let keys = |v: &serde_json::Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&json), ["bag", "edges", "findings", "sensors"]);
    assert_eq!(
        keys(&json["sensors"][0]),
        [
            "first_failure_log_time_ns",
            "frame_ids",
            "last_failure_log_time_ns",
            "late",
            "messages",
            "never",
            "ready",
            "suggested_wait_ms",
            "target",
            "topic",
            "type",
            "wait_ms"
        ]
    );
    assert_eq!(keys(&json["sensors"][0]["wait_ms"]), ["max", "p50", "p99"]);
    assert_eq!(
        keys(&json["bag"]),
        ["duration_s", "messages", "path", "storage", "transforms"]
    );
    assert_eq!(
        keys(&json["edges"][0]),
        [
            "child",
            "count",
            "delay_max_s",
            "delay_mean_s",
            "first_stamp_ns",
            "last_stamp_ns",
            "max_gap_s",
            "parent",
            "rate_hz",
            "static"
        ]
    );
    assert_eq!(
        keys(&json["findings"][0]),
        [
            "check",
            "child",
            "count",
            "first_log_time_ns",
            "last_log_time_ns",
            "message",
            "parent",
            "severity"
        ]
    );
    assert_eq!(json["findings"][0]["severity"], "warn");
    assert_eq!(json["bag"]["storage"], "mcap");
}

#[test]
fn the_human_report_shows_the_tree_then_the_findings() {
    let text = audit("fault_stall.mcap").to_string();
    let tree_at = text.find("map\n  odom [10.0 Hz").expect(&text);
    let findings_at = text.find("[warn] stall odom -> base_link").expect(&text);
    assert!(tree_at < findings_at, "{text}");
    assert!(text.contains("    base_link [15.2 Hz"), "{text}");
    assert!(text.contains("(log +2.000 .. +3.000 s)"), "{text}");
    assert!(text.contains("on /tf"), "{text}");
    assert!(text.contains("camera_optical_frame [static"), "{text}");
}
