//! Tree benchmarks against their floors, measured in the same run:
//! - random-time chain lookups (2, 5, 10, 20 edges, 1000 samples per edge) against the
//!   interpolation floor;
//! - latest-time chain lookups against the composition floor;
//! - inserting every sample into an empty tree, by name and by edge handle;
//! - a wide tree of 200 frames, random pairs at random times, against its floor.
//!
//! `python3 benches/ratios.py` prints the ratios from the saved estimates.

mod common;

use std::hint::black_box;

use common::{FloorCase, Workload, composition_floor, frame, interpolation_floor};
use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use frame_audit::tree::{EdgeSpec, FrameTree, LookupTime};
use frame_audit::{Stamp, Transform};

const CHAINS: [usize; 4] = [2, 5, 10, 20];
const SAMPLES: usize = 1000;
const QUERIES: usize = 4096;

fn chain_lookups(c: &mut Criterion) {
    let mut random = c.benchmark_group("lookup_random");
    for n in CHAINS {
        let workload = Workload::chain(&format!("r{n}_"), n, SAMPLES, n as u64);
        let tree = workload.tree();
        let (root, leaf) = (workload.edges[0].parent, workload.edges[n - 1].child);
        let times = workload.random_times(QUERIES, 7);
        let cases: Vec<FloorCase> = times
            .iter()
            .map(|&t| FloorCase::new(&workload, root, leaf, t))
            .collect();
        let mut i = 0usize;
        random.bench_function(BenchmarkId::new("lookup", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup(root, leaf, Stamp::from_nanos(times[i]))
                        .unwrap(),
                )
            })
        });
        random.bench_function(BenchmarkId::new("lookup_pose", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup_pose(root, leaf, LookupTime::At(Stamp::from_nanos(times[i])))
                        .unwrap(),
                )
            })
        });
        random.bench_function(BenchmarkId::new("interpolation_floor", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(interpolation_floor(black_box(&cases[i])))
            })
        });
    }
    random.finish();

    let mut latest = c.benchmark_group("lookup_latest");
    for n in CHAINS {
        let workload = Workload::chain(&format!("l{n}_"), n, SAMPLES, 100 + n as u64);
        let tree = workload.tree();
        let (root, leaf) = (workload.edges[0].parent, workload.edges[n - 1].child);
        // Source side first, as the walk composes them.
        let newest: Vec<_> = workload
            .edges
            .iter()
            .rev()
            .map(|e| *e.poses.last().unwrap())
            .collect();
        latest.bench_function(BenchmarkId::new("lookup", n), |b| {
            b.iter(|| black_box(tree.lookup(root, leaf, LookupTime::Latest).unwrap()))
        });
        latest.bench_function(BenchmarkId::new("lookup_pose", n), |b| {
            b.iter(|| black_box(tree.lookup_pose(root, leaf, LookupTime::Latest).unwrap()))
        });
        latest.bench_function(BenchmarkId::new("composition_floor", n), |b| {
            b.iter(|| black_box(composition_floor(black_box(&newest))))
        });
    }
    latest.finish();
}

fn inserts(c: &mut Criterion) {
    let mut group = c.benchmark_group("insert");
    for n in [5usize, 20] {
        let workload = Workload::chain(&format!("i{n}_"), n, SAMPLES, 200 + n as u64);
        group.throughput(Throughput::Elements((n * SAMPLES) as u64));
        let empty_with_handles = || {
            let tree = FrameTree::new();
            let handles = workload.handles(&tree);
            (tree, handles)
        };
        group.bench_function(BenchmarkId::new("by_handle", n), |b| {
            b.iter_batched(
                empty_with_handles,
                |(tree, handles)| {
                    for k in 0..SAMPLES {
                        for (edge, handle) in workload.edges.iter().zip(&handles) {
                            tree.insert(handle, &edge.sample(k)).unwrap();
                        }
                    }
                    tree
                },
                BatchSize::LargeInput,
            )
        });
        group.bench_function(BenchmarkId::new("by_handle_batch", n), |b| {
            let per_edge: Vec<Vec<_>> = workload
                .edges
                .iter()
                .map(|e| (0..SAMPLES).map(|k| e.sample(k)).collect())
                .collect();
            b.iter_batched(
                empty_with_handles,
                |(tree, handles)| {
                    for (samples, handle) in per_edge.iter().zip(&handles) {
                        black_box(tree.insert_batch(handle, samples));
                    }
                    tree
                },
                BatchSize::LargeInput,
            )
        });
        let transforms: Vec<Vec<Transform>> = (0..SAMPLES)
            .map(|k| {
                workload
                    .edges
                    .iter()
                    .map(|e| {
                        let s = e.sample(k);
                        Transform::builder(e.parent, e.child)
                            .quat_xyzw(s.rotation_xyzw)
                            .translation_m(s.translation)
                            .stamp(s.stamp)
                            .build()
                            .unwrap()
                    })
                    .collect()
            })
            .collect();
        group.bench_function(BenchmarkId::new("by_name", n), |b| {
            b.iter_batched(
                FrameTree::new,
                |tree| {
                    for row in &transforms {
                        for t in row {
                            tree.set_transform(t).unwrap();
                        }
                    }
                    tree
                },
                BatchSize::LargeInput,
            )
        });
        // The by-name path resolves names and checks rigidity; this isolates the names.
        let names: Vec<_> = workload.edges.iter().map(|e| (e.parent, e.child)).collect();
        group.bench_function(BenchmarkId::new("by_name_resolve_only", n), |b| {
            b.iter_batched(
                FrameTree::new,
                |tree| {
                    for k in 0..SAMPLES {
                        for ((parent, child), edge) in names.iter().zip(&workload.edges) {
                            let handle = tree
                                .edge_handle(*parent, *child, EdgeSpec::default())
                                .unwrap();
                            tree.insert(&handle, &edge.sample(k)).unwrap();
                        }
                    }
                    tree
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

fn wide_tree(c: &mut Criterion) {
    let workload = Workload::wide("w", 200, 8, 100, 300);
    let tree = workload.tree();
    let times = workload.random_times(QUERIES, 11);
    let mut rng = common::Rng::new(13);
    let pairs: Vec<_> = (0..QUERIES)
        .map(|_| {
            let a = frame(&format!("w{}", rng.below(200)));
            let b = frame(&format!("w{}", rng.below(200)));
            (a, b)
        })
        .collect();
    let cases: Vec<FloorCase> = pairs
        .iter()
        .zip(&times)
        .map(|(&(t, s), &time)| FloorCase::new(&workload, t, s, time))
        .collect();
    let mean_hops = cases
        .iter()
        .map(|c| c.source_side.len() + c.target_side.len())
        .sum::<usize>() as f64
        / QUERIES as f64;
    eprintln!("wide tree: mean path length {mean_hops:.2} edges");
    let mut group = c.benchmark_group("wide_tree");
    let mut i = 0usize;
    group.bench_function("lookup", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            let (target, source) = pairs[i];
            black_box(
                tree.lookup(target, source, Stamp::from_nanos(times[i]))
                    .unwrap(),
            )
        })
    });
    group.bench_function("lookup_pose", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            let (target, source) = pairs[i];
            black_box(
                tree.lookup_pose(target, source, LookupTime::At(Stamp::from_nanos(times[i])))
                    .unwrap(),
            )
        })
    });
    group.bench_function("interpolation_floor", |b| {
        b.iter(|| {
            i = (i + 1) % QUERIES;
            black_box(interpolation_floor(black_box(&cases[i])))
        })
    });
    group.finish();
}

criterion_group!(benches, chain_lookups, inserts, wide_tree);
criterion_main!(benches);
