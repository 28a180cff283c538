//! Tree benchmarks against their floors, measured in the same run:
//! - random-time chain lookups (2, 5, 10, 20 edges, 1000 samples per edge) against the
//!   interpolation floor;
//! - latest-time chain lookups against the composition floor;
//! - inserting every sample into an empty tree, by name and by edge handle;
//! - a wide tree of 200 frames, random pairs at random times, against its floor;
//! - the by-name typed lookup (`&str`) beside `lookup_pose` with ids (issue 7's budget);
//! - building a 100,000-frame chain in both orders and reparenting 100,000 siblings, and
//!   a publisher with and without a waiting lookup on an unknown frame (issue 12);
//! - `side_by_side`: frame-audit, `schiebung` and `transforms` on one chain workload, by
//!   name, with the id path and the interpolation floor (`benches/tree/side_by_side.rs`).
//!
//! `python3 benches/ratios.py` prints the ratios from the saved estimates.

mod common;
#[path = "tree/profile.rs"]
mod profile;
#[path = "tree/side_by_side.rs"]
mod side_by_side;

use std::hint::black_box;

use common::{FloorCase, Workload, composition_floor, frame, interpolation_floor};
use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group};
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

/// The by-name typed lookup (`&str` arguments, a `Transform` back) beside the cheapest
/// form (`FrameId`s, a bare pose), at the same random times: issue 7's budget is the
/// difference (at most 25 ns at 2 and 5 edges).
fn by_name(c: &mut Criterion) {
    let mut group = c.benchmark_group("lookup_by_name");
    for n in [2usize, 5] {
        let workload = Workload::chain(&format!("n{n}_"), n, SAMPLES, 400 + n as u64);
        let tree = workload.tree();
        let (root, leaf) = (workload.edges[0].parent, workload.edges[n - 1].child);
        let (root_name, leaf_name) = (root.as_str().to_owned(), leaf.as_str().to_owned());
        let times = workload.random_times(QUERIES, 17);
        let mut i = 0usize;
        group.bench_function(BenchmarkId::new("lookup_pose_ids", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup_pose(root, leaf, LookupTime::At(Stamp::from_nanos(times[i])))
                        .unwrap(),
                )
            })
        });
        group.bench_function(BenchmarkId::new("lookup_ids", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup(root, leaf, Stamp::from_nanos(times[i]))
                        .unwrap(),
                )
            })
        });
        group.bench_function(BenchmarkId::new("lookup_str", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup(
                        black_box(root_name.as_str()),
                        black_box(leaf_name.as_str()),
                        Stamp::from_nanos(times[i]),
                    )
                    .unwrap(),
                )
            })
        });
    }
    group.finish();
}

/// Issue 12's size targets: a 100,000-frame chain built from the root down and from the
/// leaf up, and 100,000 siblings reparented one by one (each under 1 s).
fn huge_trees(c: &mut Criterion) {
    const FRAMES: usize = 100_000;
    let static_edge = |parent: &str, child: &str| {
        Transform::builder(parent, child)
            .translation_m([0.1, 0.0, 0.0])
            .static_edge()
            .build()
            .unwrap()
    };
    let top_down: Vec<Transform> = (0..FRAMES)
        .map(|k| static_edge(&format!("c{k}"), &format!("c{}", k + 1)))
        .collect();
    let bottom_up: Vec<Transform> = top_down.iter().rev().cloned().collect();
    let mut build = c.benchmark_group("build");
    build.sample_size(10);
    for (name, edges) in [
        ("chain_100k_top_down", &top_down),
        ("chain_100k_bottom_up", &bottom_up),
    ] {
        build.bench_function(name, |b| {
            b.iter_batched(
                FrameTree::new,
                |tree| {
                    for t in edges.iter() {
                        tree.set_static_transform(t).unwrap();
                    }
                    tree
                },
                BatchSize::PerIteration,
            )
        });
    }
    build.finish();

    let siblings: Vec<Transform> = (0..FRAMES)
        .map(|k| static_edge("old_parent", &format!("s{k}")))
        .collect();
    let moves: Vec<Transform> = (0..FRAMES)
        .map(|k| {
            Transform::builder("new_parent", format!("s{k}").as_str())
                .translation_m([0.2, 0.0, 0.0])
                .build()
                .unwrap()
        })
        .collect();
    let mut reparent = c.benchmark_group("reparent");
    reparent.sample_size(10);
    reparent.bench_function("siblings_100k", |b| {
        b.iter_batched(
            || {
                let tree = FrameTree::new();
                tree.set_static_transform(&static_edge("world", "old_parent"))
                    .unwrap();
                tree.set_static_transform(&static_edge("world", "new_parent"))
                    .unwrap();
                for t in &siblings {
                    tree.set_static_transform(t).unwrap();
                }
                tree
            },
            |tree| {
                for t in &moves {
                    tree.reparent(t).unwrap();
                }
                tree
            },
            BatchSize::PerIteration,
        )
    });
    reparent.finish();
}

/// A publisher inserting into a 100,000-frame tree, alone and while another thread waits
/// in `lookup_wait` for a frame that does not exist (issue 12, defect 9).
fn waiter(c: &mut Criterion) {
    let tree = std::sync::Arc::new(FrameTree::new());
    for k in 0..100_000 {
        tree.set_static_transform(
            &Transform::builder("world", format!("frame_{k}").as_str())
                .static_edge()
                .build()
                .unwrap(),
        )
        .unwrap();
    }
    let handle = tree
        .edge_handle("world", "publisher", EdgeSpec::default())
        .unwrap();
    let mut stamp_ns = 0i64;
    let mut sample = move || {
        stamp_ns += 1_000;
        frame_audit::tree::EdgeSample {
            stamp: Stamp::from_nanos(stamp_ns),
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
            translation: [1.0, 0.0, 0.0],
        }
    };
    let mut group = c.benchmark_group("waiter");
    group.bench_function("insert_alone", |b| {
        b.iter(|| tree.insert(&handle, &sample()).unwrap())
    });
    let waiting = {
        let tree = std::sync::Arc::clone(&tree);
        std::thread::spawn(move || {
            tree.lookup_wait(
                "awaited_frame",
                "world",
                LookupTime::Latest,
                std::time::Duration::from_secs(3600),
            )
        })
    };
    std::thread::sleep(std::time::Duration::from_millis(50));
    group.bench_function("insert_with_waiter", |b| {
        b.iter(|| tree.insert(&handle, &sample()).unwrap())
    });
    group.finish();
    tree.set_static_transform(
        &Transform::builder("world", "awaited_frame")
            .static_edge()
            .build()
            .unwrap(),
    )
    .unwrap();
    assert!(waiting.join().unwrap().is_ok());
}

criterion_group!(
    benches,
    chain_lookups,
    inserts,
    wide_tree,
    by_name,
    huge_trees,
    waiter,
    side_by_side::side_by_side
);
// criterion's main, unless a fixed workload for instruction counts is asked for
// (`benches/tree/profile.rs`).
fn main() {
    if let Ok(spec) = std::env::var("TREE_BENCH_PROFILE") {
        profile::run(&spec);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
