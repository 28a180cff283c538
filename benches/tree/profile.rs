//! A fixed workload for instruction counts, run instead of criterion when
//! `TREE_BENCH_PROFILE=<what>:<edges>[:<calls>]` is set (`what`: `pose`, `str`, `floor`,
//! `insert` for frame-audit, `schiebung_str`, `transforms_str`, `schiebung_insert`,
//! `transforms_insert` for the others; an insert call fills an empty tree with every
//! sample). Only `profiled` is worth counting:
//!
//! ```text
//! TREE_BENCH_PROFILE=pose:20:20000 valgrind --tool=callgrind --toggle-collect='*profiled*' \
//!     $CARGO_TARGET_DIR/release/deps/tree-<hash>
//! ```
//!
//! The workload is `side_by_side`'s: a chain of `edges` edges, 1000 samples per edge,
//! random query times.

use std::cell::RefCell;
use std::hint::black_box;

use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{Stamp, Transform};

use crate::common::{FloorCase, Workload, interpolation_floor};
use crate::side_by_side::{self, WINDOW};

type TransformsSample = transforms::Transform<transforms::time::Timestamp>;
type Registry = transforms::Registry<transforms::time::Timestamp>;

/// Empty trees made before the counted calls, filled by them and dropped after them, so an
/// insert call counts the inserts only (as criterion's batched setup does).
struct Fills<T> {
    empty: RefCell<Vec<T>>,
    filled: RefCell<Vec<T>>,
}

impl<T> Fills<T> {
    fn new(count: usize, wanted: bool, make: impl Fn() -> T) -> Fills<T> {
        let n = if wanted { count } else { 0 };
        Fills {
            empty: RefCell::new((0..n).map(|_| make()).collect()),
            filled: RefCell::new(Vec::with_capacity(n)),
        }
    }

    fn fill(&self, insert: impl FnOnce(&mut T)) {
        let mut tree = self.empty.borrow_mut().pop().unwrap();
        insert(&mut tree);
        self.filled.borrow_mut().push(tree);
    }
}

