//! Instrumenting a program that was not written for it: the program below uses only
//! `FrameTree` calls, `Transform` methods and check functions; one added line
//! (`tree.attach(&recorder)`, or `observe::with_default`) records all of it. Checked with
//! Rerun's own decoder; results compared with recording on, off and detached.
#![cfg(feature = "rerun")]

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use frame_audit::check::{self, Tolerances};
use frame_audit::observe::{self, EventLevel};
use frame_audit::record::{self, Recorder, RecorderOptions};
use frame_audit::tree::{EdgeSample, EdgeSpec, FrameTree, LookupTime, TreeConfig};
use frame_audit::{LengthUnit, Stamp, Transform};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

fn temp_path(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!(
        "frame-audit-instr-{}-{n}-{name}",
        std::process::id()
    ))
}

fn decode(path: &Path) -> Vec<Chunk> {
    let file = BufReader::new(File::open(path).unwrap());
    DecoderApp::decode_eager(file)
        .unwrap()
        .filter_map(|message| match message.unwrap() {
            LogMsg::ArrowMsg(store_id, arrow) if !store_id.is_blueprint() => {
                Some(Chunk::from_arrow_msg(&arrow).unwrap())
            }
            _ => None,
        })
        .collect()
}

/// One observed call as the `calls` table holds it, in recording order.
#[derive(Debug, Clone, PartialEq)]
struct Call {
    seq: i64,
    step: i64,
    call: String,
    parent: String,
    child: String,
    unit: String,
    stamp_ns: i64,
    outcome: String,
    waited_ns: i64,
}

fn column_strings(chunk: &Chunk, component: &'static str) -> Vec<String> {
    chunk
        .iter_slices::<String>(component.into())
        .flat_map(|s| s.iter().map(|v| v.as_str().to_owned()).collect::<Vec<_>>())
        .collect()
}

fn column_i64s(chunk: &Chunk, component: &'static str) -> Vec<i64> {
    chunk
        .iter_slices::<i64>(component.into())
        .flat_map(|s| s.to_vec())
        .collect()
}

fn calls(chunks: &[Chunk]) -> Vec<Call> {
    let entity = rerun::EntityPath::from("calls");
    let mut calls: Vec<Call> = chunks
        .iter()
        .filter(|c| c.entity_path() == &entity)
        .flat_map(|c| {
            let steps: Vec<i64> = c
                .iter_component_indices("step".into(), "call".into())
                .map(|(t, _)| t.as_i64())
                .collect();
            let (call, parent, child, unit, outcome) = (
                column_strings(c, "call"),
                column_strings(c, "parent"),
                column_strings(c, "child"),
                column_strings(c, "unit"),
                column_strings(c, "outcome"),
            );
            // A call's stamp is its row's time on the stamp timeline.
            let stamp: Vec<i64> = c
                .iter_component_indices("stamp".into(), "call".into())
                .map(|(t, _)| t.as_i64())
                .collect();
            let (waited, seq) = (column_i64s(c, "waited_ns"), column_i64s(c, "seq"));
            (0..call.len())
                .map(|i| Call {
                    seq: seq[i],
                    step: steps[i],
                    call: call[i].clone(),
                    parent: parent[i].clone(),
                    child: child[i].clone(),
                    unit: unit[i].clone(),
                    stamp_ns: stamp[i],
                    outcome: outcome[i].clone(),
                    waited_ns: waited[i],
                })
                .collect::<Vec<_>>()
        })
        .collect();
    // Rerun keeps rows in time order; `seq` is the order of the calls.
    calls.sort_by_key(|c| c.seq);
    calls
}

fn strings(chunks: &[Chunk], path: &str, component: &'static str) -> Vec<String> {
    let entity = rerun::EntityPath::from(path);
    chunks
        .iter()
        .filter(|c| c.entity_path() == &entity)
        .flat_map(|c| column_strings(c, component))
        .collect()
}

const MS: i64 = 1_000_000;

fn at_ms(ms: i64) -> Stamp {
    Stamp::from_nanos(ms * MS)
}

fn odom(k: i64) -> Transform {
    Transform::builder("odom", "base_link")
        .rpy(0.0, 0.0, 0.1 * k as f64)
        .translation_m([0.1 * k as f64, 0.0, 0.0])
        .stamp(at_ms(k * 100))
        .authority("wheel_odometry")
        .build()
        .unwrap()
}

