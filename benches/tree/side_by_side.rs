//! frame-audit beside `schiebung` and `transforms` (crates.io), on one workload in one
//! run: a chain `r_0 -> r_1 -> ... -> r_N` (N = 2, 5, 10, 20 edges), 1000 samples per edge
//! at 100 Hz with a different phase per edge, random query times inside every edge's
//! range. Each library is used through its natural API:
//!
//! - lookups by name at a random time, `r_0` from `r_N`, interpolated on every edge:
//!   `FrameTree::lookup(&str, &str, Stamp)`, `BufferTree::lookup_transform(&str, &str,
//!   i64)`, `Registry::get_transform(&str, &str, Timestamp)`; beside them frame-audit's id
//!   path (`lookup_pose` with `FrameId`s) and the interpolation floor;
//! - inserts by name: every sample of every edge into an empty tree, in time order across
//!   edges (`FrameTree::set_transform`, `BufferTree::update` with one update,
//!   `Registry::add_transform`), from samples built beforehand.
//!
//! Before measuring, each library's answer is checked against frame-audit's at the query
//! times, so all three answer the same question.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput};
use frame_audit::tree::{FrameTree, LookupTime, Pose};
use frame_audit::{Stamp, Transform};

use crate::common::{FloorCase, Workload, interpolation_floor};

const DEPTHS: [usize; 4] = [2, 5, 10, 20];
const SAMPLES: usize = 1000;
const QUERIES: usize = 4096;
/// frame-audit's default window; `transforms` is given the same, `schiebung` keeps its
/// default (120 s, longer than the data, so it evicts nothing either).
pub const WINDOW: Duration = Duration::from_secs(10);

pub fn schiebung_tree(workload: &Workload, names: &[String]) -> schiebung::BufferTree {
    let mut buffer = schiebung::BufferTree::new();
    for update in schiebung_updates(workload, names) {
        buffer.update(std::slice::from_ref(&update)).unwrap();
    }
    buffer
}

/// Every sample as a `schiebung` update, in time order across edges.
pub fn schiebung_updates(workload: &Workload, names: &[String]) -> Vec<schiebung::TransformUpdate> {
    let mut updates = Vec::with_capacity(workload.edges.len() * SAMPLES);
    for k in 0..SAMPLES {
        for (i, edge) in workload.edges.iter().enumerate() {
            let pose = edge.poses[k];
            updates.push(schiebung::TransformUpdate::new(
                names[i].as_str(),
                names[i + 1].as_str(),
                schiebung::StampedIsometry::new(
                    pose.translation_m,
                    pose.rotation_xyzw,
                    edge.stamps_ns[k],
                ),
                schiebung::TransformType::Dynamic,
            ));
        }
    }
    updates
}

/// Every sample as a `transforms` transform, in time order across edges.
pub fn transforms_samples(
    workload: &Workload,
    names: &[String],
) -> Vec<transforms::Transform<transforms::time::Timestamp>> {
    use transforms::geometry::{Quaternion, Vector3};
    use transforms::time::{Stamp as TStamp, Timestamp};
    let mut samples = Vec::with_capacity(workload.edges.len() * SAMPLES);
    for k in 0..SAMPLES {
        for (i, edge) in workload.edges.iter().enumerate() {
            let Pose {
                rotation_xyzw: [x, y, z, w],
                translation_m: [tx, ty, tz],
            } = edge.poses[k];
            samples.push(
                transforms::Transform::new(
                    &names[i],
                    &names[i + 1],
                    Vector3::new(tx, ty, tz),
                    Quaternion::from_wxyz(w, x, y, z),
                    TStamp::At(Timestamp::from_nanos(edge.stamps_ns[k] as u64)),
                )
                .unwrap(),
            );
        }
    }
    samples
}

pub fn transforms_registry(
    workload: &Workload,
    names: &[String],
) -> transforms::Registry<transforms::time::Timestamp> {
    let mut registry = transforms::Registry::with_max_age(WINDOW);
    for t in transforms_samples(workload, names) {
        registry.add_transform(t).unwrap();
    }
    registry
}

/// Every sample as a frame-audit `Transform`, in time order across edges.
pub fn frame_audit_transforms(workload: &Workload) -> Vec<Transform> {
    let mut out = Vec::with_capacity(workload.edges.len() * SAMPLES);
    for k in 0..SAMPLES {
        for e in &workload.edges {
            let s = e.sample(k);
            out.push(
                Transform::builder(e.parent, e.child)
                    .quat_xyzw(s.rotation_xyzw)
                    .translation_m(s.translation)
                    .stamp(s.stamp)
                    .build()
                    .unwrap(),
            );
        }
    }
    out
}

