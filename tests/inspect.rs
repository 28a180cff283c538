//! Reading recordings back (`frame_audit::inspect`): a loop with a known unit mistake
//! recorded by the library and read back, the grouped findings and the faulty hop; files
//! cut at many offsets, random bytes, an empty file, a Rerun recording made by another
//! program, and the recordings committed from older runs.
#![cfg(feature = "rerun")]

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use frame_audit::inspect::{self, FaultBasis, InspectError};
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::FrameTree;
use frame_audit::{LengthUnit, Stamp, Transform, convention};

const MS: i64 = 1_000_000;
const LOOKUPS: i64 = 12;

fn temp_path(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!(
        "frame-audit-inspect-{}-{n}-{name}",
        std::process::id()
    ))
}

fn mount(x_m: f64) -> Transform {
    Transform::builder("base_link", "camera_link")
        .rpy(0.0, 0.3, 0.0)
        .translation([x_m, 0.0, 0.3], LengthUnit::Meter)
        .static_edge()
        .authority("robot.urdf")
        .build()
        .unwrap()
}

fn optical() -> Transform {
    convention::body_from_optical_transform("camera_link", "camera_optical_frame").unwrap()
}

fn odom(k: i64) -> Transform {
    Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, 0.1 * k as f64)
        .translation_m([0.1 * k as f64, 0.0, 0.0])
        .stamp(Stamp::from_nanos(k * 100 * MS))
        .authority("odometry")
        .build()
        .unwrap()
}

