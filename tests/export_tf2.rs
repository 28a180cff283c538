//! `frame_audit::export` on a recorded case: the tf2/SciPy script run under Debian's
//! tf2 and SciPy agrees with the record (and disagrees, naming the lookup, when the
//! recorded answer is tampered with), holds every number bit for bit, and the MCAP bag
//! reads back, by the crate's own bag reader and by an independent one, to the recorded
//! samples.
//!
//! The interpreters are found as `tests/export/python.rs` says (`FRAME_AUDIT_TF2_PYTHON`,
//! `FRAME_AUDIT_MCAP_PYTHON`).

#![cfg(all(feature = "rerun", feature = "bag"))]

#[path = "export/python.rs"]
mod python;

use std::path::{Path, PathBuf};

use frame_audit::bag::{self, BagOptions, TreeAtOptions};
use frame_audit::check::Tolerances;
use frame_audit::evidence::{EvidenceRecord, HopSource, LookupEvidence, QueryTime};
use frame_audit::export::{self, Case, ExportError};
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{LengthUnit, Stamp, Transform};

fn at(seconds: f64) -> Stamp {
    Stamp::from_secs_f64(seconds).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("frame-audit-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A robot with a static map -> odom, odometry at 10 Hz that drives and turns, a camera
/// mount given in millimetres and an optical frame.
fn robot(tree: &FrameTree) {
    let statics = [
        Transform::builder("map", "odom")
            .rpy(0.0, 0.0, 0.4)
            .translation_m([2.0, 1.0, 0.0])
            .static_edge()
            .authority("slam")
            .build()
            .unwrap(),
        Transform::builder("base_link", "camera_link")
            .rpy(0.0, 0.35, 0.05)
            .translation([120.75, 0.0, 310.0], LengthUnit::Millimeter)
            .static_edge()
            .authority("calibration.yaml")
            .build()
            .unwrap(),
        Transform::builder("camera_link", "camera_optical")
            .quat_xyzw([-0.5, 0.5, -0.5, 0.5])
            .static_edge()
            .authority("camera_driver")
            .build()
            .unwrap(),
    ];
    for t in &statics {
        tree.set_static_transform(t).unwrap();
    }
    for k in 0..20 {
        let t = k as f64 * 0.1;
        tree.set_transform(
            &Transform::builder("odom", "base_link")
                .rpy(0.0, 0.0, 0.3 * t)
                .translation_m([0.5 * t, 0.05 * t * t, 0.0])
                .stamp(at(t))
                .authority("wheel_odometry")
                .build()
                .unwrap(),
        )
        .unwrap();
    }
}

/// Records interpolated lookups, one at a sample's own stamp, a latest one, one the other
/// way round (every hop parent to child), one of static edges only, time travel, a failing
/// lookup and a check of the caller's own.
fn record(name: &str) -> EvidenceRecord {
    let rrd = scratch(&format!("{name}.rrd"));
    let json = rrd.with_extension("json");
    let options = RecorderOptions {
        evidence_json: Some(json.clone()),
        probe_m: [0.5, 0.05, 2.0],
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(&rrd, options).unwrap();
    let tree = FrameTree::new();
    tree.attach(&recorder);
    robot(&tree);
    for t in [0.05, 0.33, 1.27] {
        tree.lookup("map", "camera_optical", LookupTime::At(at(t)))
            .unwrap();
    }
    tree.lookup("map", "camera_optical", LookupTime::At(at(0.6)))
        .unwrap();
    tree.lookup("map", "camera_optical", LookupTime::Latest)
        .unwrap();
    tree.lookup("camera_optical", "map", LookupTime::At(at(0.71)))
        .unwrap();
    tree.lookup("base_link", "camera_optical", LookupTime::Latest)
        .unwrap();
    tree.lookup_at_times(
        "camera_optical",
        at(1.55),
        "camera_optical",
        at(0.75),
        "odom",
    )
    .unwrap();
    assert!(
        tree.lookup("map", "camera_optical", LookupTime::At(at(30.0)))
            .is_err()
    );
    recorder.check(
        &Transform::builder("base_link", "lidar")
            .translation_m([0.2, 0.0, 0.4])
            .build()
            .unwrap(),
    );
    recorder.flush().unwrap();
    EvidenceRecord::read_file(&json).unwrap()
}

fn write_script(record: &EvidenceRecord, name: &str) -> PathBuf {
    let case = Case::of(record).unwrap();
    let path = scratch(name);
    export::write_tf2_script(&case, name, &path).unwrap();
    path
}

#[test]
fn the_case_holds_every_kind_of_hop_and_lists_what_it_leaves_out() {
    let record = record("kinds");
    let case = Case::of(&record).unwrap();
    assert_eq!(case.lookups.len(), 8, "{:#?}", case.not_exported);
    let hops: Vec<&HopSource> = case
        .lookups
        .iter()
        .flat_map(|l| l.lookup.edges.iter().map(|e| &e.source))
        .collect();
    assert!(hops.iter().any(|h| matches!(h, HopSource::Between { .. })));
    assert!(hops.iter().any(|h| matches!(h, HopSource::Exact(_))));
    assert!(hops.iter().any(|h| matches!(h, HopSource::Static(_))));
    assert!(
        case.lookups
            .iter()
            .any(|l| l.lookup.query.time_travel.is_some())
    );
    assert!(case.lookups.iter().any(|l| {
        l.lookup
            .edges
            .iter()
            .any(|e| e.direction == frame_audit::tree::HopDirection::Down)
    }));
    let left_out: Vec<&str> = case.not_exported.iter().map(|n| n.kind.as_str()).collect();
    assert_eq!(left_out.len(), 2, "{:#?}", case.not_exported);
    assert!(left_out.contains(&"check"));
    assert!(
        case.not_exported
            .iter()
            .any(|n| n.reason.contains("failed"))
    );
}

#[test]
fn tf2_scipy_and_frame_audit_agree_on_the_recorded_case() {
    let Some(python) = python::tf2_python() else {
        return;
    };
    let record = record("agree");
    let script = write_script(&record, "agree.py");
    let ran = python::run(&python, &[script.to_str().unwrap()]);
    assert_eq!(ran.status, 0, "{}\n{}", ran.stdout, ran.stderr);
    assert!(
        ran.stdout
            .contains("all 8 lookups agree: tf2, SciPy and frame-audit to 1e-09"),
        "{}",
        ran.stdout
    );
    // Each lookup printed its three answers side by side, time travel named as such.
    assert_eq!(ran.stdout.matches("    tf2 ").count(), 16, "{}", ran.stdout);
    assert_eq!(ran.stdout.matches("    scipy ").count(), 16);
    assert_eq!(ran.stdout.matches("    frame-audit ").count(), 16);
    assert!(ran.stdout.contains("fixed frame odom"), "{}", ran.stdout);
}

#[test]
fn a_tampered_answer_makes_the_script_fail_naming_the_lookup_and_the_numbers() {
    let Some(python) = python::tf2_python() else {
        return;
    };
    let mut record = record("tampered");
    // Lookup #3 (the third record): frame-audit's recorded point moved by 2 nm, twice the
    // tolerance.
    let output = record.lookups[2].output.as_mut().unwrap();
    output.probe_in_target_m[1] += 2e-9;
    let script = write_script(&record, "tampered.py");
    let ran = python::run(&python, &[script.to_str().unwrap()]);
    assert_eq!(ran.status, 1, "{}\n{}", ran.stdout, ran.stderr);
    assert!(
        ran.stdout.contains(
            "DISAGREE: lookup #3 (lookup, seq 3) map_from_camera_optical: the point from tf2"
        ),
        "{}",
        ran.stdout
    );
    assert!(ran.stdout.contains("(more than 1e-09)"), "{}", ran.stdout);
    assert!(
        ran.stdout.contains("1 of 8 lookups disagree: #3"),
        "{}",
        ran.stdout
    );
}

/// The bits of a sample as the record holds them: quaternion then translation.
fn bits(pose: &frame_audit::evidence::PoseEvidence) -> Vec<u64> {
    pose.quat_xyzw
        .iter()
        .chain(&pose.translation_m)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn the_script_holds_every_recorded_number_bit_for_bit() {
    let Some(python) = python::tf2_python() else {
        return;
    };
    let mut record = record("bits");
    // Numbers whose decimal forms are long or extreme.
    let odd = [
        0.1 + 0.2,
        -0.0,
        5e-324,
        1e300,
        f64::MIN_POSITIVE,
        0.123456789012345,
    ];
    if let HopSource::Static(s) = &mut record.lookups[0].edges[0].source {
        s.pose.translation_m = [odd[0], odd[1], odd[2]];
    }
    if let Some(output) = record.lookups[0].output.as_mut() {
        output.probe_in_source_m = [odd[3], odd[4], odd[5]];
    }
    let case = Case::of(&record).unwrap();
    let script = write_script(&record, "bits.py");
    let ran = python::run(&python, &[script.to_str().unwrap(), "--sample-bits"]);
    assert_eq!(ran.status, 0, "{}", ran.stderr);
    let lines: Vec<serde_json::Value> = ran
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let mut checked = 0;
    for exported in &case.lookups {
        let number = exported.number as u64;
        let mine: Vec<&serde_json::Value> = lines
            .iter()
            .filter(|l| l["lookup"].as_u64() == Some(number))
            .collect();
        let mut samples = mine.iter().filter(|l| l.get("bits").is_some());
        for edge in &exported.lookup.edges {
            let (used, factor) = match edge.source {
                HopSource::Static(s) | HopSource::Exact(s) => (vec![s], None),
                HopSource::Between {
                    earlier,
                    later,
                    factor,
                } => (vec![earlier, later], Some(factor)),
            };
            for sample in used {
                let line = samples.next().unwrap();
                assert_eq!(line["parent"], edge.parent.as_str());
                assert_eq!(line["stamp_ns"].as_i64(), Some(sample.stamp_ns));
                let python_bits: Vec<u64> = line["bits"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|b| b.as_u64().unwrap())
                    .collect();
                assert_eq!(python_bits, bits(&sample.pose), "{line}");
                assert_eq!(line["factor_bits"].as_u64(), factor.map(f64::to_bits));
                checked += 1;
            }
        }
        let answer = mine.iter().find(|l| l.get("point_bits").is_some()).unwrap();
        let output = exported.lookup.output.as_ref().unwrap();
        let point: Vec<u64> = output
            .probe_in_source_m
            .iter()
            .map(|v| v.to_bits())
            .collect();
        assert_eq!(answer["point_bits"], serde_json::json!(point));
        let recorded: Vec<u64> = output
            .probe_in_target_m
            .iter()
            .chain(&exported.direction_in_target)
            .map(|v| v.to_bits())
            .collect();
        assert_eq!(answer["answer_bits"], serde_json::json!(recorded));
    }
    assert!(checked > 20, "{checked} samples");
}

#[test]
fn refusals_name_the_record_the_edge_and_the_numbers() {
    let mut only_checks = EvidenceRecord::new(Tolerances::default(), [0.0; 3]);
    let full = record("refusals");
    only_checks.lookups = full
        .lookups
        .iter()
        .filter(|l| l.query.kind == "check")
        .cloned()
        .collect();
    let error = Case::of(&only_checks).unwrap_err();
    assert!(matches!(error, ExportError::NoLookups { records: 1, .. }));
    assert!(error.to_string().contains("1 check"), "{error}");

    let mut nan = full.clone();
    if let HopSource::Static(s) = &mut nan.lookups[1].edges[0].source {
        s.pose.translation_m[2] = f64::NAN;
    }
    let error = Case::of(&nan).unwrap_err();
    let text = error.to_string();
    assert!(
        matches!(
            &error,
            ExportError::NonFinite {
                lookup: 2,
                field: "translation_m",
                ..
            }
        ),
        "{error:?}"
    );
    assert!(
        text.contains("lookup #2: the edge camera_link -> camera_optical"),
        "{text}"
    );
    assert!(text.contains("NaN"), "{text}");

    let case = Case::of(&full).unwrap();
    let nowhere = Path::new("/no/such/directory/case.py");
    let error = export::write_tf2_script(&case, "x", nowhere).unwrap_err();
    assert!(matches!(error, ExportError::Write { .. }));
    assert!(error.to_string().contains("/no/such/directory/case.py"));
    let error = export::write_mcap(&case, &nowhere.with_extension("mcap")).unwrap_err();
    assert!(error.to_string().contains("/no/such/directory/case.mcap"));
}

/// Every distinct sample of the case: (parent, child, stamp, is_static, pose bits).
fn distinct_samples(case: &Case) -> Vec<(String, String, i64, bool, Vec<u64>)> {
    let mut out: Vec<(String, String, i64, bool, Vec<u64>)> = Vec::new();
    for exported in &case.lookups {
        for edge in &exported.lookup.edges {
            let used = match edge.source {
                HopSource::Static(s) | HopSource::Exact(s) => vec![s],
                HopSource::Between { earlier, later, .. } => vec![earlier, later],
            };
            for s in used {
                let row = (
                    edge.parent.clone(),
                    edge.child.clone(),
                    s.stamp_ns,
                    edge.is_static,
                    bits(&s.pose),
                );
                if !out.contains(&row) {
                    out.push(row);
                }
            }
        }
    }
    out.sort();
    out
}

fn mcap_case(name: &str) -> (EvidenceRecord, Case, PathBuf, export::McapSummary) {
    let record = record(name);
    let case = Case::of(&record).unwrap();
    let path = scratch(&format!("{name}.mcap"));
    let summary = export::write_mcap(&case, &path).unwrap();
    (record, case, path, summary)
}

#[test]
fn the_mcap_holds_every_sample_on_tf_and_the_statics_on_a_transient_local_tf_static() {
    let (_, case, path, summary) = mcap_case("mcap_raw");
    let bytes = std::fs::read(&path).unwrap();
    let summary_read = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut read: Vec<(String, String, i64, bool, Vec<u64>)> = Vec::new();
    let mut last_log = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        assert_eq!(channel.message_encoding, "cdr");
        let schema = channel.schema.as_ref().unwrap();
        assert_eq!(schema.name, "tf2_msgs/msg/TFMessage");
        assert_eq!(schema.encoding, "ros2msg");
        let qos = &channel.metadata["offered_qos_profiles"];
        let is_static = channel.topic == "/tf_static";
        assert!(
            qos.contains(if is_static {
                "durability: 1"
            } else {
                "durability: 2"
            }),
            "{qos}"
        );
        assert!(message.log_time >= last_log, "log times in order");
        last_log = message.log_time;
        for t in bag::decode_tf_message(&message.data).unwrap() {
            if !is_static {
                assert_eq!(message.log_time as i64, t.stamp_ns, "logged at the stamp");
            }
            read.push((
                t.parent.to_owned(),
                t.child.to_owned(),
                t.stamp_ns,
                is_static,
                t.rotation_xyzw
                    .iter()
                    .chain(&t.translation_m)
                    .map(|v| v.to_bits())
                    .collect(),
            ));
        }
    }
    read.sort();
    assert_eq!(read, distinct_samples(&case));
    assert_eq!(summary.tf_static_messages, 1);
    assert_eq!(summary.static_transforms, 3);
    assert_eq!(summary_read.channels.len(), 2);
}

#[test]
fn the_bag_reader_reads_the_mcap_back_and_its_tree_answers_as_recorded() {
    let (record, case, path, _) = mcap_case("mcap_bag");
    let report = bag::audit_bag(&path, &BagOptions::default()).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    let edges = json["edges"].as_array().unwrap();
    let samples = distinct_samples(&case);
    for edge in edges {
        let (parent, child) = (
            edge["parent"].as_str().unwrap(),
            edge["child"].as_str().unwrap(),
        );
        let mine: Vec<_> = samples
            .iter()
            .filter(|s| s.0 == parent && s.1 == child)
            .collect();
        assert!(!mine.is_empty(), "{edge}");
        assert_eq!(edge["static"].as_bool(), Some(mine[0].3), "{edge}");
        assert_eq!(edge["count"].as_u64(), Some(mine.len() as u64), "{edge}");
    }
    assert_eq!(edges.len(), 4);
    // A tree built from the bag at each lookup's time answers what the record holds.
    let mut compared = 0;
    for lookup in record.lookups.iter().filter(|l: &&LookupEvidence| {
        l.query.kind == "lookup" && l.output.is_some() && l.query.time != QueryTime::Latest
    }) {
        let QueryTime::At(ns) = lookup.query.time else {
            continue;
        };
        let at = LookupTime::At(Stamp::from_nanos(ns));
        let tree = bag::tree_at(&path, at, &TreeAtOptions::default()).unwrap();
        let answer = tree
            .tree
            .lookup(
                lookup.query.target.as_str(),
                lookup.query.source.as_str(),
                at,
            )
            .unwrap();
        let output = lookup.output.as_ref().unwrap();
        let landed = answer.apply_point(output.probe_in_source_m);
        for (a, b) in landed.iter().zip(output.probe_in_target_m) {
            assert!(
                (a - b).abs() < 1e-12,
                "{landed:?} vs {:?}",
                output.probe_in_target_m
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 5);
}

#[test]
fn an_independent_reader_decodes_every_message_back_to_the_recorded_values() {
    let Some(python) = python::mcap_python() else {
        return;
    };
    let (_, case, path, _) = mcap_case("mcap_independent");
    let reader = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export/read_mcap.py");
    let ran = python::run(&python, &[reader.to_str().unwrap(), path.to_str().unwrap()]);
    assert_eq!(ran.status, 0, "{}\n{}", ran.stdout, ran.stderr);
    let mut read: Vec<(String, String, i64, bool, Vec<u64>)> = ran
        .stdout
        .lines()
        .map(|line| {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            (
                v["parent"].as_str().unwrap().to_owned(),
                v["child"].as_str().unwrap().to_owned(),
                v["stamp_ns"].as_i64().unwrap(),
                v["topic"] == "/tf_static",
                v["bits"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|b| b.as_u64().unwrap())
                    .collect(),
            )
        })
        .collect();
    read.sort();
    assert_eq!(read, distinct_samples(&case));
}