/// The program under audit: ordinary tf-style code, every call's result kept as text (an
/// exact record: `Debug` of an f64 round-trips).
fn program(tree: &FrameTree) -> Vec<String> {
    let mut out = Vec::new();
    let mut keep = |what: &str, result: String| out.push(format!("{what}: {result}"));
    let mount = Transform::builder("base_link", "camera_link")
        .rpy(0.0, 0.3, 0.0)
        .translation([120.0, 0.0, 300.0], LengthUnit::Millimeter)
        .authority("robot.urdf")
        .build()
        .unwrap();
    keep("static", format!("{:?}", tree.set_static_transform(&mount)));
    for k in 0..5 {
        keep("odom", format!("{:?}", tree.set_transform(&odom(k))));
    }
    // Refused: base_link already has odom as its parent.
    let other_parent = Transform::builder("map", "base_link")
        .stamp(at_ms(100))
        .build()
        .unwrap();
    keep(
        "refused",
        format!("{:?}", tree.set_transform(&other_parent)),
    );
    // A publisher with a handle: one sample, then a batch with a NaN in it.
    let handle = tree
        .edge_handle(
            "camera_link",
            "imu",
            EdgeSpec {
                unit: LengthUnit::Centimeter,
                ..EdgeSpec::default()
            },
        )
        .unwrap();
    let sample = |ms: i64, x: f64| EdgeSample {
        stamp: at_ms(ms),
        rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        translation: [x, 0.0, 2.0],
    };
    keep(
        "insert",
        format!("{:?}", tree.insert(&handle, &sample(0, 1.0))),
    );
    keep(
        "batch",
        format!(
            "{:?}",
            tree.insert_batch(&handle, &[sample(100, 2.0), sample(200, f64::NAN)])
        ),
    );
    keep(
        "reparent",
        format!(
            "{:?}",
            tree.reparent(
                &Transform::builder("base_link", "imu")
                    .translation_m([0.0, 0.0, 0.1])
                    .stamp(at_ms(300))
                    .build()
                    .unwrap()
            )
        ),
    );
    keep(
        "lookup",
        format!("{:?}", tree.lookup("odom", "camera_link", at_ms(150))),
    );
    keep(
        "lookup failed",
        format!("{:?}", tree.lookup("odom", "camera_link", at_ms(9000))),
    );
    let (odom_id, camera_id) = (
        frame_audit::FrameId::new("odom").unwrap(),
        frame_audit::FrameId::new("camera_link").unwrap(),
    );
    keep(
        "pose",
        format!(
            "{:?}",
            tree.lookup_pose(odom_id, camera_id, LookupTime::Latest)
        ),
    );
    keep(
        "traced",
        format!(
            "{:?}",
            tree.lookup_traced("camera_link", "odom", at_ms(250))
                .map(|t| t.transform)
        ),
    );
    keep(
        "time travel",
        format!(
            "{:?}",
            tree.lookup_at_times("camera_link", at_ms(400), "camera_link", at_ms(100), "odom")
        ),
    );
    keep(
        "wait",
        format!(
            "{:?}",
            tree.lookup_wait("odom", "base_link", at_ms(1000), Duration::from_millis(20))
                .map_err(|e| matches!(e, frame_audit::tree::TreeError::Timeout { .. }))
        ),
    );
    keep(
        "can",
        format!(
            "{:?}",
            tree.can_transform("odom", "camera_link", at_ms(200))
        ),
    );
    keep(
        "cannot",
        format!("{:?}", tree.can_transform("odom", "nowhere", at_ms(200))),
    );
    tree.clear();
    keep(
        "after clear",
        format!("{:?}", tree.lookup("odom", "base_link", LookupTime::Latest)),
    );
    keep(
        "static after clear",
        format!(
            "{:?}",
            tree.lookup("base_link", "camera_link", LookupTime::Latest)
        ),
    );
    out
}

