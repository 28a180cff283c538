//! The tree benchmark's lookup workload (5-edge chain, 1000 samples per edge, random times)
//! with no recorder, a disabled recorder, a memory sink and a file sink, in one run.
//! Audited lookups carry the full hop trace: every hop's samples, the probe point after
//! each hop, the residual against a nominal tree, and every check.
//!
//! `python3 benches/ratios.py` prints the overhead of the disabled recorder and the
//! audited lookups per second.
//!
//! The `attach` group measures the attach-once path on the same workload: a tree with
//! nothing attached, with a disabled recorder attached, with nothing attached while another
//! tree in the process has a listener, and with a file recorder attached (the caller's
//! cost of an audited plain `tree.lookup`); lookups and handle inserts.
//!
//! `FRAME_AUDIT_SUSTAINED_S=60 cargo bench --bench recorder` instead runs the sustained
//! test: 10 audited 5-edge lookups every millisecond (a 1 kHz loop) on a tree with a file
//! recorder attached, for that many seconds, and prints the rate reached, the drops and
//! the caller's added cost per audited lookup against bare lookups in the same loop.

mod common;

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::Workload;
use criterion::{BatchSize, Criterion, criterion_group};
use frame_audit::Stamp;
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::{FrameTree, LookupTime};

const QUERIES: usize = 4096;

/// The reference for the residual per hop: a second tree with the same data, as a
/// nominal tree that agrees with the one under test. Every hop gets a residual (zero), and
/// no check fires: the common case of an audited robot.
fn nominal_of(workload: &Workload) -> Arc<FrameTree> {
    Arc::new(workload.tree())
}

fn recorder_overhead(c: &mut Criterion) {
    let workload = Workload::chain("rec_", 5, 1000, 5);
    let tree = workload.tree();
    let (root, leaf) = (workload.edges[0].parent, workload.edges[4].child);
    let times: Vec<LookupTime> = workload
        .random_times(QUERIES, 7)
        .into_iter()
        .map(|t| LookupTime::At(Stamp::from_nanos(t)))
        .collect();
    let options = || RecorderOptions {
        nominal: Some(nominal_of(&workload)),
        ..RecorderOptions::default()
    };
    let mut group = c.benchmark_group("recorder");
    let mut i = 0usize;
    group.bench_function("no_recorder", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            black_box(tree.lookup(root, leaf, times[i]).unwrap())
        })
    });
    let disabled = Recorder::disabled();
    group.bench_function("disabled", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            black_box(disabled.lookup(&tree, root, leaf, times[i]).unwrap())
        })
    });
    let (memory, storage) = Recorder::in_memory(options()).unwrap();
    group.bench_function("memory", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            black_box(memory.lookup(&tree, root, leaf, times[i]).unwrap())
        })
    });
    let _ = memory.flush();
    eprintln!("memory sink: {:?}", memory.stats());
    drop(storage.take());
    let path = std::env::temp_dir().join("frame-audit-bench.rrd");
    let file = Recorder::to_file(&path, options()).unwrap();
    group.bench_function("file", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            black_box(file.lookup(&tree, root, leaf, times[i]).unwrap())
        })
    });
    group.finish();
    let _ = file.flush();
    eprintln!(
        "file sink: {:?}, {} bytes",
        file.stats(),
        std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0)
    );
    drop(file);
    let _ = std::fs::remove_file(&path);
}