/// A robot loop whose camera mount was typed in millimetres (120) but declared as metres,
/// recorded against the nominal tree with the right mount (0.12 m). Every lookup is
/// flushed on its own, so a cut file loses lookups one by one.
fn record_unit_mistake(path: &Path, with_nominal: bool) {
    let nominal = FrameTree::new();
    nominal.set_static_transform(&mount(0.12)).unwrap();
    nominal.set_static_transform(&optical()).unwrap();
    let options = RecorderOptions {
        nominal: with_nominal.then(|| Arc::new(nominal)),
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(path, options).unwrap();
    let tree = FrameTree::new();
    recorder.set_static_transform(&tree, &mount(120.0)).unwrap();
    recorder.set_static_transform(&tree, &optical()).unwrap();
    for k in 0..=LOOKUPS {
        recorder.set_transform(&tree, &odom(k)).unwrap();
    }
    recorder.flush().unwrap();
    for k in 1..=LOOKUPS {
        recorder
            .lookup(
                &tree,
                "odom",
                "camera_optical_frame",
                Stamp::from_nanos(k * 100 * MS),
            )
            .unwrap();
        // Each lookup in chunks of its own. On a loaded machine a flush can time out;
        // the rows still reach the file (what the tests check), in larger chunks.
        let _ = recorder.flush();
    }
}

#[test]
fn a_unit_mistake_is_grouped_once_and_its_hop_is_the_mount() {
    let path = temp_path("unit.rrd");
    record_unit_mistake(&path, true);
    let recording = inspect::read_recording(&path).unwrap();
    assert!(recording.truncation.is_none(), "{:?}", recording.truncation);
    assert_eq!(recording.skipped_messages, 0);
    assert_eq!(recording.lookups.len(), LOOKUPS as usize);
    for frame in ["odom", "base_link", "camera_link", "camera_optical_frame"] {
        assert!(recording.frames.iter().any(|f| f == frame), "{frame}");
    }
    let mount_edge = recording
        .edges
        .iter()
        .find(|e| e.child == "camera_link")
        .unwrap();
    assert_eq!(mount_edge.parent, "base_link");
    assert_eq!(mount_edge.authority.as_deref(), Some("robot.urdf"));
    assert_eq!(mount_edge.kind.as_deref(), Some("static"));
    assert_eq!(mount_edge.hop_uses, LOOKUPS as usize);
    let odom_edge = recording
        .edges
        .iter()
        .find(|e| e.child == "base_link")
        .unwrap();
    assert_eq!(odom_edge.inserts, LOOKUPS as usize + 1);
    assert_eq!(odom_edge.first_stamp_ns, Some(0));
    assert_eq!(odom_edge.last_stamp_ns, Some(LOOKUPS * 100 * MS));

    let report = recording.report();
    assert!(report.has_problems());
    assert_eq!(report.lookups, LOOKUPS as usize);
    let unit = report
        .findings
        .iter()
        .find(|g| g.check == "unit_plausibility")
        .expect("a unit_plausibility group");
    assert_eq!(
        (unit.parent.as_str(), unit.child.as_str()),
        ("base_link", "camera_link")
    );
    // One group for all repeats: as many as lookups that had it, first and last in order.
    let lookups_with_it = recording
        .findings
        .iter()
        .filter(|f| f.check == "unit_plausibility" && !f.is_refusal())
        .map(|f| f.lookup)
        .collect::<std::collections::BTreeSet<_>>();
    assert_eq!(unit.lookups, lookups_with_it.len());
    assert!(unit.lookups >= LOOKUPS as usize, "{unit:?}");
    let groups_of_it = report
        .findings
        .iter()
        .filter(|g| g.check == "unit_plausibility" && g.child == "camera_link")
        .count();
    assert_eq!(groups_of_it, 1);
    assert!(
        unit.first.lookup <= 1 && unit.last.lookup == LOOKUPS,
        "{unit:?}"
    );
    assert!(unit.first.stamp_ns <= unit.last.stamp_ns);
    let rows: usize = report.findings.iter().map(|g| g.count).sum();
    assert_eq!(rows, recording.findings.len());

    // Every lookup fails, and the residual first appears at the mount (hop 2: the optical
    // edge is applied first and matches the reference).
    assert_eq!(report.failing_lookups.len(), LOOKUPS as usize);
    for failing in &report.failing_lookups {
        let hop = failing.faulty_hop.as_ref().expect("a faulty hop");
        // By residual, or as the recorder judged it where the recording says.
        assert!(
            matches!(hop.basis, FaultBasis::Residual | FaultBasis::Recorded),
            "{hop:?}"
        );
        assert_eq!(
            (hop.parent.as_str(), hop.child.as_str()),
            ("base_link", "camera_link")
        );
        assert_eq!(hop.hop, 2);
        assert!(hop.residual_m.unwrap() > 100.0, "{hop:?}");
        assert!(hop.residual_before_m.unwrap() < 1e-6, "{hop:?}");
        assert!(
            hop.checks.iter().any(|c| c == "unit_plausibility"),
            "{hop:?}"
        );
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn without_a_reference_the_faulty_hop_comes_from_the_findings() {
    let path = temp_path("noref.rrd");
    record_unit_mistake(&path, false);
    let report = inspect::read_recording(&path).unwrap().report();
    assert_eq!(report.failing_lookups.len(), LOOKUPS as usize);
    for failing in &report.failing_lookups {
        let hop = failing.faulty_hop.as_ref().expect("a faulty hop");
        assert!(
            matches!(hop.basis, FaultBasis::Finding | FaultBasis::Recorded),
            "{hop:?}"
        );
        assert_eq!(hop.child, "camera_link", "{hop:?}");
        assert_eq!(hop.residual_m, None);
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn a_clean_run_has_no_problems() {
    let path = temp_path("clean.rrd");
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let tree = FrameTree::new();
        recorder.set_static_transform(&tree, &mount(0.12)).unwrap();
        recorder.set_transform(&tree, &odom(1)).unwrap();
        recorder
            .lookup(&tree, "odom", "camera_link", Stamp::from_nanos(100 * MS))
            .unwrap();
    }
    let report = inspect::read_recording(&path).unwrap().report();
    assert_eq!(report.lookups, 1);
    assert!(!report.has_problems(), "{:?}", report.findings);
    assert!(report.failing_lookups.is_empty());
    let _ = std::fs::remove_file(&path);
}

#[test]
fn a_cut_file_keeps_what_was_read_and_says_where_it_stops() {
    let path = temp_path("whole.rrd");
    record_unit_mistake(&path, true);
    let bytes = std::fs::read(&path).unwrap();
    let full = inspect::read_recording(&path).unwrap();
    let cut_path = temp_path("cut.rrd");
    let mut previous_lookups = 0;
    let mut fewer = 0;
    // Ten offsets spread over the file, plus the edges: inside the header, one byte short.
    let mut offsets: Vec<usize> = (0..10).map(|i| bytes.len() * (2 * i + 1) / 20).collect();
    offsets.extend([1, 5, 13, bytes.len() - 1]);
    offsets.sort_unstable();
    for &offset in &offsets {
        std::fs::write(&cut_path, &bytes[..offset]).unwrap();
        match inspect::read_recording(&cut_path) {
            Ok(recording) => {
                let truncation = recording.truncation.as_ref().expect("a truncation");
                assert_eq!(truncation.total_bytes, offset as u64);
                assert!(truncation.read_bytes <= offset as u64);
                assert!(recording.lookups.len() <= full.lookups.len());
                assert!(recording.findings.len() <= full.findings.len());
                assert!(recording.hops.len() <= full.hops.len());
                // A later cut never holds fewer lookups than an earlier one.
                assert!(recording.lookups.len() >= previous_lookups, "at {offset}");
                previous_lookups = recording.lookups.len();
                if recording.lookups.len() < full.lookups.len() {
                    fewer += 1;
                }
                // What was read is a prefix of the whole: the same first lookups.
                assert_eq!(
                    recording.lookups[..],
                    full.lookups[..recording.lookups.len()],
                    "at {offset}"
                );
            }
            Err(InspectError::Truncated {
                read_bytes,
                total_bytes,
                ..
            }) => {
                assert_eq!(total_bytes, offset as u64);
                assert!(read_bytes <= total_bytes);
                assert_eq!(previous_lookups, 0, "at {offset}");
            }
            Err(other) => panic!("at {offset} of {}: {other}", bytes.len()),
        }
    }
    assert!(fewer >= 5, "the first cuts hold fewer lookups: {fewer}");
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_file(&cut_path);
}

#[test]
fn random_bytes_and_an_empty_file_are_not_recordings() {
    let path = temp_path("random.rrd");
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let random: Vec<u8> = (0..4096)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state as u8
        })
        .collect();
    for bytes in [&random[..], b"", b"RRF"] {
        std::fs::write(&path, bytes).unwrap();
        let error = inspect::read_recording(&path).unwrap_err();
        let message = error.to_string();
        match (&error, bytes.len()) {
            (InspectError::NotRrd { path: named, .. }, _) => assert_eq!(named, &path),
            // The first three bytes of the magic: a file cut in its header.
            (InspectError::Truncated { .. }, 3) => {}
            _ => panic!("{message}"),
        }
        assert!(message.contains(&path.display().to_string()), "{message}");
    }
    let missing = inspect::read_recording(temp_path("missing.rrd")).unwrap_err();
    assert!(matches!(missing, InspectError::Io { .. }), "{missing}");
    let _ = std::fs::remove_file(&path);
}

#[test]
fn a_recording_from_another_program_is_named_as_such() {
    let path = temp_path("other.rrd");
    {
        let rec = rerun::RecordingStreamBuilder::new("some_other_app")
            .save(&path)
            .unwrap();
        rec.log("points", &rerun::Points3D::new([[1.0_f32, 2.0, 3.0]]))
            .unwrap();
        rec.flush_blocking().unwrap();
    }
    let error = inspect::read_recording(&path).unwrap_err();
    match &error {
        InspectError::NotFrameAudit {
            application_id,
            entities,
            ..
        } => {
            assert_eq!(application_id.as_deref(), Some("some_other_app"));
            assert!(*entities >= 1);
        }
        other => panic!("{other}"),
    }
    assert!(
        error.to_string().contains("not one frame-audit made"),
        "{error}"
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn recordings_from_older_runs_read_back() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings");
    let mut read = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "rrd") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let recording = inspect::read_recording(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(recording.truncation.is_none(), "{name}");
        assert_eq!(recording.skipped_messages, 0, "{name}");
        // The diagnosis recording holds a diagnosis, not lookups.
        if name != "reach_diagnosis" {
            assert!(!recording.frames.is_empty(), "{name}");
            assert!(!recording.lookups.is_empty(), "{name}");
        }
        let report = recording.report();
        // Each shipped mistake shows as a problem with a faulty hop; the correct run not.
        if name == "correct" {
            assert!(report.failing_lookups.is_empty(), "{name}: {report:?}");
        } else if name != "demo" && name != "reach_diagnosis" {
            assert!(report.has_problems(), "{name}");
        }
        read += 1;
    }
    assert!(read >= 5, "{read} recordings in {}", dir.display());
}

#[test]
fn the_evidence_in_a_recording_is_the_standalone_json() {
    let path = temp_path("evidence.rrd");
    let json = temp_path("evidence.json");
    {
        let recorder = Recorder::to_file(
            &path,
            RecorderOptions {
                evidence_json: Some(json.clone()),
                seed: Some(7),
                ..RecorderOptions::default()
            },
        )
        .unwrap();
        let tree = FrameTree::new();
        recorder.set_static_transform(&tree, &mount(120.0)).unwrap();
        for k in 0..=3 {
            recorder.set_transform(&tree, &odom(k)).unwrap();
        }
        for k in 1..=3 {
            recorder
                .lookup(
                    &tree,
                    "odom",
                    "camera_link",
                    Stamp::from_nanos(k * 100 * MS),
                )
                .unwrap();
        }
    }
    let from_rrd = inspect::read_evidence(&path).unwrap();
    let from_json = frame_audit::evidence::EvidenceRecord::read_file(&json).unwrap();
    assert_eq!(from_rrd.lookups.len(), 3);
    assert_eq!(from_rrd.seed, Some(7));
    assert!(from_rrd.gaps.is_empty(), "{:?}", from_rrd.gaps);
    assert!(from_rrd.compare(&from_json).is_equal());
    assert_eq!(from_rrd, from_json);

    // Cut short, the record holds the lookups read before the cut, never more.
    let bytes = std::fs::read(&path).unwrap();
    let cut = temp_path("evidence-cut.rrd");
    for i in 1..10 {
        std::fs::write(&cut, &bytes[..bytes.len() * i / 10]).unwrap();
        match inspect::read_evidence(&cut) {
            Ok(partial) => {
                assert!(partial.lookups.len() <= 3);
                assert_eq!(
                    partial.lookups[..],
                    from_rrd.lookups[..partial.lookups.len()]
                );
            }
            Err(
                InspectError::Truncated { .. }
                | InspectError::NoEvidence { .. }
                | InspectError::Evidence { .. },
            ) => {}
            Err(other) => panic!("at {i}/10: {other}"),
        }
    }
    // A recording from before the evidence rows says so.
    let older = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/demo.rrd");
    if inspect::read_recording(&older).unwrap().evidence.is_empty() {
        let error = inspect::read_evidence(&older).unwrap_err();
        assert!(matches!(error, InspectError::NoEvidence { .. }), "{error}");
    }
    for p in [&path, &json, &cut] {
        let _ = std::fs::remove_file(p);
    }
}
