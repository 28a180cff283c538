//! Recordings read back with Rerun's own decoder: entities, frame names, metadata columns,
//! the blueprint, and the residual per hop that jumps at the faulty edge. Also the
//! environment variable, the disabled recorder, a failing sink, dropping instead of
//! blocking, the triggered mode and the size cap.
#![cfg(feature = "rerun")]

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use frame_audit::record::{ENV_RRD, Recorder, RecorderOptions, Trigger};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{LengthUnit, Stamp, Transform, convention};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

fn temp_path(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("frame-audit-{}-{n}-{name}", std::process::id()))
}

/// Every chunk of a file, recording and blueprint stores apart.
struct Decoded {
    recording: Vec<Chunk>,
    blueprint: Vec<Chunk>,
}

fn decode(path: &Path) -> Decoded {
    let mut decoded = Decoded {
        recording: Vec::new(),
        blueprint: Vec::new(),
    };
    let file = BufReader::new(File::open(path).unwrap());
    for message in DecoderApp::decode_eager(file).unwrap() {
        if let LogMsg::ArrowMsg(store_id, arrow) = message.unwrap() {
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            if store_id.is_blueprint() {
                decoded.blueprint.push(chunk);
            } else {
                decoded.recording.push(chunk);
            }
        }
    }
    decoded
}

impl Decoded {
    fn entity(&self, path: &str) -> impl Iterator<Item = &Chunk> {
        let path = rerun::EntityPath::from(path);
        self.recording
            .iter()
            .filter(move |c| c.entity_path() == &path)
    }

    fn has_component(&self, path: &str, component: &str) -> bool {
        self.entity(path).any(|c| {
            c.component_descriptors()
                .any(|d| d.component.as_str() == component)
        })
    }

