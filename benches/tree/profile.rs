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
