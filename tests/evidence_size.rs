//! How much the evidence rows add to a recording: a 1 kHz loop with one audited 5-edge
//! lookup per cycle (one new odometry sample each, four static edges). The test checks that
//! samples are written once and lookups name them; the figure for a minute is printed by
//! the ignored test (run it with `--ignored --nocapture`, then filter the evidence out with
//! the official Rerun CLI to see its share, as `docs/performance.md` describes).

#![cfg(feature = "rerun")]

use std::path::{Path, PathBuf};

use frame_audit::evidence::EvidenceRecord;
use frame_audit::evidence::rows::{self, RowWriter};
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{Stamp, Transform};

/// The robot's static edges; with `mm_mistake` the arm mount is typed in millimetres but
/// declared as metres, so every lookup has findings.
fn robot(tree: &FrameTree, mm_mistake: bool) {
    let scale = if mm_mistake { 1000.0 } else { 1.0 };
    for (parent, child, xyz) in [
        ("base_link", "arm_link", [0.2 * scale, 0.0, 0.4 * scale]),
        ("arm_link", "wrist_link", [0.3, 0.0, 0.0]),
        ("wrist_link", "camera_link", [0.05, 0.0, 0.02]),
    ] {
        tree.set_static_transform(
            &Transform::builder(parent, child)
                .translation_m(xyz)
                .rpy(0.0, 0.1, 0.0)
                .static_edge()
                .build()
                .unwrap(),
        )
        .unwrap();
    }
    tree.set_static_transform(
        &Transform::builder("camera_link", "camera_optical")
            .rpy(
                -std::f64::consts::FRAC_PI_2,
                0.0,
                -std::f64::consts::FRAC_PI_2,
            )
            .static_edge()
            .build()
            .unwrap(),
    )
    .unwrap();
}

/// Runs `cycles` of the loop into `rrd` (and its evidence JSON beside it).
fn run_loop(rrd: &Path, cycles: usize, mm_mistake: bool) -> EvidenceRecord {
    let json = rrd.with_extension("json");
    let options = RecorderOptions {
        evidence_json: Some(json.clone()),
        // Big enough that a debug build never drops a record.
        queue_capacity: 1 << 20,
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(rrd, options).unwrap();
    let tree = FrameTree::new();
    robot(&tree, mm_mistake);
    tree.attach(&recorder);
    for k in 0..cycles {
        let t = Stamp::from_nanos(k as i64 * 1_000_000);
        let s = k as f64 * 1e-3;
        tree.set_transform(
            &Transform::builder("odom", "base_link")
                .rpy(0.0, 0.0, 0.2 * s)
                .translation_m([0.4 * s, 0.01 * s, 0.0])
                .stamp(t)
                .build()
                .unwrap(),
        )
        .unwrap();
        tree.lookup("odom", "camera_optical", LookupTime::At(t))
            .unwrap();
    }
    recorder.flush().unwrap();
    assert_eq!(recorder.stats().dropped_records, 0);
    EvidenceRecord::read_file(json).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("frame-audit-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn a_repeated_finding_is_written_once() {
    let record = run_loop(&scratch("mistake.rrd"), 50, true);
    assert!(record.lookups.iter().all(|l| !l.failures.is_empty()));
    assert!(
        record.lookups[0]
            .failures
            .iter()
            .any(|f| f.check == "unit_plausibility")
    );
    let mut writer = RowWriter::new();
    let mut labels = 0;
    for lookup in &record.lookups {
        let rows = writer.lookup(lookup).unwrap();
        labels += rows
            .iter()
            .filter(|r| r.entity == rows::ENTITY_LABELS)
            .count();
    }
    // The findings on the static arm mount are the same every cycle: one row each.
    let per_lookup = record.lookups[0].failures.len();
    assert_eq!(labels, per_lookup, "{:#?}", record.lookups[0].failures);
}

#[test]
fn each_lookup_names_its_samples_and_the_static_ones_come_once() {
    let record = run_loop(&scratch("small.rrd"), 200, false);
    assert_eq!(record.lookups.len(), 200);
    assert!(record.lookups.iter().all(|l| l.edges.len() == 5));
    // Every lookup used the same four static samples, bit for bit.
    let statics: Vec<_> = record
        .lookups
        .iter()
        .flat_map(|l| l.edges.iter().filter(|e| e.is_static).map(|e| e.source))
        .collect();
    assert_eq!(statics.len(), 800);
    assert!(statics.iter().all(|s| statics[..4].contains(s)));
}

#[test]
#[ignore = "a minute at 1 kHz: run with --ignored --nocapture to print the figure"]
fn one_minute_at_one_kilohertz() {
    let cycles: usize = std::env::var("FRAME_AUDIT_SIZE_CYCLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60_000);
    let rrd = std::env::var_os("FRAME_AUDIT_SIZE_OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| scratch("minute.rrd"));
    let mm_mistake = std::env::var_os("FRAME_AUDIT_SIZE_MM_MISTAKE").is_some();
    let record = run_loop(&rrd, cycles, mm_mistake);
    assert_eq!(record.lookups.len(), cycles);
    assert_eq!(
        record.lookups.iter().all(|l| !l.failures.is_empty()),
        mm_mistake
    );
    let bytes = std::fs::metadata(&rrd).unwrap().len();
    println!(
        "{cycles} lookups: {} ({bytes} bytes, {:.1} bytes per lookup, evidence and viewer rows)",
        rrd.display(),
        bytes as f64 / cycles as f64
    );
}