    /// `(step, value)` of an f64 component, sorted by step.
    fn f64s(&self, path: &str, component: &'static str) -> Vec<(i64, f64)> {
        let id = rerun::ComponentIdentifier::from(component);
        let mut out: Vec<(i64, f64)> = self
            .entity(path)
            .flat_map(|c| {
                c.iter_component_indices("step".into(), id)
                    .zip(c.iter_slices::<f64>(id))
                    .flat_map(|((t, _), values)| {
                        values
                            .iter()
                            .map(move |v| (t.as_i64(), *v))
                            .collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        out.sort_by_key(|(t, _)| *t);
        out
    }

    /// `(lookup, values)` per row of an f64 component, sorted by lookup.
    fn rows_f64(&self, path: &str, component: &'static str) -> Vec<(i64, Vec<f64>)> {
        let id = rerun::ComponentIdentifier::from(component);
        let mut out: Vec<(i64, Vec<f64>)> = self
            .entity(path)
            .flat_map(|c| {
                c.iter_component_indices("lookup".into(), id)
                    .zip(c.iter_slices::<f64>(id))
                    .map(|((t, _), values)| (t.as_i64(), values.to_vec()))
                    .collect::<Vec<_>>()
            })
            .collect();
        out.sort_by_key(|(t, _)| *t);
        out
    }

    fn u32s(&self, path: &str, component: &'static str) -> Vec<u32> {
        let id = rerun::ComponentIdentifier::from(component);
        self.entity(path)
            .flat_map(|c| {
                c.iter_slices::<u32>(id)
                    .flat_map(|s| s.to_vec())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn i64s(&self, path: &str, component: &'static str) -> Vec<i64> {
        let id = rerun::ComponentIdentifier::from(component);
        self.entity(path)
            .flat_map(|c| {
                c.iter_slices::<i64>(id)
                    .flat_map(|s| s.to_vec())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn strings(&self, path: &str, component: &'static str) -> Vec<String> {
        let id = rerun::ComponentIdentifier::from(component);
        self.entity(path)
            .flat_map(|c| {
                c.iter_slices::<String>(id)
                    .flatten()
                    .map(|s| s.as_str().to_owned())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn timelines(&self, path: &str) -> Vec<String> {
        let mut names: Vec<String> = self
            .entity(path)
            .flat_map(|c| {
                c.timelines()
                    .keys()
                    .map(|t| t.to_string())
                    .collect::<Vec<_>>()
            })
            .collect();
        names.sort();
        names.dedup();
        names
    }
}

const MS: i64 = 1_000_000;

fn mount(x_m: f64, unit: LengthUnit) -> Transform {
    Transform::builder("base_link", "camera_link")
        .rpy(0.0, 0.3, 0.0)
        .translation([x_m, 0.0, unit.from_meters(0.3)], unit)
        .static_edge()
        .authority("robot.urdf")
        .build()
        .unwrap()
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

/// A robot whose camera mount was typed in millimetres but declared as metres, and the
/// nominal tree with the right mount.
fn faulty_robot(recorder: &Recorder) -> (FrameTree, Arc<FrameTree>) {
    let nominal = FrameTree::new();
    nominal
        .set_static_transform(&mount(0.12, LengthUnit::Meter))
        .unwrap();
    let tree = FrameTree::new();
    recorder
        .set_static_transform(&tree, &mount(120.0, LengthUnit::Meter))
        .unwrap();
    recorder
        .set_static_transform(
            &tree,
            &convention::body_from_optical_transform("camera_link", "camera_optical_frame")
                .unwrap(),
        )
        .unwrap();
    for k in 0..5 {
        recorder.set_transform(&tree, &odom(k)).unwrap();
    }
    (tree, Arc::new(nominal))
}

fn options_with(nominal: Option<Arc<FrameTree>>) -> RecorderOptions {
    RecorderOptions {
        nominal,
        ..RecorderOptions::default()
    }
}

#[test]
fn the_residual_jumps_at_the_faulty_hop_and_not_before() {
    let path = temp_path("faulty.rrd");
    let nominal = {
        let n = FrameTree::new();
        n.set_static_transform(&mount(0.12, LengthUnit::Meter))
            .unwrap();
        n.set_static_transform(
            &convention::body_from_optical_transform("camera_link", "camera_optical_frame")
                .unwrap(),
        )
        .unwrap();
        Arc::new(n)
    };
    {
        let recorder = Recorder::to_file(&path, options_with(Some(nominal))).unwrap();
        let (tree, _) = faulty_robot(&recorder);
        for k in 1..4 {
            let t = recorder
                .lookup(
                    &tree,
                    "odom",
                    "camera_optical_frame",
                    Stamp::from_nanos(k * 100 * MS),
                )
                .unwrap();
            // The answer is the tree's, recorded or not.
            assert_eq!(
                t,
                tree.lookup(
                    "odom",
                    "camera_optical_frame",
                    Stamp::from_nanos(k * 100 * MS)
                )
                .unwrap()
            );
        }
    } // dropping the recorder flushes and finalizes the file
    let decoded = decode(&path);
    let chain = "odom_from_camera_optical_frame";
    let residual = decoded.rows_f64(&format!("/checks/residual_m/{chain}"), "Scalars:scalars");
    // Three lookups of three hops each: optical (correct), mount (wrong), odom (no nominal),
    // one row per lookup with one value per hop; the same residuals written once and held
    // to the last lookup, not once per lookup.
    assert_eq!(
        residual
            .iter()
            .map(|(lookup, _)| *lookup)
            .collect::<Vec<_>>(),
        [1, 3],
        "{residual:?}"
    );
    for (_, hops) in &residual {
        let [optical, mount, odom] = hops[..] else {
            panic!("three hops: {hops:?}");
        };
        assert!(
            optical < 1e-9,
            "no residual before the faulty edge: {hops:?}"
        );
        assert!(mount > 100.0, "the jump is at the mount hop: {hops:?}");
        assert!(
            (odom - mount).abs() < 1e-6,
            "a rigid hop carries the error on: {hops:?}"
        );
    }
    // Each hop is its own series, named by its edge: no saw between lookups.
    assert_eq!(
        decoded.strings(&format!("/checks/residual_m/{chain}"), "SeriesLines:names"),
        [
            "hop 1: camera_link_from_camera_optical_frame",
            "hop 2: base_link_from_camera_link",
            "hop 3: odom_from_base_link"
        ]
    );
    // The chain in 3D: green before the faulty hop, red from it on, the faulty hop labelled
    // with its edge and the findings; a static hop's segment written once.
    let green = 0x3c_c8_5a_ff_u32;
    let red = 0xeb_3c_32_ff_u32;
    for (order, color, is_static) in [
        ("camera_link_from_camera_optical_frame", green, true),
        ("base_link_from_camera_link", red, true),
        ("odom_from_base_link", red, false),
    ] {
        let entity = format!("/lookup/chain/{chain}/{order}");
        let colors = decoded.u32s(&entity, "LineStrips3D:colors");
        assert!(
            !colors.is_empty() && colors.iter().all(|c| *c == color),
            "{entity}: {colors:x?}"
        );
        let rows: usize = decoded.entity(&entity).map(|c| c.num_rows()).sum();
        // The odometry moves 0.1 m between these lookups: its segment is drawn each time.
        assert_eq!(rows, if is_static { 1 } else { 3 }, "{entity}");
    }
    let labels = decoded.strings(
        &format!("/lookup/chain/{chain}/base_link_from_camera_link"),
        "LineStrips3D:labels",
    );
    assert!(
        labels
            .iter()
            .any(|l| l.contains("hop 2: base_link_from_camera_link")
                && l.contains("nominal")
                && l.contains("m off the reference")),
        "{labels:?}"
    );
    // The lookup table names the faulty hop of every lookup.
    assert_eq!(decoded.i64s("/lookups", "faulty_hop"), [2, 2, 2]);
    assert_eq!(
        decoded.strings("/lookups", "faulty_edge"),
        ["base_link_from_camera_link"; 3]
    );
    // The latest lookup's hops, named, in a table.
    // Written once per change, after the one at lookup 0 that stands before any lookup.
    let (before, summary): (Vec<String>, Vec<String>) = decoded
        .strings("/lookup/summary", "TextDocument:text")
        .into_iter()
        .partition(|s| s.starts_with("**Before the first lookup**"));
    assert_eq!(before.len(), 1, "{before:?}");
    assert_eq!(summary.len(), 1, "written once: {summary:?}");
    assert!(
        summary[0].contains("2. **`base_link_from_camera_link` residual ")
            && summary[0].contains("<- the faulty hop**"),
        "{}",
        summary[0]
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn the_recording_holds_frames_metadata_findings_and_the_blueprint() {
    let path = temp_path("contents.rrd");
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let (tree, _) = faulty_robot(&recorder);
        recorder
            .lookup(
                &tree,
                "odom",
                "camera_optical_frame",
                Stamp::from_nanos(200 * MS),
            )
            .unwrap();
        recorder.flush().unwrap();
        assert_eq!(recorder.stats().dropped_records, 0);
    }
    let decoded = decode(&path);
    // Each edge is a Transform3D named with the real frame names.
    assert_eq!(
        decoded.strings("/tree/camera_link", "Transform3D:parent_frame")[0],
        "base_link"
    );
    assert_eq!(
        decoded.strings("/tree/camera_link", "Transform3D:child_frame")[0],
        "camera_link"
    );
    assert!(decoded.has_component("/tree/camera_link", "Transform3D:mat3x3"));
    assert_eq!(decoded.strings("/tree/camera_link", "unit")[0], "m");
    assert_eq!(
        decoded.strings("/tree/camera_link", "authority")[0],
        "robot.urdf"
    );
    for frame in ["odom", "base_link", "camera_link", "camera_optical_frame"] {
        let entity = format!("/frames/{frame}");
        assert!(
            decoded.has_component(&entity, "TransformAxes3D:axis_length"),
            "{entity}"
        );
        let names = decoded.strings(&entity, "CoordinateFrame:frame");
        assert!(
            !names.is_empty() && names.iter().all(|n| n == frame),
            "{names:?}"
        );
    }
    // The hop table: parent, child, unit, stamp and order of every hop.
    for column in [
        "parent",
        "child",
        "unit",
        "edge_stamp_ns",
        "order",
        "direction",
        "determinant",
        "age_s",
    ] {
        assert!(
            decoded.has_component("/lookup/hops", column),
            "missing {column}"
        );
    }
    assert_eq!(
        decoded.strings("/lookup/hops", "order"),
        [
            "camera_link_from_camera_optical_frame",
            "base_link_from_camera_link",
            "odom_from_base_link"
        ]
    );
    // Without a reference nothing is green: the hop a warning names is red from there on,
    // the hops before it grey, and there is no residual plot.
    let chain = "/lookup/chain/odom_from_camera_optical_frame";
    assert_eq!(
        decoded.u32s(
            &format!("{chain}/camera_link_from_camera_optical_frame"),
            "LineStrips3D:colors"
        ),
        [0x96_a0_b9_ff]
    );
    assert_eq!(
        decoded.u32s(
            &format!("{chain}/base_link_from_camera_link"),
            "LineStrips3D:colors"
        )[0],
        0xeb_3c_32_ff
    );
    assert!(
        decoded
            .rows_f64(
                "/checks/residual_m/odom_from_camera_optical_frame",
                "Scalars:scalars"
            )
            .is_empty()
    );
    // The findings: a warning-level text line and a row with the numbers.
    let levels = decoded.strings("/findings", "TextLog:level");
    assert!(levels.iter().any(|l| l == "WARN"), "{levels:?}");
    let checks = decoded.strings("/findings/table", "check");
    assert!(
        checks.iter().any(|c| c == "unit_plausibility"),
        "{checks:?}"
    );
    let measured = decoded.f64s("/findings/table", "measured");
    assert!(
        measured.iter().any(|(_, m)| (*m - 120.0004).abs() < 1e-3),
        "{measured:?}"
    );
    for column in [
        "parent",
        "child",
        "unit",
        "stamp_ns",
        "order",
        "threshold",
        "severity",
    ] {
        assert!(
            decoded.has_component("/findings/table", column),
            "missing {column}"
        );
    }
    // Every lookup row carries the three timelines.
    assert_eq!(
        decoded.timelines("/lookup/hops"),
        ["lookup", "stamp", "step"]
    );
    assert_eq!(
        decoded.timelines("/tree/base_link"),
        ["lookup", "stamp", "step"]
    );
    // The blueprint names the views a person needs.
    let classes: Vec<String> = decoded
        .blueprint
        .iter()
        .flat_map(|c| {
            c.iter_slices::<String>("ViewBlueprint:class_identifier".into())
                .flatten()
                .map(|s| s.as_str().to_owned())
                .collect::<Vec<_>>()
        })
        .collect();
    for class in ["3D", "TimeSeries", "TextDocument", "TextLog", "Dataframe"] {
        assert!(
            classes.iter().any(|c| c == class),
            "no {class} view in {classes:?}"
        );
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn a_repeated_finding_is_one_log_line_until_it_changes_or_clears() {
    let path = temp_path("grouped.rrd");
    let lookups = 100_usize;
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let tree = FrameTree::new();
        for k in 0..5 {
            recorder.set_transform(&tree, &odom(k)).unwrap();
        }
        // Odometry stopped at 0.4 s, images keep coming at 2 s: stamp_age on every lookup.
        let image = Stamp::from_nanos(2000 * MS);
        for _ in 0..lookups {
            recorder
                .lookup_latest_for(&tree, "odom", "base_link", image)
                .unwrap();
        }
        // Odometry is back, and the finding clears on the next lookup.
        recorder.set_transform(&tree, &odom(20)).unwrap();
        recorder
            .lookup_latest_for(&tree, "odom", "base_link", image)
            .unwrap();
    }
    let decoded = decode(&path);
    // The table keeps every row; the log has one line when the finding appears, one when
    // it clears, and no line per lookup.
    let table = decoded.strings("/findings/table", "check");
    assert_eq!(
        table.iter().filter(|c| *c == "stamp_age").count(),
        lookups,
        "{table:?}"
    );
    let lines = decoded.strings("/findings", "TextLog:text");
    let stale: Vec<&String> = lines.iter().filter(|l| l.contains("stamp_age")).collect();
    assert_eq!(stale.len(), 2, "{lines:#?}");
    assert!(stale[0].contains("first seen at lookup 1"), "{}", stale[0]);
    assert!(
        stale[1].starts_with("[cleared] stamp_age on odom_from_base_link")
            && stale[1].contains(&format!("after {lookups} lookups")),
        "{}",
        stale[1]
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn wrapped_transforms_are_recorded_the_same_way() {
    let path = temp_path("wrapped.rrd");
    let good = [
        mount(0.12, LengthUnit::Meter),
        odom_in("camera_link", "tool", 0.2),
    ];
    let bad = [
        mount(0.12, LengthUnit::Meter),
        odom_in("camera_link", "tool", 0.9),
    ];
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let findings = recorder.audit_chain(&bad, None, Some(&good)).unwrap();
        assert!(
            findings
                .iter()
                .any(|f| f.check == frame_audit::check::CheckKind::Nominal && f.hop == Some(1))
        );
        let composed = recorder.compose(&good[0], &good[1]).unwrap();
        assert_eq!(composed.into_frame().as_str(), "base_link");
        assert!(recorder.check(&good[0]).is_empty());
    }
    let decoded = decode(&path);
    let residual = decoded.rows_f64("/checks/residual_m/base_link_from_tool", "Scalars:scalars");
    // The faulty edge is applied first (it is the last factor), so the jump is at hop 1.
    let hops = &residual[0].1;
    assert!(
        hops[0] > 0.5 && (hops[1] - hops[0]).abs() < 1e-6,
        "{residual:?}"
    );
    let kinds = decoded.strings("/lookups", "kind");
    assert_eq!(kinds, ["chain", "compose", "check"]);
    let _ = std::fs::remove_file(&path);
}

fn odom_in(parent: &str, child: &str, x: f64) -> Transform {
    Transform::builder(parent, child)
        .translation_m([x, 0.0, 0.0])
        .static_edge()
        .build()
        .unwrap()
}

#[test]
fn a_disabled_recorder_records_nothing_and_answers_the_same() {
    let recorder = Recorder::disabled();
    assert!(!recorder.is_enabled());
    let (tree, _) = faulty_robot(&recorder);
    let at = LookupTime::At(Stamp::from_nanos(100 * MS));
    assert_eq!(
        recorder.lookup(&tree, "odom", "camera_link", at).unwrap(),
        tree.lookup("odom", "camera_link", at).unwrap()
    );
    assert!(recorder.lookup(&tree, "odom", "nowhere", at).is_err());
    recorder.flush().unwrap();
    assert_eq!(recorder.stats(), Default::default());
}

/// Runs one test of this file in a child process with the given environment.
fn run_child(test: &str, env: &[(&str, &str)]) -> std::process::Output {
    let mut command = std::process::Command::new(std::env::current_exe().unwrap());
    command.args([test, "--exact", "--nocapture", "--test-threads=1"]);
    command.env("FRAME_AUDIT_TEST_CHILD", "1");
    for (k, v) in env {
        command.env(k, v);
    }
    command.output().unwrap()
}

/// The child half of the environment-variable tests: instrumented code that uses the
/// global recorder and never mentions a path. Does nothing outside a child process.
#[test]
fn env_child_uses_the_global_recorder() {
    if std::env::var("FRAME_AUDIT_TEST_CHILD").is_err() {
        return;
    }
    let _guard = frame_audit::record::flush_on_exit();
    let recorder = frame_audit::record::global();
    let (tree, _) = faulty_robot(recorder);
    recorder
        .lookup(&tree, "odom", "camera_link", Stamp::from_nanos(100 * MS))
        .unwrap();
    println!("child enabled={}", recorder.is_enabled());
}

#[test]
fn the_environment_variable_turns_recording_on_and_rerun_off_wins() {
    let path = temp_path("env.rrd");
    let path_text = path.to_str().unwrap();
    let output = run_child(
        "env_child_uses_the_global_recorder",
        &[(ENV_RRD, path_text)],
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("child enabled=true"));
    // Finished when main returned, though the recorder lives in a static.
    let recording = frame_audit::inspect::read_recording(&path).unwrap();
    assert!(recording.truncation.is_none(), "{:?}", recording.truncation);
    let decoded = decode(&path);
    assert_eq!(decoded.strings("/lookups", "target"), ["odom"]);
    let _ = std::fs::remove_file(&path);

    let off = temp_path("off.rrd");
    let output = run_child(
        "env_child_uses_the_global_recorder",
        &[(ENV_RRD, off.to_str().unwrap()), ("RERUN", "off")],
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("child enabled=false"));
    assert!(!off.exists(), "RERUN=off must create no file");

    let output = run_child("env_child_uses_the_global_recorder", &[]);
    assert!(String::from_utf8_lossy(&output.stdout).contains("child enabled=false"));
}

/// A sink that accepts nothing and fails every flush, like a full disk.
struct FailingSink;

impl rerun::sink::LogSink for FailingSink {
    fn send(&self, _msg: LogMsg) {}

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), rerun::sink::SinkFlushError> {
        Err(rerun::sink::SinkFlushError::failed("disk full (simulated)"))
    }
}

#[test]
fn a_failing_sink_is_reported_once_and_changes_nothing() {
    let rec = rerun::RecordingStreamBuilder::new("frame_audit_test")
        .buffered()
        .unwrap();
    rec.set_sink(Box::new(FailingSink));
    let recorder = Recorder::from_stream(rec, RecorderOptions::default());
    let (tree, _) = faulty_robot(&recorder);
    for k in 0..50 {
        let at = Stamp::from_nanos((k % 4) * 100 * MS);
        assert_eq!(
            recorder.lookup(&tree, "odom", "camera_link", at).unwrap(),
            tree.lookup("odom", "camera_link", at).unwrap()
        );
    }
    let error = recorder.flush().unwrap_err();
    assert!(error.to_string().contains("disk full"), "{error}");
    let first = recorder.stats().sink_error.unwrap();
    // Later calls neither fail nor change the reported error.
    for _ in 0..20 {
        recorder
            .lookup(&tree, "odom", "camera_link", Stamp::from_nanos(100 * MS))
            .unwrap();
    }
    let _ = recorder.flush();
    let stats = recorder.stats();
    assert_eq!(stats.sink_error.as_deref(), Some(first.as_str()));
    assert!(
        stats.dropped_records > 0,
        "records after the failure are dropped and counted"
    );
}

/// A sink that, once stalled, blocks every send until released: a viewer that stopped
/// reading.
struct StalledSink(Arc<AtomicBool>);

impl rerun::sink::LogSink for StalledSink {
    fn send(&self, _msg: LogMsg) {
        while self.0.load(Ordering::Acquire) {
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), rerun::sink::SinkFlushError> {
        Ok(())
    }
}

#[test]
fn a_stalled_sink_drops_rows_instead_of_blocking_the_caller() {
    let stalled = Arc::new(AtomicBool::new(false));
    let rec = rerun::RecordingStreamBuilder::new("frame_audit_test")
        .batcher_config(rerun::log::ChunkBatcherConfig {
            flush_tick: Duration::from_millis(10),
            max_bytes_in_flight: 64 * 1024,
            ..rerun::log::ChunkBatcherConfig::DEFAULT
        })
        .buffered()
        .unwrap();
    rec.set_sink(Box::new(StalledSink(Arc::clone(&stalled))));
    let options = RecorderOptions {
        queue_capacity: 16,
        flush_timeout: Duration::from_millis(300),
        ..RecorderOptions::default()
    };
    let recorder = Recorder::from_stream(rec, options);
    let (tree, _) = faulty_robot(&recorder);
    stalled.store(true, Ordering::Release);
    // A watchdog turns a blocked caller into a failure instead of a hung test.
    let done = Arc::new(AtomicBool::new(false));
    let watchdog = {
        let (done, stalled) = (Arc::clone(&done), Arc::clone(&stalled));
        std::thread::spawn(move || {
            let start = Instant::now();
            while !done.load(Ordering::Acquire) && start.elapsed() < Duration::from_secs(120) {
                std::thread::sleep(Duration::from_millis(10));
            }
            let blocked = !done.load(Ordering::Acquire);
            stalled.store(false, Ordering::Release);
            blocked
        })
    };
    let mut k = 0;
    while recorder.stats().dropped_records == 0 && k < 1_000_000 {
        let at = Stamp::from_nanos((k % 4) * 100 * MS);
        assert_eq!(
            recorder.lookup(&tree, "odom", "camera_link", at).unwrap(),
            tree.lookup("odom", "camera_link", at).unwrap()
        );
        k += 1;
    }
    let stats = recorder.stats();
    assert!(
        stats.dropped_records > 0 && stats.dropped_rows > stats.dropped_records,
        "{stats:?}"
    );
    // Neither a flush nor the last drop waits for a stalled sink beyond the timeout.
    assert!(matches!(
        recorder.flush(),
        Err(frame_audit::record::RecordError::Timeout { waited_ms: 300 })
    ));
    drop(recorder);
    done.store(true, Ordering::Release);
    assert!(!watchdog.join().unwrap(), "the caller blocked");
}

#[test]
fn triggered_mode_keeps_the_records_around_a_problem() {
    let path = temp_path("triggered.rrd");
    {
        let options = RecorderOptions {
            trigger: Some(Trigger {
                before: 2,
                after: 1,
            }),
            ..RecorderOptions::default()
        };
        let recorder = Recorder::to_file(&path, options).unwrap();
        let tree = FrameTree::new();
        // These inserts are clean: they go to the ring and fall out of it.
        for k in 0..5 {
            recorder.set_transform(&tree, &odom(k)).unwrap();
        }
        let at = |k: i64| Stamp::from_nanos(k * 100 * MS);
        for k in 0..4 {
            recorder.lookup(&tree, "odom", "base_link", at(k)).unwrap();
        }
        // Lookup 5 fails: it and the two before it are written, then one more.
        assert!(recorder.lookup(&tree, "odom", "base_link", at(50)).is_err());
        for k in 0..4 {
            recorder.lookup(&tree, "odom", "base_link", at(k)).unwrap();
        }
    }
    let decoded = decode(&path);
    let errors = decoded.strings("/lookups", "error");
    assert_eq!(errors.len(), 4, "{errors:?}");
    assert!(errors[2].contains("extrapolate"), "{errors:?}");
    assert!(errors[0].is_empty() && errors[1].is_empty() && errors[3].is_empty());
    let _ = std::fs::remove_file(&path);
}

#[test]
fn the_size_cap_stops_the_file_and_counts_what_is_dropped() {
    let path = temp_path("capped.rrd");
    let cap = 200_000;
    let options = RecorderOptions {
        max_file_bytes: Some(cap),
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(&path, options).unwrap();
    let (tree, _) = faulty_robot(&recorder);
    let start = Instant::now();
    while recorder.stats().dropped_records == 0 && start.elapsed() < Duration::from_secs(60) {
        for k in 0..200 {
            recorder
                .lookup(
                    &tree,
                    "odom",
                    "camera_optical_frame",
                    Stamp::from_nanos((k % 4) * 100 * MS),
                )
                .unwrap();
        }
        recorder.flush().unwrap();
    }
    assert!(
        recorder.stats().dropped_records > 0,
        "the cap was never reached"
    );
    drop(recorder);
    let size = std::fs::metadata(&path).unwrap().len();
    // The cap is checked after each send, so it overshoots by at most one flush window.
    assert!(size < cap * 3, "file is {size} bytes for a cap of {cap}");
    let _ = std::fs::remove_file(&path);
}
