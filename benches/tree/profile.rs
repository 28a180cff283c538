//! A fixed workload for instruction counts, run instead of criterion when
//! `TREE_BENCH_PROFILE=<what>:<edges>[:<calls>]` is set (`what`: `pose`, `str`, `floor`,
//! `insert`). Only `profiled` is worth counting:
//!
//! ```text
//! TREE_BENCH_PROFILE=pose:20:20000 valgrind --tool=callgrind --toggle-collect='*profiled*' \
//!     $CARGO_TARGET_DIR/release/deps/tree-<hash>
//! ```
//!
//! The workload is `side_by_side`'s: a chain of `edges` edges, 1000 samples per edge,
//! random query times.

use std::hint::black_box;

use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{Stamp, Transform};

use crate::common::{FloorCase, Workload, interpolation_floor};

enum Calls<'a> {
    Pose(&'a FrameTree, frame_audit::FrameId, frame_audit::FrameId),
    Str(&'a FrameTree, &'a str, &'a str),
    Floor(&'a [FloorCase]),
    Insert(&'a [Transform]),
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
            Calls::Insert(samples) => {
                let tree = FrameTree::new();
                for s in samples {
                    tree.set_transform(s).unwrap();
                }
                black_box(tree);
            }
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
    let samples = super::side_by_side::frame_audit_transforms(&workload);
    let calls = match what {
        "pose" => Calls::Pose(&tree, root, leaf),
        "str" => Calls::Str(&tree, &root_name, &leaf_name),
        "floor" => Calls::Floor(&cases),
        "insert" => Calls::Insert(&samples),
        other => panic!("TREE_BENCH_PROFILE: unknown workload {other:?}"),
    };
    profiled(&calls, &times, count);
    eprintln!("profiled {count} calls of {what} through {n} edges");
}
