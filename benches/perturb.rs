//! `perturb::monte_carlo`: 10,000 samples through a 10-edge chain (issue 19's budget:
//! under 20 ms), beside the closed-form sensitivity of the same chain.
//!
//! Run with `cargo bench --bench perturb` (the core alone is enough:
//! `--no-default-features` builds no recorder).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use frame_audit::Transform;
use frame_audit::perturb::{self, Draws, EdgeSigma, NoiseModel};
use frame_audit::tree::{FrameTree, LookupTime};

const EDGES: usize = 10;

/// A 10-edge arm: each link 0.3 m long, turned a little about every axis.
fn arm() -> FrameTree {
    let tree = FrameTree::new();
    for k in 0..EDGES {
        let t = Transform::builder(
            format!("bench_link{k}").as_str(),
            format!("bench_link{}", k + 1).as_str(),
        )
        .translation_m([0.3, 0.02 * k as f64, 0.05])
        .rpy(0.1 * k as f64, -0.05, 0.2)
        .build()
        .expect("a rigid link");
        tree.set_static_transform(&t).expect("a new edge");
    }
    tree
}

fn bench(c: &mut Criterion) {
    let tree = arm();
    let (root, tip) = ("bench_link0", format!("bench_link{EDGES}"));
    let noise = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.1)).expect("valid sigmas");
    let draws = Draws {
        samples: 10_000,
        seed: 19,
    };
    let mut group = c.benchmark_group("perturb");
    group.bench_function("monte_carlo_10000_samples_10_edges", |b| {
        b.iter(|| {
            perturb::monte_carlo(
                &tree,
                root,
                tip.as_str(),
                black_box([0.1, 0.0, 0.0]),
                LookupTime::Latest,
                &noise,
                draws,
            )
            .expect("a path")
        })
    });
    group.bench_function("sensitivity_10_edges", |b| {
        b.iter(|| {
            perturb::sensitivity(
                &tree,
                root,
                tip.as_str(),
                black_box([0.1, 0.0, 0.0]),
                LookupTime::Latest,
            )
            .expect("a path")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