#[test]
fn one_attach_line_records_every_call_with_its_frames_unit_stamp_and_outcome() {
    let path = temp_path("every-call.rrd");
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let tree = FrameTree::new();
        tree.attach(&recorder); // the one added line
        program(&tree);
        recorder.flush().unwrap();
        assert_eq!(recorder.stats().dropped_records, 0);
    }
    let chunks = decode(&path);
    let calls = calls(&chunks);
    let names: Vec<&str> = calls.iter().map(|c| c.call.as_str()).collect();
    assert_eq!(
        names,
        [
            "set_static_transform",
            "set_transform",
            "set_transform",
            "set_transform",
            "set_transform",
            "set_transform",
            "set_transform", // the refused one
            "insert",
            "insert_batch",
            "insert_batch",
            "reparent",
            "lookup",
            "lookup", // the failed one
            "lookup_pose",
            "lookup_traced",
            "lookup_at_times",
            "lookup_wait",
            "can_transform",
            "can_transform",
            "clear",
            "lookup",
            "lookup",
        ],
        "{calls:#?}"
    );
    let find = |i: usize| &calls[i];
    // The static mount: parent, child, declared unit, stamp, outcome.
    assert_eq!(
        (find(0).parent.as_str(), find(0).child.as_str()),
        ("base_link", "camera_link")
    );
    assert_eq!(
        (find(0).unit.as_str(), find(0).outcome.as_str()),
        ("mm", "ok")
    );
    assert_eq!(find(3).stamp_ns, 200 * MS);
    // The refused insert names the reason.
    let refused = find(6);
    assert_eq!(
        (refused.parent.as_str(), refused.child.as_str()),
        ("map", "base_link")
    );
    assert!(refused.outcome.contains("odom"), "{refused:?}");
    // The handle inserts carry the edge's declared unit; the NaN sample is refused.
    assert_eq!(
        (find(7).unit.as_str(), find(7).outcome.as_str()),
        ("cm", "ok")
    );
    assert_eq!(find(8).outcome, "ok");
    assert!(
        find(9).outcome.contains("non-finite translation"),
        "{:?}",
        find(9)
    );
    assert_eq!(find(9).stamp_ns, 200 * MS);
    // Lookups: target as parent, source as child, the query stamp, the outcome.
    let ok = find(11);
    assert_eq!(
        (ok.parent.as_str(), ok.child.as_str(), ok.stamp_ns),
        ("odom", "camera_link", 150 * MS)
    );
    assert_eq!((ok.unit.as_str(), ok.outcome.as_str()), ("m", "ok"));
    let failed = find(12);
    assert_eq!(failed.stamp_ns, 9000 * MS);
    assert!(failed.outcome.contains("extrapolat"), "{failed:?}");
    // lookup_wait timed out after about 20 ms, and says how long it waited.
    let wait = find(16);
    assert!(wait.outcome.starts_with("gave up after"), "{wait:?}");
    assert!(
        wait.waited_ns >= 20 * MS && wait.waited_ns < 2_000 * MS,
        "{wait:?}"
    );
    assert_eq!(find(11).waited_ns, -1);
    assert_eq!(find(17).outcome, "ok");
    assert!(find(18).outcome.contains("nowhere"), "{:?}", find(18));
    // odom -> base_link's 5 samples and base_link -> imu's one (it was reparented).
    assert!(
        find(19)
            .outcome
            .contains("dropped 6 samples of 2 dynamic edges, kept 1 static"),
        "{:?}",
        find(19)
    );
    assert!(find(20).outcome.contains("has no data"), "{:?}", find(20));
    assert_eq!(find(21).outcome, "ok");

    // The hop trace of the lookups, with each hop's edge, unit and stamp.
    let orders = strings(&chunks, "/lookup/hops", "order");
    assert!(
        orders
            .windows(2)
            .any(|w| w == ["base_link_from_camera_link", "odom_from_base_link"]),
        "{orders:?}"
    );
    let hop_units = strings(&chunks, "/lookup/hops", "unit");
    assert!(hop_units.iter().any(|u| u == "mm"), "{hop_units:?}");
    // The failed lookup and the refused insert are findings at error level; a
    // can_transform that answers false is not.
    let findings = strings(&chunks, "/findings", "TextLog:text");
    assert!(
        findings
            .iter()
            .any(|t| t.contains("refused set_transform map -> base_link")),
        "{findings:?}"
    );
    assert!(
        findings
            .iter()
            .any(|t| t.contains("lookup odom <- camera_link") && t.contains("failed")),
        "{findings:?}"
    );
    assert!(
        !findings.iter().any(|t| t.contains("can_transform")),
        "{findings:?}"
    );
    // Accepted inserts are edges in the 3D view, with their metadata.
    assert_eq!(
        strings(&chunks, "/tree/imu", "unit")
            .first()
            .map(String::as_str),
        Some("cm")
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn results_are_identical_recording_on_off_and_detached() {
    let path = temp_path("same.rrd");
    let recorded = {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let tree = FrameTree::new();
        tree.attach(&recorder);
        program(&tree)
    };
    let plain = program(&FrameTree::new());
    let detached = {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let tree = FrameTree::new();
        tree.attach(&recorder);
        assert!(tree.is_attached());
        assert!(tree.detach().is_some());
        assert!(!tree.is_attached());
        program(&tree)
    };
    let disabled_stream = {
        let rec = rerun::RecordingStreamBuilder::new("frame_audit_test")
            .enabled(false)
            .buffered()
            .unwrap();
        let recorder = Recorder::from_stream(rec, RecorderOptions::default());
        assert!(!recorder.is_enabled());
        let tree = FrameTree::new();
        tree.attach(&recorder);
        assert!(!tree.is_attached(), "a disabled recorder costs nothing");
        program(&tree)
    };
    assert_eq!(recorded.len(), 20);
    assert_eq!(recorded, plain);
    assert_eq!(detached, plain);
    assert_eq!(disabled_stream, plain);
    let _ = std::fs::remove_file(&path);
}

/// The child half of the RERUN=off test. Does nothing outside a child process.
#[test]
fn rerun_off_child_prints_its_results() {
    if std::env::var("FRAME_AUDIT_TEST_CHILD").is_err() {
        return;
    }
    let path = std::env::var("CHILD_RRD").unwrap();
    let recorder = Recorder::to_file(&path, strict_options()).unwrap();
    let tree = FrameTree::new();
    tree.attach(&recorder);
    let mut lines = program(&tree);
    lines.push(format!("{:?}", audited_findings(&recorder)));
    println!("enabled={}", recorder.is_enabled());
    for line in lines {
        println!("RESULT {line}");
    }
}

/// Tolerances tight enough that the audit finds something only with these options.
fn strict_options() -> RecorderOptions {
    RecorderOptions {
        tolerances: Tolerances {
            robot_extent_m: 0.05,
            ..Tolerances::default()
        },
        ..RecorderOptions::default()
    }
}

fn audited_findings(recorder: &Recorder) -> Vec<String> {
    let chain = [Transform::builder("base_link", "camera_link")
        .translation_m([0.3, 0.0, 0.2])
        .build()
        .unwrap()];
    let mut findings: Vec<String> = recorder
        .audit_chain(&chain, None, None)
        .unwrap()
        .iter()
        .map(|f| format!("{:?}", f.check))
        .collect();
    findings.extend(
        recorder
            .check(&chain[0])
            .iter()
            .map(|f| format!("{:?}", f.check)),
    );
    findings
}

#[test]
fn rerun_off_keeps_the_options_and_the_results() {
    let run = |env: &[(&str, &str)]| {
        let path = temp_path("child.rrd");
        let mut command = std::process::Command::new(std::env::current_exe().unwrap());
        command.args([
            "rerun_off_child_prints_its_results",
            "--exact",
            "--nocapture",
            "--test-threads=1",
        ]);
        command.env("FRAME_AUDIT_TEST_CHILD", "1");
        command.env("CHILD_RRD", &path);
        for (k, v) in env {
            command.env(k, v);
        }
        let output = command.output().unwrap();
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        let results: Vec<String> = stdout
            .lines()
            .filter_map(|l| l.strip_prefix("RESULT ").map(str::to_owned))
            .collect();
        let existed = path.exists();
        let _ = std::fs::remove_file(&path);
        (stdout.contains("enabled=true"), existed, results)
    };
    let (on_enabled, on_file, on) = run(&[]);
    let (off_enabled, off_file, off) = run(&[("RERUN", "off")]);
    assert!(on_enabled && on_file);
    assert!(!off_enabled && !off_file, "RERUN=off records nothing");
    assert_eq!(on.len(), 21);
    // The strict tolerances flag the mount as an implausible unit, with recording on and
    // off alike (recording off used to fall back to the default tolerances).
    assert!(on.last().unwrap().contains("UnitPlausibility"), "{on:?}");
    assert_eq!(on, off);
}

#[test]
fn lookups_from_several_threads_are_all_recorded_or_counted() {
    let path = temp_path("threads.rrd");
    const THREADS: usize = 4;
    const PER_THREAD: usize = 500;
    let (written, dropped) = {
        let recorder = Recorder::to_file(
            &path,
            RecorderOptions {
                // Small enough that a busy machine may drop: every drop must be counted.
                queue_capacity: 256,
                ..RecorderOptions::default()
            },
        )
        .unwrap();
        let tree = Arc::new(FrameTree::with_config(TreeConfig::default()));
        tree.attach(&recorder);
        for k in 0..5 {
            tree.set_transform(&odom(k)).unwrap();
        }
        let answers: Vec<_> = (0..THREADS)
            .map(|thread| {
                let tree = Arc::clone(&tree);
                std::thread::spawn(move || {
                    (0..PER_THREAD)
                        .map(|i| {
                            let at = at_ms(((thread * PER_THREAD + i) % 400) as i64);
                            tree.lookup("odom", "base_link", at).unwrap()
                        })
                        .count()
                })
            })
            .collect();
        let looked_up: usize = answers.into_iter().map(|h| h.join().unwrap()).sum();
        assert_eq!(looked_up, THREADS * PER_THREAD);
        recorder.flush().unwrap();
        let stats = recorder.stats();
        (stats.written_records, stats.dropped_records)
    };
    let total = (5 + THREADS * PER_THREAD) as u64;
    assert_eq!(written + dropped, total, "every record written or counted");
    let calls = calls(&decode(&path));
    assert_eq!(
        calls.len() as u64,
        written,
        "the file holds what was written"
    );
    // Each recorded lookup has its own place on the step timeline.
    let mut steps: Vec<i64> = calls
        .iter()
        .filter(|c| c.call == "lookup")
        .map(|c| c.step)
        .collect();
    let lookups = steps.len();
    assert!(lookups > 0);
    steps.dedup();
    assert_eq!(steps.len(), lookups);
    let _ = std::fs::remove_file(&path);
}

#[test]
fn compositions_and_checks_in_user_code_are_recorded_once_each() {
    let path = temp_path("compose.rrd");
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let a_from_b = Transform::builder("a", "b")
            .translation_m([1.0, 0.0, 0.0])
            .build()
            .unwrap();
        let b_from_c = Transform::builder("b", "c")
            .rpy(0.0, 0.0, 0.5)
            .build()
            .unwrap();
        let tree = FrameTree::new(); // a library's tree: nothing attached
        observe::with_default(&recorder, || {
            let a_from_c = a_from_b.compose(&b_from_c).unwrap();
            a_from_c.inverse().unwrap();
            assert!(b_from_c.compose(&a_from_b).is_err());
            check::determinant(&a_from_b, &Tolerances::default());
            // audit_chain composes and runs eight checks per edge inside: one report.
            check::audit_chain(
                &[a_from_b.clone(), b_from_c.clone()],
                None,
                &Tolerances::default(),
            )
            .unwrap();
            // The tree's own rigidity checks on insert are not reported; the insert is.
            tree.set_static_transform(&a_from_b).unwrap();
        });
        // Outside the scope nothing is heard.
        a_from_b.compose(&b_from_c).unwrap();
        tree.set_static_transform(&b_from_c).unwrap();
        recorder
            .log_target("goal", "a", [1.0, 0.0, 0.0], at_ms(0))
            .unwrap();
        recorder
            .log_observed("reached", "a", [1.0, 0.2, 0.0], at_ms(0))
            .unwrap();
        recorder.log_event(EventLevel::Warn, "reach missed by 0.2 m", at_ms(0));
        let extra = check::audit_transform(
            &Transform::builder("base_link", "camera_link")
                .translation_m([120.0, 0.0, 0.0])
                .build()
                .unwrap(),
            &Tolerances::default(),
        );
        assert!(!extra.is_empty());
        recorder.log_findings(&extra);
        if let Some(stream) = recorder.recording_stream() {
            stream
                .log("program/extra", &rerun::Scalars::single(1.0))
                .unwrap();
        }
        recorder.flush().unwrap();
    }
    let chunks = decode(&path);
    let names: Vec<String> = calls(&chunks).into_iter().map(|c| c.call).collect();
    assert_eq!(
        names,
        [
            "compose",
            "inverse",
            "compose",
            "determinant",
            "audit_chain",
            "set_static_transform"
        ]
    );
    let events = strings(&chunks, "/findings/program", "TextLog:text");
    assert_eq!(events, ["reach missed by 0.2 m"]);
    // Each point's label hangs from a second, unlabelled anchor of its row.
    assert_eq!(
        strings(&chunks, "/program/target", "Points3D:labels"),
        ["", "goal"]
    );
    assert_eq!(
        strings(&chunks, "/program/observed", "Points3D:labels"),
        ["", "reached"]
    );
    let checks = strings(&chunks, "/findings/table", "check");
    assert!(
        checks.iter().any(|c| c == "unit_plausibility"),
        "{checks:?}"
    );
    assert!(
        chunks
            .iter()
            .any(|c| c.entity_path() == &rerun::EntityPath::from("program/extra"))
    );
    let _ = std::fs::remove_file(&path);
}

