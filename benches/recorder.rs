//! The tree benchmark's lookup workload (5-edge chain, 1000 samples per edge, random times)
//! with no recorder, a disabled recorder, a memory sink and a file sink, in one run.
//! Audited lookups carry the full hop trace: every hop's samples, the probe point after
//! each hop, the residual against a nominal tree, and every check.
//!
//! `python3 benches/ratios.py` prints the overhead of the disabled recorder and the
//! audited lookups per second.

mod common;

use std::hint::black_box;
use std::sync::Arc;

use common::Workload;
use criterion::{Criterion, criterion_group, criterion_main};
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

criterion_group!(benches, recorder_overhead);
criterion_main!(benches);
