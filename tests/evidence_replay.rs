//! The evidence record end to end: a loop with a known mistake recorded through the
//! library, its evidence read back (standalone JSON), replayed, and compared; other
//! tolerances change exactly the findings they should; the recording with its evidence
//! rows passes the official `rerun rrd verify`.

#![cfg(feature = "rerun")]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use frame_audit::check::Tolerances;
use frame_audit::evidence::{
    Difference, EvidenceRecord, FailureCategory, HopSource, LookupEvidence, QueryTime,
};
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::replay::{self, Replayed};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{LengthUnit, Stamp, Transform};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("frame-audit-evidence-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn at(seconds: f64) -> Stamp {
    Stamp::from_secs_f64(seconds).unwrap()
}

/// The camera mount, right (metres) or with the known mistake: millimetres declared as
/// metres.
fn mount(x: f64, z: f64) -> Transform {
    Transform::builder("base_link", "camera_link")
        .translation([x, 0.0, z], LengthUnit::Meter)
        .static_edge()
        .authority("robot.urdf")
        .build()
        .unwrap()
}

fn static_edges(tree: &FrameTree, mount_edge: &Transform) {
    tree.set_static_transform(mount_edge).unwrap();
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
    tree.set_static_transform(
        &Transform::builder("map", "odom")
            .translation_m([2.0, -1.0, 0.0])
            .static_edge()
            .authority("localizer")
            .build()
            .unwrap(),
    )
    .unwrap();
}