/// The child half of the set_global test (process-wide, so in its own process). Does
/// nothing outside a child process.
#[test]
fn set_global_child_records_a_library_tree() {
    if std::env::var("FRAME_AUDIT_TEST_CHILD").is_err() {
        return;
    }
    let path = std::env::var("CHILD_RRD").unwrap();
    let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
    observe::set_global(&recorder).unwrap();
    let again = Recorder::to_file(format!("{path}.second"), RecorderOptions::default()).unwrap();
    assert!(matches!(
        observe::set_global(&again),
        Err(observe::GlobalAlreadySet)
    ));
    assert!(record::global().is_enabled());
    // A library's tree and its compositions, on another thread: nothing passed around.
    std::thread::spawn(|| {
        let tree = FrameTree::new();
        tree.set_transform(&odom(1)).unwrap();
        tree.lookup("odom", "base_link", at_ms(100)).unwrap();
        odom(1).inverse().unwrap();
    })
    .join()
    .unwrap();
    record::global().flush().unwrap();
    println!("child done");
}

#[test]
fn set_global_records_code_that_never_sees_the_recorder() {
    let path = temp_path("global.rrd");
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "set_global_child_records_a_library_tree",
            "--exact",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("FRAME_AUDIT_TEST_CHILD", "1")
        .env("CHILD_RRD", &path)
        .output()
        .unwrap();
    assert!(
        output.status.success() && String::from_utf8_lossy(&output.stdout).contains("child done"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let names: Vec<String> = calls(&decode(&path)).into_iter().map(|c| c.call).collect();
    assert_eq!(names, ["set_transform", "lookup", "inverse"]);
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_file(format!("{}.second", path.display()));
}

#[test]
fn a_latest_lookup_is_checked_against_the_newest_stamp_the_program_used() {
    let path = temp_path("stale.rrd");
    {
        let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
        let tree = FrameTree::new();
        tree.attach(&recorder);
        // Healthy: odometry keeps up; a latest lookup after each sample is fresh.
        for k in 0..5 {
            tree.set_transform(&odom(k)).unwrap();
            tree.lookup("odom", "base_link", LookupTime::Latest)
                .unwrap();
        }
        recorder.flush().unwrap();
        assert!(
            strings(&decode(&path), "/findings/table", "check").is_empty(),
            "no finding while odometry is fresh"
        );
        // Odometry stopped at 0.4 s; the program works on an image stamped 3 s.
        recorder.log_event(EventLevel::Info, "image", at_ms(3000));
        tree.lookup("odom", "base_link", LookupTime::Latest)
            .unwrap();
        recorder.flush().unwrap();
    }
    let checks = strings(&decode(&path), "/findings/table", "check");
    assert_eq!(checks, ["stamp_age"]);
    let _ = std::fs::remove_file(&path);
}

fn positions(chunks: &[Chunk], path: &str) -> Vec<[f32; 3]> {
    let entity = rerun::EntityPath::from(path);
    chunks
        .iter()
        .filter(|c| c.entity_path() == &entity)
        .flat_map(|c| {
            c.iter_slices::<[f32; 3]>("Points3D:positions".into())
                .flat_map(|s| s.to_vec())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn program_labels_sit_above_their_points_and_merge_where_the_points_meet() {
    let path = temp_path("program-labels.rrd");
    {
        let options = RecorderOptions {
            world_frame: Some(frame_audit::FrameId::new("odom").unwrap()),
            ..RecorderOptions::default()
        };
        let recorder = Recorder::to_file(&path, options).unwrap();
        // A miss: two labels, each lifted above its point in the scene's z.
        recorder
            .log_target("goal", "odom", [1.0, 0.0, 0.0], at_ms(0))
            .unwrap();
        recorder
            .log_observed("reached", "odom", [1.0, 0.2, 0.0], at_ms(0))
            .unwrap();
        // A hit (1 mm apart): one label names both; the target is written again without.
        recorder
            .log_target("goal", "odom", [2.0, 0.0, 0.0], at_ms(100))
            .unwrap();
        recorder
            .log_observed("reached", "odom", [2.0, 0.001, 0.0], at_ms(100))
            .unwrap();
        // Outside the scene's frame, up is unknown: the label stays at the point.
        recorder
            .log_target("goal", "camera_optical_frame", [0.0, 0.0, 1.0], at_ms(200))
            .unwrap();
        recorder.flush().unwrap();
    }
    let chunks = decode(&path);
    let labelled = |entity: &str| -> Vec<String> {
        strings(&chunks, entity, "Points3D:labels")
            .into_iter()
            .filter(|l| !l.is_empty())
            .collect()
    };
    assert_eq!(labelled("/program/target"), ["goal", "goal", "goal"]);
    assert_eq!(labelled("/program/observed"), ["reached", "goal = reached"]);
    let target = positions(&chunks, "/program/target");
    // Rows: the miss, the hit, the hit again unlabelled, the optical one; two points each.
    assert_eq!(target.len(), 8, "{target:?}");
    assert_eq!(target[0], [1.0, 0.0, 0.0]);
    assert_eq!(target[1], [1.0, 0.0, 0.25]);
    assert_eq!(target[4], target[2]);
    assert_eq!(target[6], [0.0, 0.0, 1.0]);
    assert_eq!(target[7], target[6]);
    let target_labels = strings(&chunks, "/program/target", "Points3D:labels");
    assert_eq!(target_labels[5], "", "{target_labels:?}");
    let _ = std::fs::remove_file(&path);
}

/// The promise of a recording: under a publisher thread inserting at 2 kHz, every lookup
/// the recording (and its evidence record) holds is the answer the program got. Before the
/// traced walk, an attached lookup answered from one read of the tree and recorded the hops
/// of a second one, so an insert in between made them differ.
#[test]
fn under_a_2_khz_publisher_every_recorded_lookup_is_the_answer_the_program_got() {
    const LOOKUPS: usize = 3000;
    let path = temp_path("concurrent.rrd");
    let options = RecorderOptions {
        queue_capacity: 1 << 16,
        ..RecorderOptions::default()
    };
    let recorder = Recorder::to_file(&path, options).unwrap();
    let tree = Arc::new(FrameTree::new());
    tree.attach(&recorder);
    tree.set_static_transform(
        &Transform::builder("base_link", "camera_link")
            .translation_m([0.2, 0.0, 0.5])
            .build()
            .unwrap(),
    )
    .unwrap();
    // Each sample moves the base 1 mm and turns it 1 mrad: any two answers differ.
    let sample = |k: i64| {
        Transform::builder("odom", "base_link")
            .rpy(0.0, 0.0, 1e-3 * k as f64)
            .translation_m([1e-3 * k as f64, 0.0, 0.0])
            .stamp(Stamp::from_nanos(k * 500_000))
            .build()
            .unwrap()
    };
    tree.set_transform(&sample(0)).unwrap();
    let running = Arc::new(std::sync::atomic::AtomicBool::new(true));
    let publisher = {
        let (tree, running) = (Arc::clone(&tree), Arc::clone(&running));
        std::thread::spawn(move || {
            let started = std::time::Instant::now();
            let mut k = 1;
            while running.load(Ordering::Relaxed) {
                tree.set_transform(&sample(k)).unwrap();
                k += 1;
                // 2 kHz, catching up when the thread was descheduled.
                let due = Duration::from_micros(500 * k as u64);
                if let Some(wait) = due.checked_sub(started.elapsed()) {
                    std::thread::sleep(wait);
                }
            }
            k
        })
    };
    let mut answers = Vec::with_capacity(LOOKUPS);
    for i in 0..LOOKUPS {
        answers.push(
            tree.lookup("odom", "camera_link", LookupTime::Latest)
                .unwrap(),
        );
        if i % 4 == 0 {
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    running.store(false, Ordering::Relaxed);
    let published = publisher.join().unwrap();
    assert!(published > 200, "the publisher ran: {published} samples");
    recorder.close().unwrap();
    assert_eq!(recorder.stats().dropped_records, 0);

    let evidence = frame_audit::inspect::read_evidence(&path).unwrap();
    let recorded: Vec<_> = evidence
        .lookups
        .iter()
        .filter(|l| l.query.target == "odom" && l.query.source == "camera_link")
        .collect();
    assert_eq!(recorded.len(), LOOKUPS);
    let mut moved_between_lookups = 0;
    for (i, (answer, lookup)) in answers.iter().zip(&recorded).enumerate() {
        let output = lookup
            .output
            .as_ref()
            .expect("an answered lookup has its output");
        let origin = answer.apply_point([0.0; 3]);
        assert_eq!(
            output.transform.translation_m, origin,
            "lookup {i}: the recording says {:?}, the program got {origin:?}",
            output.transform.translation_m
        );
        // The hop the answer used is the sample at the answer's stamp.
        let odom_hop = lookup
            .edges
            .iter()
            .find(|e| e.child == "base_link")
            .expect("the odom hop");
        let expected = sample(answer.stamp().nanos() / 500_000);
        assert_eq!(
            odom_hop.parent_from_child.translation_m,
            expected.apply_point([0.0; 3]),
            "lookup {i}"
        );
        if i > 0 && answers[i - 1].stamp() != answer.stamp() {
            moved_between_lookups += 1;
        }
    }
    // The publisher really did change the tree under the loop, many times.
    assert!(moved_between_lookups > 100, "{moved_between_lookups}");
    let _ = std::fs::remove_file(&path);
}

/// The child half of the process-default completeness test: `observe::set_global` and the
/// guard, as the docs say, or (`GUARD=none`) only the exit hook. Does nothing outside a
/// child process.
#[test]
fn process_default_child_records_and_exits() {
    if std::env::var("FRAME_AUDIT_TEST_CHILD").is_err() {
        return;
    }
    let path = std::env::var("CHILD_RRD").unwrap();
    observe::set_global(&Recorder::to_file(&path, RecorderOptions::default()).unwrap()).unwrap();
    let _finish = (std::env::var("GUARD").as_deref() != Ok("none")).then(record::flush_on_exit);
    let tree = FrameTree::new();
    tree.set_transform(&odom(1)).unwrap();
    tree.lookup("odom", "base_link", at_ms(100)).unwrap();
    println!("child done");
}

#[test]
fn a_recording_through_the_process_default_is_a_complete_file() {
    for guard in ["guard", "none"] {
        let path = temp_path(&format!("default-{guard}.rrd"));
        let output = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "process_default_child_records_and_exits",
                "--exact",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("FRAME_AUDIT_TEST_CHILD", "1")
            .env("CHILD_RRD", &path)
            .env("GUARD", guard)
            .output()
            .unwrap();
        assert!(
            output.status.success()
                && String::from_utf8_lossy(&output.stdout).contains("child done"),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let recording = frame_audit::inspect::read_recording(&path).unwrap();
        assert!(
            recording.truncation.is_none(),
            "{guard}: {:?}",
            recording.truncation
        );
        let evidence = frame_audit::inspect::read_evidence(&path).unwrap();
        assert_eq!(evidence.lookups.len(), 1, "{guard}");
        let _ = std::fs::remove_file(&path);
    }
}
