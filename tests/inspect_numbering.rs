//! One numbering: a lookup's number is its 1-based position among the lookups of the
//! recording's evidence record, in recorded order. A refused insert between two lookups
//! takes a place in the record but none on the recording's `lookup` timeline, so the two
//! counts part there; `inspect` and `replay` must both follow the record.
#![cfg(feature = "rerun")]

use frame_audit::check::Tolerances;
use frame_audit::inspect;
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::replay;
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{LengthUnit, Transform};

fn temp_path(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!(
        "frame-audit-numbering-{}-{name}",
        std::process::id()
    ))
}

/// A recording of: a lookup with a unit mistake, a refused insert (a second parent for
/// `camera_link`), the same lookup again, and a lookup of another edge.
fn recording_with_a_refusal(path: &std::path::Path) {
    let recorder = Recorder::to_file(path, RecorderOptions::default()).unwrap();
    let tree = FrameTree::new();
    tree.attach(&recorder);
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation([120.0, 0.0, 310.0], LengthUnit::Meter)
            .static_edge()
            .build()
            .unwrap(),
    )
    .unwrap();
    tree.set_static_transform(
        &Transform::builder("base_link", "laser")
            .translation_m([0.2, 0.0, 0.4])
            .static_edge()
            .build()
            .unwrap(),
    )
    .unwrap();
    tree.lookup("base_link", "camera_link", LookupTime::Latest)
        .unwrap();
    let second_parent = Transform::builder("odom", "camera_link")
        .translation_m([0.1, 0.0, 0.0])
        .static_edge()
        .build()
        .unwrap();
    assert!(tree.set_static_transform(&second_parent).is_err());
    tree.lookup("base_link", "camera_link", LookupTime::Latest)
        .unwrap();
    tree.lookup("base_link", "laser", LookupTime::Latest)
        .unwrap();
    recorder.close().unwrap();
}

#[test]
fn inspect_and_replay_number_lookups_by_their_place_in_the_record() {
    let path = temp_path("refusal.rrd");
    recording_with_a_refusal(&path);
    let record = inspect::read_evidence(&path).unwrap();
    // The record's own order: lookup, refused insert, lookup, lookup.
    let kinds: Vec<&str> = record
        .lookups
        .iter()
        .map(|l| l.query.kind.as_str())
        .collect();
    assert_eq!(kinds.len(), 4, "{kinds:?}");
    assert_eq!(kinds[1], "set_static_transform", "{kinds:?}");
    // The numbers the record gives, computed here from the positions.
    let expected: Vec<(i64, &str)> = record
        .lookups
        .iter()
        .enumerate()
        .filter(|(_, l)| l.query.kind == "lookup")
        .map(|(i, l)| (i as i64 + 1, l.query.source.as_str()))
        .collect();
    assert_eq!(
        expected,
        [(1, "camera_link"), (3, "camera_link"), (4, "laser")]
    );
    // The timeline counts the lookups only: its third is the record's fourth.
    assert_eq!(
        record.lookups.iter().map(|l| l.seq).collect::<Vec<_>>(),
        [1, 1, 2, 3]
    );

    let recording = inspect::read_recording(&path).unwrap();
    let inspected: Vec<(i64, &str)> = recording
        .lookups
        .iter()
        .map(|l| (l.lookup, l.source.as_str()))
        .collect();
    assert_eq!(inspected, expected);
    // Hops and findings follow their lookup's number.
    let hop_lookups: Vec<i64> = recording.hops.iter().map(|h| h.lookup).collect();
    assert_eq!(hop_lookups, [1, 3, 4]);
    let report = recording.report();
    let unit = report
        .findings
        .iter()
        .find(|g| g.check == "unit_plausibility")
        .expect("the unit mistake");
    assert_eq!((unit.first.lookup, unit.last.lookup), (1, 3));
    let failing: Vec<i64> = report.failing_lookups.iter().map(|l| l.lookup).collect();
    assert_eq!(failing, [1, 3]);

    // Replayed with a robot large enough for 330 m: the lookups that change are named by
    // the same numbers; the refused insert is skipped under its own.
    let tolerances = Tolerances {
        robot_extent_m: 1000.0,
        ..record.configuration.tolerances.clone()
    };
    let recorder = Recorder::disabled_with(replay::recorder_options(&record, Some(&tolerances)));
    let replayed = replay::replay(&record, &recorder).unwrap();
    assert_eq!(replayed.numbers, [1, 3, 4]);
    let skipped: Vec<usize> = replayed.skipped.iter().map(|s| s.number).collect();
    assert_eq!(skipped, [2]);
    let changed: Vec<usize> = replayed
        .comparison
        .differences
        .iter()
        .filter_map(|d| match d {
            frame_audit::evidence::Difference::Findings { lookup, .. } => {
                replayed.number_of(*lookup)
            }
            _ => None,
        })
        .collect();
    let failing: Vec<usize> = failing
        .iter()
        .map(|&n| usize::try_from(n).unwrap())
        .collect();
    assert_eq!(changed, failing);
    std::fs::remove_file(&path).ok();
}

#[test]
fn the_number_is_the_position_from_one() {
    assert_eq!(frame_audit::evidence::lookup_number(0), 1);
    assert_eq!(frame_audit::evidence::lookup_number(6), 7);
    assert_eq!(frame_audit::evidence::lookup_number(usize::MAX), usize::MAX);
}