/// The same rotation (up to sign) and translation, to 1e-9.
fn assert_same(what: &str, expected: &Pose, rotation_xyzw: [f64; 4], translation: [f64; 3]) {
    let dot: f64 = (0..4)
        .map(|i| expected.rotation_xyzw[i] * rotation_xyzw[i])
        .sum();
    let moved = (0..3)
        .map(|i| (expected.translation_m[i] - translation[i]).abs())
        .fold(0.0, f64::max);
    assert!(
        (dot.abs() - 1.0).abs() < 1e-9 && moved < 1e-9,
        "{what} answers differently: {expected:?} vs {rotation_xyzw:?} {translation:?}"
    );
}

pub fn side_by_side(c: &mut Criterion) {
    let mut group = c.benchmark_group("side_by_side");
    for n in DEPTHS {
        let workload = Workload::chain("r_", n, SAMPLES, 900 + n as u64);
        let names: Vec<String> = (0..=n).map(|i| format!("r_{i}")).collect();
        let (root, leaf) = (workload.edges[0].parent, workload.edges[n - 1].child);
        let (root_name, leaf_name) = (names[0].as_str(), names[n].as_str());
        let times = workload.random_times(QUERIES, 23);
        let cases: Vec<FloorCase> = times
            .iter()
            .map(|&t| FloorCase::new(&workload, root, leaf, t))
            .collect();

        let tree = workload.tree();
        let schiebung = schiebung_tree(&workload, &names);
        let registry = transforms_registry(&workload, &names);
        for &t in times.iter().step_by(97) {
            let ours = tree
                .lookup_pose(root, leaf, LookupTime::At(Stamp::from_nanos(t)))
                .unwrap()
                .0;
            let theirs = schiebung.lookup_transform(root_name, leaf_name, t).unwrap();
            assert_same("schiebung", &ours, theirs.rotation(), theirs.translation());
            let theirs = registry
                .get_transform(
                    root_name,
                    leaf_name,
                    transforms::time::Timestamp::from_nanos(t as u64),
                )
                .unwrap();
            let (q, v) = (theirs.rotation(), theirs.translation());
            assert_same("transforms", &ours, [q.x, q.y, q.z, q.w], [v.x, v.y, v.z]);
        }

        let mut i = 0usize;
        group.throughput(Throughput::Elements(1));
        group.bench_function(BenchmarkId::new("frame_audit_lookup_str", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup(
                        black_box(root_name),
                        black_box(leaf_name),
                        Stamp::from_nanos(times[i]),
                    )
                    .unwrap(),
                )
            })
        });
        group.bench_function(BenchmarkId::new("frame_audit_lookup_pose_ids", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    tree.lookup_pose(
                        black_box(root),
                        black_box(leaf),
                        LookupTime::At(Stamp::from_nanos(times[i])),
                    )
                    .unwrap(),
                )
            })
        });
        group.bench_function(BenchmarkId::new("interpolation_floor", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(interpolation_floor(black_box(&cases[i])))
            })
        });
        group.bench_function(BenchmarkId::new("schiebung_lookup", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    schiebung
                        .lookup_transform(black_box(root_name), black_box(leaf_name), times[i])
                        .unwrap(),
                )
            })
        });
        group.bench_function(BenchmarkId::new("transforms_lookup", n), |b| {
            b.iter(|| {
                i = (i + 1) % QUERIES;
                black_box(
                    registry
                        .get_transform(
                            black_box(root_name),
                            black_box(leaf_name),
                            transforms::time::Timestamp::from_nanos(times[i] as u64),
                        )
                        .unwrap(),
                )
            })
        });
        drop((tree, schiebung, registry));

        // Inserts: the whole fill of an empty tree per iteration, reported per sample.
        group.throughput(Throughput::Elements((n * SAMPLES) as u64));
        let ours = frame_audit_transforms(&workload);
        group.bench_function(BenchmarkId::new("frame_audit_insert", n), |b| {
            b.iter_batched(
                FrameTree::new,
                |tree| {
                    for t in &ours {
                        tree.set_transform(t).unwrap();
                    }
                    tree
                },
                BatchSize::LargeInput,
            )
        });
        let updates = schiebung_updates(&workload, &names);
        group.bench_function(BenchmarkId::new("schiebung_insert", n), |b| {
            b.iter_batched(
                schiebung::BufferTree::new,
                |mut buffer| {
                    for update in &updates {
                        buffer.update(std::slice::from_ref(update)).unwrap();
                    }
                    buffer
                },
                BatchSize::LargeInput,
            )
        });
        // `add_transform` takes the transform by value: the copies are made in the setup.
        let samples = transforms_samples(&workload, &names);
        group.bench_function(BenchmarkId::new("transforms_insert", n), |b| {
            b.iter_batched(
                || (transforms::Registry::with_max_age(WINDOW), samples.clone()),
                |(mut registry, samples)| {
                    for t in samples {
                        registry.add_transform(t).unwrap();
                    }
                    registry
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}