fn attach_costs(c: &mut Criterion) {
    let workload = Workload::chain("att_", 5, 1000, 5);
    let tree = workload.tree();
    let (root, leaf) = (workload.edges[0].parent, workload.edges[4].child);
    let times: Vec<LookupTime> = workload
        .random_times(QUERIES, 7)
        .into_iter()
        .map(|t| LookupTime::At(Stamp::from_nanos(t)))
        .collect();
    let mut group = c.benchmark_group("attach");
    let mut i = 0usize;
    let mut lookups = |group: &mut criterion::BenchmarkGroup<'_, _>, name: &str| {
        group.bench_function(format!("lookup/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(tree.lookup(root, leaf, times[i]).unwrap())
            })
        });
        group.bench_function(format!("lookup_pose/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(tree.lookup_pose(root, leaf, times[i]).unwrap())
            })
        });
    };
    let inserts =
        |group: &mut criterion::BenchmarkGroup<'_, _>, name: &str, attach: &dyn Fn(&FrameTree)| {
            group.bench_function(format!("insert_5x1000/{name}"), |b| {
                b.iter_batched(
                    || {
                        let fresh = FrameTree::new();
                        attach(&fresh);
                        let handles = workload.handles(&fresh);
                        (fresh, handles)
                    },
                    |(fresh, handles)| {
                        for k in 0..1000 {
                            for (edge, handle) in workload.edges.iter().zip(&handles) {
                                fresh.insert(handle, &edge.sample(k)).unwrap();
                            }
                        }
                        fresh
                    },
                    BatchSize::LargeInput,
                )
            });
        };
    lookups(&mut group, "nothing_attached");
    inserts(&mut group, "nothing_attached", &|_| {});
    let disabled = Recorder::disabled();
    tree.attach(&disabled);
    lookups(&mut group, "disabled_attached");
    inserts(&mut group, "disabled_attached", &|t| t.attach(&disabled));
    // Another tree in the process has a listener: this one pays the slow check.
    let (elsewhere, _storage) = Recorder::in_memory(RecorderOptions::default()).unwrap();
    let other = FrameTree::new();
    other.attach(&elsewhere);
    lookups(&mut group, "listener_elsewhere");
    inserts(&mut group, "listener_elsewhere", &|_| {});
    drop(other);
    let path = std::env::temp_dir().join("frame-audit-bench-attach.rrd");
    let file = Recorder::to_file(
        &path,
        RecorderOptions {
            nominal: Some(nominal_of(&workload)),
            ..RecorderOptions::default()
        },
    )
    .unwrap();
    tree.attach(&file);
    group.bench_function("lookup/file_attached", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            black_box(tree.lookup(root, leaf, times[i]).unwrap())
        })
    });
    group.finish();
    tree.detach();
    let _ = file.flush();
    eprintln!("attached file sink: {:?}", file.stats());
    drop(file);
    let _ = std::fs::remove_file(&path);
}

/// 10 audited lookups every millisecond for `seconds`, on a tree with a file recorder
/// attached, beside 10 bare lookups on an identical tree with nothing attached.
fn sustained(seconds: u64) {
    let workload = Workload::chain("sus_", 5, 1000, 5);
    let audited = workload.tree();
    let bare = workload.tree();
    let (root, leaf) = (workload.edges[0].parent, workload.edges[4].child);
    let times: Vec<LookupTime> = workload
        .random_times(QUERIES, 7)
        .into_iter()
        .map(|t| LookupTime::At(Stamp::from_nanos(t)))
        .collect();
    let path = std::env::temp_dir().join("frame-audit-sustained.rrd");
    let recorder = Recorder::to_file(
        &path,
        RecorderOptions {
            nominal: Some(nominal_of(&workload)),
            ..RecorderOptions::default()
        },
    )
    .unwrap();
    audited.attach(&recorder);
    let (mut audited_ns, mut bare_ns, mut count, mut late_ticks) = (0u128, 0u128, 0u64, 0u64);
    let mut worst_audited_ns = 0u128;
    let start = Instant::now();
    let end = start + Duration::from_secs(seconds);
    let mut tick = start;
    let mut i = 0usize;
    while tick < end {
        for _ in 0..10 {
            i = (i + 1) % QUERIES;
            let t0 = Instant::now();
            black_box(audited.lookup(root, leaf, times[i]).unwrap());
            let t1 = Instant::now();
            black_box(bare.lookup(root, leaf, times[i]).unwrap());
            let t2 = Instant::now();
            let this = (t1 - t0).as_nanos();
            audited_ns += this;
            worst_audited_ns = worst_audited_ns.max(this);
            bare_ns += (t2 - t1).as_nanos();
            count += 1;
        }
        tick += Duration::from_millis(1);
        let now = Instant::now();
        if now < tick {
            std::thread::sleep(tick - now);
        } else {
            late_ticks += 1;
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let flush_started = Instant::now();
    let flushed = recorder.flush();
    let stats = recorder.stats();
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let (audited_mean, bare_mean) = (
        audited_ns as f64 / count as f64,
        bare_ns as f64 / count as f64,
    );
    println!(
        "sustained: {count} audited 5-edge lookups in {elapsed:.1} s = {:.0} lookups/s",
        count as f64 / elapsed
    );
    println!(
        "sustained: ticks that ran late: {late_ticks} of {}",
        seconds * 1000
    );
    println!(
        "sustained: caller cost per audited lookup {audited_mean:.0} ns (worst {worst_audited_ns} ns), bare lookup {bare_mean:.0} ns, added {:.0} ns",
        audited_mean - bare_mean
    );
    println!(
        "sustained: written {} records, dropped {} records ({} rows), sink error {:?}; final flush {:?} in {:.1} s; file {} bytes",
        stats.written_records,
        stats.dropped_records,
        stats.dropped_rows,
        stats.sink_error,
        flushed,
        flush_started.elapsed().as_secs_f64(),
        bytes
    );
    audited.detach();
    drop(recorder);
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, recorder_overhead, attach_costs);

fn main() {
    if let Some(seconds) = std::env::var("FRAME_AUDIT_SUSTAINED_S")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        sustained(seconds);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