/// Odometry at 10 Hz: the robot drives forward and turns.
fn odometry(tree: &FrameTree, samples: usize) {
    for k in 0..samples {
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

/// Records the loop: interpolated lookups at a time, latest ones, a time-travel one, a
/// failing one, and a check of the caller's own; the last part labelled perception.
/// Returns the evidence the recorder wrote as standalone JSON.
fn record_loop(rrd: &Path) -> EvidenceRecord {
    let json = rrd.with_extension("json");
    let nominal = FrameTree::new();
    static_edges(&nominal, &mount(0.12, 0.31));
    let options = RecorderOptions {
        nominal: Some(Arc::new(nominal)),
        evidence_json: Some(json.clone()),
        seed: Some(42),
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(rrd, options).unwrap();
    let tree = FrameTree::new();
    tree.attach(&recorder);
    static_edges(&tree, &mount(120.0, 310.0));
    odometry(&tree, 20);
    for i in 0..12 {
        if i == 8 {
            recorder.set_failure_category(Some(FailureCategory::Perception));
        }
        let t = 0.05 + 0.13 * i as f64;
        tree.lookup("map", "camera_optical", LookupTime::At(at(t)))
            .unwrap();
    }
    tree.lookup("camera_optical", "map", LookupTime::Latest)
        .unwrap();
    // For an image stamped 2.0 s: the newest odometry (1.9 s) is 0.1 s old.
    recorder
        .lookup_latest_for(&tree, "map", "camera_optical", at(2.0))
        .unwrap();
    tree.lookup_at_times(
        "camera_optical",
        at(1.5),
        "camera_optical",
        at(0.75),
        "odom",
    )
    .unwrap();
    assert!(
        tree.lookup("map", "camera_optical", LookupTime::At(at(30.0)))
            .is_err()
    );
    recorder.check(&mount(0.12, 0.31));
    // A left-handed camera frame: no rotation, kept as given.
    let reflected = Transform::builder("camera_link", "camera_mirror")
        .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
        .translation([0.0, 12.5, 0.0], LengthUnit::Millimeter)
        .build()
        .unwrap();
    recorder.check(&reflected);
    recorder.flush().unwrap();
    EvidenceRecord::read_file(&json).unwrap()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn largest_difference(a: &LookupEvidence, b: &LookupEvidence) -> f64 {
    // A chain that is no rigid motion (a reflection) has no pose to give.
    let (Some(a), Some(b)) = (a.output.as_ref(), b.output.as_ref()) else {
        assert_eq!(a.output, b.output);
        return 0.0;
    };
    let q = a
        .transform
        .quat_xyzw
        .iter()
        .zip(b.transform.quat_xyzw)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    q.max(distance(
        a.transform.translation_m,
        b.transform.translation_m,
    ))
    .max(distance(a.probe_in_target_m, b.probe_in_target_m))
}

fn replay_with(record: &EvidenceRecord, tolerances: Option<&Tolerances>, rrd: &Path) -> Replayed {
    let recorder = Recorder::to_file(rrd, replay::recorder_options(record, tolerances)).unwrap();
    replay::replay(record, &recorder).unwrap()
}

fn checks(lookup: &LookupEvidence) -> Vec<&str> {
    let mut names: Vec<&str> = lookup.failures.iter().map(|f| f.check.as_str()).collect();
    names.sort();
    names
}

#[test]
fn the_evidence_holds_the_exact_case() {
    let record = record_loop(&scratch("holds.rrd"));
    assert_eq!(record.seed, Some(42));
    assert_eq!(
        record.configuration.reference.as_deref(),
        Some("nominal tree")
    );
    assert!(record.configuration.recorder.is_some());
    // 12 at a time, 2 latest, 1 time travel, 1 failed, 2 own checks.
    assert_eq!(
        record.lookups.len(),
        18,
        "{:#?}",
        record.lookups.iter().map(|l| &l.query).collect::<Vec<_>>()
    );
    let first = &record.lookups[0];
    assert_eq!(first.query.kind, "lookup");
    assert_eq!(first.query.time, QueryTime::At(at(0.05).nanos()));
    let odom = first
        .edges
        .iter()
        .find(|e| e.child == "base_link")
        .expect("the odometry edge");
    match odom.source {
        HopSource::Between {
            earlier,
            later,
            factor,
        } => {
            assert_eq!((earlier.stamp_ns, later.stamp_ns), (0, 100_000_000));
            assert!((factor - 0.5).abs() < 1e-12, "{factor}");
        }
        other => panic!("expected an interpolated hop, got {other:?}"),
    }
    assert_eq!(odom.authority.as_deref(), Some("wheel_odometry"));
    let camera = first
        .edges
        .iter()
        .find(|e| e.child == "camera_link")
        .unwrap();
    assert!(camera.is_static);
    assert_eq!(
        camera.reference.unwrap().parent_from_child.translation_m,
        [0.12, 0.0, 0.31]
    );
    let output = first.output.as_ref().unwrap();
    assert_eq!(output.residual_per_hop_m.len(), 4);
    // The residual appears at the mount and stays.
    assert!(output.residual_per_hop_m[0] < 1e-12 && output.residual_per_hop_m[1] > 100.0);
    assert!(checks(first).contains(&"unit_plausibility"));
    assert!(first.failures.iter().all(|f| f.category.is_none()));
    assert!(
        record.lookups[8]
            .failures
            .iter()
            .all(|f| f.category == Some(FailureCategory::Perception))
    );
    let for_image = &record.lookups[13];
    assert_eq!(for_image.query.time, QueryTime::Latest);
    assert_eq!(for_image.query.checked_at_ns, Some(at(2.0).nanos()));
    let odom_age = for_image.edges.iter().find_map(|e| e.age_ns).unwrap();
    assert_eq!(odom_age, at(2.0).nanos() - at(1.9).nanos());
    let travel = &record.lookups[14];
    assert_eq!(travel.query.kind, "lookup_at_times");
    assert_eq!(travel.query.time_travel.as_ref().unwrap().fixed, "odom");
    assert_eq!(travel.query.checked_at_ns, None);
    let failed = &record.lookups[15];
    assert!(
        failed.error.as_deref().unwrap().contains("extrapolat"),
        "{failed:?}"
    );
    assert_eq!(record.lookups[16].query.kind, "check");
    let mirror = &record.lookups[17];
    assert!(checks(mirror).contains(&"determinant"), "{mirror:?}");
    let HopSource::Exact(sample) = mirror.edges[0].source else {
        panic!("{mirror:?}");
    };
    assert_eq!(sample.linear_rows.unwrap()[2][2], -1.0);
}

#[test]
fn a_replay_reproduces_every_tree_lookup() {
    let record = record_loop(&scratch("original.rrd"));
    let out = scratch("replayed.rrd");
    let replayed = replay_with(&record, None, &out);
    let skipped: Vec<&str> = replayed.skipped.iter().map(|s| s.kind.as_str()).collect();
    // Only the failed lookup: it has no edges to rebuild.
    assert_eq!(skipped, ["lookup"], "{:?}", replayed.skipped);
    assert_eq!(replayed.record.lookups.len(), 17);
    assert!(replayed.comparison.is_equal(), "{:#?}", replayed.comparison);
    let originals = record.lookups.iter().filter(|l| l.error.is_none());
    for (original, again) in originals.zip(&replayed.record.lookups) {
        assert!(largest_difference(original, again) <= 1e-12);
        assert_eq!(checks(original), checks(again));
        assert_eq!(original.output, again.output, "bit for bit");
    }
    // The replay's own recording holds its evidence, which reads back the same.
    let again = EvidenceRecord::read_file(out.with_extension("json"));
    assert!(again.is_err(), "the replay was not asked for a JSON file");
    verify(&out);
}

#[test]
fn raising_the_unit_tolerance_clears_exactly_the_unit_findings() {
    let record = record_loop(&scratch("tolerant.rrd"));
    let tolerances = frame_audit::check::tolerances_from_str(
        "raise.yaml",
        "robot_extent_m: 1000.0\n",
        &record.configuration.tolerances,
    )
    .unwrap();
    let replayed = replay_with(&record, Some(&tolerances), &scratch("tolerant-replay.rrd"));
    let mut changed = 0;
    for difference in &replayed.comparison.differences {
        match difference {
            Difference::Configuration => {}
            Difference::Findings {
                only_left,
                only_right,
                ..
            } => {
                changed += 1;
                assert!(only_right.is_empty(), "{difference:?}");
                assert!(
                    only_left.iter().all(|(check, parent, child)| {
                        let frames = [parent.as_str(), child.as_str()];
                        check == "unit_plausibility"
                            && (frames == ["base_link", "camera_link"]
                                || frames == ["camera_link", "base_link"])
                    }),
                    "{difference:?}"
                );
            }
            other => panic!("only the configuration and the unit findings change: {other:?}"),
        }
    }
    let with_unit = record
        .lookups
        .iter()
        .filter(|l| l.query.kind != "check" && checks(l).contains(&"unit_plausibility"))
        .count();
    assert!(with_unit >= 12);
    assert_eq!(changed, with_unit);
    // The mount still departs from the nominal tree: that finding stays.
    assert!(
        replayed
            .record
            .lookups
            .iter()
            .take(12)
            .all(|l| checks(l).contains(&"nominal"))
    );
}

#[test]
fn a_stricter_latency_budget_adds_stale_findings_only() {
    let record = record_loop(&scratch("strict.rrd"));
    let tolerances = Tolerances {
        max_age_ns: 50_000_000,
        ..record.configuration.tolerances.clone()
    };
    let replayed = replay_with(&record, Some(&tolerances), &scratch("strict-replay.rrd"));
    let added: Vec<&(String, String, String)> = replayed
        .comparison
        .differences
        .iter()
        .flat_map(|d| match d {
            Difference::Findings {
                only_left,
                only_right,
                ..
            } => {
                assert!(only_left.is_empty(), "{d:?}");
                only_right.iter().collect()
            }
            Difference::Configuration => Vec::new(),
            other => panic!("{other:?}"),
        })
        .collect();
    // Only the lookup for the image at 2.0 s uses a sample older than 50 ms (0.1 s); the
    // others are checked at the time their values hold at.
    assert_eq!(
        added,
        [&(
            "stamp_age".to_owned(),
            "odom".to_owned(),
            "base_link".to_owned()
        )],
        "{:#?}",
        replayed.comparison
    );
}

/// The official Rerun CLI: `FRAME_AUDIT_RERUN_CLI`, else the project's shared copy beside
/// the repository.
fn rerun_cli() -> Option<PathBuf> {
    let beside = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/tools/rerun");
    std::env::var_os("FRAME_AUDIT_RERUN_CLI")
        .map(PathBuf::from)
        .into_iter()
        .chain([beside, PathBuf::from("/work/shared/tools/rerun")])
        .find(|p| p.is_file())
}

fn verify(path: &Path) {
    let Some(cli) = rerun_cli() else {
        eprintln!("no Rerun CLI here: {} was not verified", path.display());
        return;
    };
    let out = std::process::Command::new(cli)
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rerun rrd verify {}: {}{}",
        path.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_recording_with_evidence_rows_passes_rerun_verify() {
    let rrd = scratch("verify.rrd");
    record_loop(&rrd);
    verify(&rrd);
}

#[test]
fn records_written_earlier_read_and_reproduce() {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/evidence");
    for (name, replayed_at_least) in [("check_mistakes.json", 10), ("lookup_robot.json", 1)] {
        let record = EvidenceRecord::read_file(data.join(name)).unwrap();
        let again = Recorder::disabled_with(replay::recorder_options(&record, None));
        let replayed = replay::replay(&record, &again).unwrap();
        assert!(
            replayed.skipped.is_empty(),
            "{name}: {:?}",
            replayed.skipped
        );
        assert_eq!(replayed.record.lookups.len(), replayed_at_least, "{name}");
        assert!(
            replayed.comparison.is_equal(),
            "{name}: {:#?}",
            replayed.comparison
        );
    }
    let lookup = EvidenceRecord::read_file(data.join("lookup_robot.json")).unwrap();
    assert!(
        lookup.lookups[0]
            .edges
            .iter()
            .any(|e| matches!(e.source, HopSource::Between { .. }))
    );
}

/// A run of the caller's own chains: a known point checked with and without a reference
/// chain, a chain audited against a reference, then what cannot be replayed (a refused
/// insert, findings the program logged itself, a failed lookup).
fn record_own_chains(rrd: &Path) -> EvidenceRecord {
    let json = rrd.with_extension("json");
    let options = RecorderOptions {
        evidence_json: Some(json.clone()),
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(rrd, options).unwrap();
    // The mount typed in millimetres but declared as metres, and the right one.
    let chain = [
        Transform::builder("odom", "base_link")
            .translation_m([1.0, 0.5, 0.0])
            .stamp(at(1.0))
            .build()
            .unwrap(),
        mount(120.0, 310.0),
    ];
    let reference = [chain[0].clone(), mount(0.12, 0.31)];
    let point_in_camera_m = [1.5, 0.0, 0.0];
    let expected_in_odom_m = [1.0 + 0.12 + 1.5, 0.5, 0.31];
    recorder.set_failure_category(Some(FailureCategory::Perception));
    let report = recorder
        .known_point(
            &chain,
            point_in_camera_m,
            expected_in_odom_m,
            Some(&reference),
        )
        .unwrap();
    assert_eq!(report.first_divergent_hop, Some(1));
    recorder
        .known_point(&reference, point_in_camera_m, expected_in_odom_m, None)
        .unwrap();
    recorder
        .audit_chain(&chain, Some(at(1.05)), Some(&reference))
        .unwrap();
    recorder.set_failure_category(None);
    let tree = FrameTree::new();
    tree.attach(&recorder);
    tree.set_static_transform(&mount(0.12, 0.31)).unwrap();
    // `camera_link` has a parent already: refused.
    let ghost = Transform::builder("ghost", "camera_link")
        .static_edge()
        .build()
        .unwrap();
    assert!(tree.set_static_transform(&ghost).is_err());
    recorder.log_findings(&report.findings);
    assert!(
        tree.lookup("base_link", "no_such_frame", LookupTime::Latest)
            .is_err()
    );
    recorder.flush().unwrap();
    EvidenceRecord::read_file(&json).unwrap()
}

#[test]
fn known_points_and_reference_chains_replay_bit_for_bit() {
    let rrd = scratch("own_chains.rrd");
    let record = record_own_chains(&rrd);
    let kinds: Vec<&str> = record
        .lookups
        .iter()
        .map(|l| l.query.kind.as_str())
        .collect();
    assert_eq!(
        kinds,
        [
            "known_point",
            "known_point",
            "chain",
            "set_static_transform",
            "findings",
            "lookup"
        ]
    );
    let output = record.lookups[0].output.as_ref().unwrap();
    assert_eq!(
        output.expected_in_target_m,
        Some([1.0 + 0.12 + 1.5, 0.5, 0.31])
    );
    assert_eq!(output.residual_per_hop_m.len(), 2);
    assert!(
        record.lookups[0]
            .edges
            .iter()
            .all(|e| e.reference.is_some())
    );
    assert!(
        record.lookups[1]
            .edges
            .iter()
            .all(|e| e.reference.is_none())
    );

    let out = scratch("own_chains_replayed.rrd");
    let replayed = replay_with(&record, None, &out);
    let skipped: Vec<&str> = replayed.skipped.iter().map(|s| s.kind.as_str()).collect();
    assert_eq!(
        skipped,
        ["set_static_transform", "findings", "lookup"],
        "{:?}",
        replayed.skipped
    );
    assert!(replayed.skipped[0].reason.contains("refused insert"));
    assert_eq!(replayed.record.lookups.len(), 3);
    assert!(replayed.comparison.is_equal(), "{:#?}", replayed.comparison);
    for (original, again) in record.lookups.iter().zip(&replayed.record.lookups) {
        assert_eq!(original.output, again.output, "bit for bit");
        assert_eq!(original.edges, again.edges);
        assert_eq!(checks(original), checks(again));
        assert!(
            again
                .failures
                .iter()
                .all(|f| f.category == Some(FailureCategory::Perception))
        );
    }
    assert!(checks(&replayed.record.lookups[0]).contains(&"known_point"));
    assert!(!checks(&replayed.record.lookups[1]).contains(&"known_point"));
    verify(&out);

    // The same rows in the recording: its evidence reads back as the JSON does.
    let from_rrd = frame_audit::inspect::read_evidence(&rrd).unwrap();
    assert!(record.compare(&from_rrd).is_equal());

    // A looser known-point tolerance clears the known-point finding and nothing else.
    let loose = Tolerances {
        known_point_m: 1000.0,
        ..record.configuration.tolerances.clone()
    };
    let replayed = replay_with(&record, Some(&loose), &scratch("own_chains_loose.rrd"));
    let before = checks(&record.lookups[0]);
    let after = checks(&replayed.record.lookups[0]);
    let expected: Vec<&str> = before
        .iter()
        .copied()
        .filter(|c| *c != "known_point")
        .collect();
    assert_eq!(after, expected);
    assert!(before.len() > after.len());
}

#[test]
fn refused_inserts_and_logged_findings_are_failure_labels() {
    let record = record_own_chains(&scratch("labels.rrd"));
    let refused = &record.lookups[3];
    assert!(
        refused.error.as_deref().unwrap().contains("ghost"),
        "{refused:?}"
    );
    assert_eq!(refused.failures.len(), 1);
    assert_eq!(refused.failures[0].child, "camera_link");
    assert_eq!(refused.failures[0].severity, "error");
    let logged = &record.lookups[4];
    let first = &record.lookups[0];
    let known: Vec<_> = first
        .failures
        .iter()
        .filter(|f| f.check == "known_point")
        .collect();
    assert!(!known.is_empty());
    assert!(logged.failures.iter().any(|f| f.check == "known_point"));
    // Logged after the category was cleared.
    assert!(logged.failures.iter().all(|f| f.category.is_none()));
}