enum Calls<'a> {
    Pose(&'a FrameTree, frame_audit::FrameId, frame_audit::FrameId),
    Str(&'a FrameTree, &'a str, &'a str),
    Floor(&'a [FloorCase]),
    Insert(&'a Fills<FrameTree>, &'a [Transform]),
    SchiebungStr(&'a schiebung::BufferTree, &'a str, &'a str),
    TransformsStr(&'a Registry, &'a str, &'a str),
    SchiebungInsert(
        &'a Fills<schiebung::BufferTree>,
        &'a [schiebung::TransformUpdate],
    ),
    // One copy of the samples per call: `add_transform` takes its transforms by value.
    TransformsInsert(&'a Fills<(Registry, Vec<TransformsSample>)>),
}

#[inline(never)]
fn profiled(calls: &Calls<'_>, times: &[i64], count: usize) {
    for k in 0..count {
        let t = times[k % times.len()];
        match *calls {
            Calls::Pose(tree, root, leaf) => {
                black_box(
                    tree.lookup_pose(root, leaf, LookupTime::At(Stamp::from_nanos(t)))
                        .unwrap(),
                );
            }
            Calls::Str(tree, root, leaf) => {
                black_box(tree.lookup(root, leaf, Stamp::from_nanos(t)).unwrap());
            }
            Calls::Floor(cases) => {
                black_box(interpolation_floor(&cases[k % cases.len()]));
            }
            Calls::Insert(trees, samples) => trees.fill(|tree| {
                for s in samples {
                    tree.set_transform(s).unwrap();
                }
            }),
            Calls::SchiebungStr(buffer, root, leaf) => {
                black_box(buffer.lookup_transform(root, leaf, t).unwrap());
            }
            Calls::TransformsStr(registry, root, leaf) => {
                let t = transforms::time::Timestamp::from_nanos(t as u64);
                black_box(registry.get_transform(root, leaf, t).unwrap());
            }
            Calls::SchiebungInsert(buffers, updates) => buffers.fill(|buffer| {
                for update in updates {
                    buffer.update(std::slice::from_ref(update)).unwrap();
                }
            }),
            Calls::TransformsInsert(registries) => registries.fill(|(registry, samples)| {
                for t in std::mem::take(samples) {
                    registry.add_transform(t).unwrap();
                }
            }),
        }
    }
}

/// Runs the workload `spec` names; panics on a malformed one.
pub fn run(spec: &str) {
    let parts: Vec<&str> = spec.split(':').collect();
    let what = parts[0];
    if what == "paired" {
        let rounds = parts.get(1).map_or(300, |s| s.parse().unwrap());
        return paired(rounds);
    }
    let n: usize = parts.get(1).map_or(20, |s| s.parse().unwrap());
    let count: usize = parts.get(2).map_or(20_000, |s| s.parse().unwrap());
    let workload = Workload::chain("r_", n, 1000, 900 + n as u64);
    let (root, leaf) = (workload.edges[0].parent, workload.edges[n - 1].child);
    let times = workload.random_times(4096, 23);
    let tree = workload.tree();
    let (root_name, leaf_name) = (root.as_str().to_owned(), leaf.as_str().to_owned());
    let cases: Vec<FloorCase> = times
        .iter()
        .map(|&t| FloorCase::new(&workload, root, leaf, t))
        .collect();
    let samples = side_by_side::frame_audit_transforms(&workload);
    let names: Vec<String> = (0..=n).map(|i| format!("r_{i}")).collect();
    let buffer = side_by_side::schiebung_tree(&workload, &names);
    let registry = side_by_side::transforms_registry(&workload, &names);
    let updates = side_by_side::schiebung_updates(&workload, &names);
    let trees = Fills::new(count, what == "insert", FrameTree::new);
    let buffers = Fills::new(
        count,
        what == "schiebung_insert",
        schiebung::BufferTree::new,
    );
    let registries = Fills::new(count, what == "transforms_insert", || {
        (
            Registry::with_max_age(WINDOW),
            side_by_side::transforms_samples(&workload, &names),
        )
    });
    let calls = match what {
        "pose" => Calls::Pose(&tree, root, leaf),
        "str" => Calls::Str(&tree, &root_name, &leaf_name),
        "floor" => Calls::Floor(&cases),
        "insert" => Calls::Insert(&trees, &samples),
        "schiebung_str" => Calls::SchiebungStr(&buffer, &root_name, &leaf_name),
        "transforms_str" => Calls::TransformsStr(&registry, &root_name, &leaf_name),
        "schiebung_insert" => Calls::SchiebungInsert(&buffers, &updates),
        "transforms_insert" => Calls::TransformsInsert(&registries),
        other => panic!("TREE_BENCH_PROFILE: unknown workload {other:?}"),
    };
    profiled(&calls, &times, count);
    eprintln!("profiled {count} calls of {what} through {n} edges");
}

/// `TREE_BENCH_PROFILE=paired[:<rounds>]`: wall-clock times on a shared machine, where
/// criterion's one benchmark after another lets the load change between them. Each round
/// times 1024 calls of each form back to back (the id path, the interpolation floor, the
/// by-name lookups of the three libraries), each after 1024 untimed calls that bring its
/// data back into the caches, so every form sees the same load; the median
/// over rounds of each form's time and of the id path's ratio to the floor are printed,
/// with the fastest round's times.
fn paired(rounds: usize) {
    use std::time::Instant;
    const BATCH: usize = 1024;
    println!(
        "edges  form                        median ns   fastest ns   (rounds: {rounds}, {BATCH} calls each)"
    );
    for n in [2usize, 5, 10, 20] {
        let workload = Workload::chain("r_", n, 1000, 900 + n as u64);
        let (root, leaf) = (workload.edges[0].parent, workload.edges[n - 1].child);
        let times = workload.random_times(4096, 23);
        let tree = workload.tree();
        let names: Vec<String> = (0..=n).map(|i| format!("r_{i}")).collect();
        let (root_name, leaf_name) = (names[0].as_str(), names[n].as_str());
        let cases: Vec<FloorCase> = times
            .iter()
            .map(|&t| FloorCase::new(&workload, root, leaf, t))
            .collect();
        let buffer = side_by_side::schiebung_tree(&workload, &names);
        let registry = side_by_side::transforms_registry(&workload, &names);
        let forms: [(&str, &dyn Fn(usize)); 5] = [
            ("frame-audit lookup_pose ids", &|k| {
                let at = LookupTime::At(Stamp::from_nanos(times[k]));
                black_box(tree.lookup_pose(root, leaf, at).unwrap());
            }),
            ("interpolation floor", &|k| {
                black_box(interpolation_floor(black_box(&cases[k])));
            }),
            ("frame-audit lookup &str", &|k| {
                let at = Stamp::from_nanos(times[k]);
                black_box(tree.lookup(black_box(root_name), leaf_name, at).unwrap());
            }),
            ("schiebung lookup_transform", &|k| {
                black_box(
                    buffer
                        .lookup_transform(black_box(root_name), leaf_name, times[k])
                        .unwrap(),
                );
            }),
            ("transforms get_transform", &|k| {
                let t = transforms::time::Timestamp::from_nanos(times[k] as u64);
                black_box(
                    registry
                        .get_transform(black_box(root_name), leaf_name, t)
                        .unwrap(),
                );
            }),
        ];
        let mut per_form: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); forms.len()];
        let mut ratios = Vec::with_capacity(rounds);
        let mut start = 0usize;
        for _ in 0..rounds {
            for (f, (_, call)) in forms.iter().enumerate() {
                // Untimed first: the form before this one left its own data in the caches.
                for j in 0..BATCH {
                    call((start + j) % times.len());
                }
                let began = Instant::now();
                for j in 0..BATCH {
                    call((start + j) % times.len());
                }
                per_form[f].push(began.elapsed().as_nanos() as f64 / BATCH as f64);
            }
            ratios.push(per_form[0].last().unwrap() / per_form[1].last().unwrap());
            start = (start + BATCH) % times.len();
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        for (f, (name, _)) in forms.iter().enumerate() {
            let fastest = per_form[f].iter().copied().fold(f64::INFINITY, f64::min);
            println!(
                "{n:5}  {name:26} {:10.1} {:12.1}",
                median(&mut per_form[f]),
                fastest
            );
        }
        println!(
            "{n:5}  id path / floor, median of the rounds' ratios: {:.3}",
            median(&mut ratios)
        );
    }
    paired_inserts(rounds / 10);
}

/// Inserts by name, as [`paired`] does lookups: each round fills an empty tree of each
/// library with every sample (made and dropped untimed), reported per sample.
fn paired_inserts(rounds: usize) {
    use std::time::Instant;
    println!("edges  insert, per sample          median ns   fastest ns   (rounds: {rounds})");
    for n in [2usize, 5, 10, 20] {
        let workload = Workload::chain("r_", n, 1000, 900 + n as u64);
        let names: Vec<String> = (0..=n).map(|i| format!("r_{i}")).collect();
        let ours = side_by_side::frame_audit_transforms(&workload);
        let updates = side_by_side::schiebung_updates(&workload, &names);
        let theirs = side_by_side::transforms_samples(&workload, &names);
        let per_sample = (n * 1000) as f64;
        let mut times: [Vec<f64>; 3] = Default::default();
        for _ in 0..rounds {
            let tree = FrameTree::new();
            let began = Instant::now();
            for t in &ours {
                tree.set_transform(t).unwrap();
            }
            times[0].push(began.elapsed().as_nanos() as f64 / per_sample);
            drop(black_box(tree));
            let mut buffer = schiebung::BufferTree::new();
            let began = Instant::now();
            for update in &updates {
                buffer.update(std::slice::from_ref(update)).unwrap();
            }
            times[1].push(began.elapsed().as_nanos() as f64 / per_sample);
            drop(black_box(buffer));
            let (mut registry, samples) = (Registry::with_max_age(WINDOW), theirs.clone());
            let began = Instant::now();
            for t in samples {
                registry.add_transform(t).unwrap();
            }
            times[2].push(began.elapsed().as_nanos() as f64 / per_sample);
            drop(black_box(registry));
        }
        for (name, v) in [
            "frame-audit set_transform",
            "schiebung update",
            "transforms add_transform",
        ]
        .iter()
        .zip(&mut times)
        {
            v.sort_by(f64::total_cmp);
            println!("{n:5}  {name:26} {:10.1} {:12.1}", v[v.len() / 2], v[0]);
        }
    }
}
