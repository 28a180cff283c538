//! Diagnosis speed: one known point, a 10-edge chain whose five dynamic edges hold 1,000
//! samples each (10 s at 100 Hz), the whole catalogue on every edge including the
//! stale-sample search over every sample in both readings. Target: at most 200 us per
//! point.
//!
//! ```sh
//! nice -n 10 cargo bench --bench diagnose
//! ```

use criterion::{Criterion, criterion_group, criterion_main};
use frame_audit::diagnose::{
    self, AngleUnit, Composition, EdgeProvenance, KnownPoint, Options, Provenance, Query,
    RotationForm,
};
use frame_audit::tree::{FrameTree, Pose};
use frame_audit::{LengthUnit, Stamp, Transform};

const EDGES: usize = 10;
const SAMPLES: i64 = 1000;
const PERIOD_NS: i64 = 10_000_000;

fn rpy_of(k: usize) -> [f64; 3] {
    let f = k as f64;
    [0.1 * (f % 3.0) - 0.1, 0.2 - 0.07 * f, 0.3 + 0.11 * f]
}

fn translation_of(k: usize) -> [f64; 3] {
    let f = k as f64;
    [0.1 + 0.02 * f, 0.03 * (f % 2.0) - 0.01, 0.05 + 0.01 * f]
}

/// `link_0 -> ... -> link_10`; odd edges move, even ones are static. The static edge 6
/// was typed in millimetres and declared as metres.
fn tree() -> (FrameTree, Provenance) {
    let tree = FrameTree::new();
    let mut provenance = Provenance::new();
    for k in 0..EDGES {
        let (parent, child) = (format!("link_{k}"), format!("link_{}", k + 1));
        let [r, p, y] = rpy_of(k);
        let t = translation_of(k);
        if k % 2 == 1 {
            for s in 0..SAMPLES {
                let time_s = s as f64 * PERIOD_NS as f64 * 1e-9;
                tree.set_transform(
                    &Transform::builder(parent.as_str(), child.as_str())
                        .rpy(r, p, y + 0.3 * time_s)
                        .translation_m([t[0] + 0.01 * time_s, t[1], t[2]])
                        .stamp(Stamp::from_nanos(s * PERIOD_NS))
                        .build()
                        .unwrap(),
                )
                .unwrap();
            }
        } else {
            let unit_typo = if k == 6 { 1000.0 } else { 1.0 };
            tree.set_static_transform(
                &Transform::builder(parent.as_str(), child.as_str())
                    .rpy(r, p, y)
                    .translation(t.map(|v| v * unit_typo), LengthUnit::Meter)
                    .build()
                    .unwrap(),
            )
            .unwrap();
            let composed_from = (k == 4).then_some(Composition {
                first: Pose::IDENTITY,
                second: Pose::IDENTITY,
            });
            provenance
                .insert(
                    parent.as_str(),
                    child.as_str(),
                    EdgeProvenance {
                        rotation: Some(RotationForm::Rpy {
                            values: [r, p, y],
                            unit: AngleUnit::Rad,
                        }),
                        composed_from,
                    },
                )
                .unwrap();
        }
    }
    (tree, provenance)
}

fn point(tree: &FrameTree, query: Stamp) -> KnownPoint {
    // The true position: the same chain with edge 6 in metres.
    let truth = FrameTree::new();
    for k in 0..EDGES {
        let (parent, child) = (format!("link_{k}"), format!("link_{}", k + 1));
        let t = tree.lookup(parent.as_str(), child.as_str(), query).unwrap();
        let scale = if k == 6 { 0.001 } else { 1.0 };
        let q = t.rotation().unwrap();
        truth
            .set_static_transform(
                &Transform::builder(parent.as_str(), child.as_str())
                    .unit_quaternion(&q)
                    .translation_m(t.translation_m().map(|v| v * scale).into())
                    .build()
                    .unwrap(),
            )
            .unwrap();
    }
    let p = [0.4, -0.2, 0.7];
    KnownPoint::new(
        p,
        truth
            .lookup("link_0", "link_10", Stamp::ZERO)
            .unwrap()
            .apply_point(p),
    )
}

fn bench(c: &mut Criterion) {
    let (tree, provenance) = tree();
    let at = Stamp::from_nanos(5_123_456_789);
    let query = Query::new("link_0", "link_10", at).unwrap();
    let known = point(&tree, at);
    let options = Options::default();
    let found = diagnose::diagnose(&tree, &query, &[known], &provenance, &options).unwrap();
    let best = found.best().expect("the unit typo is explained");
    assert_eq!(
        (best.parent.as_str(), best.mistake.name()),
        ("link_6", "translation_mm_as_m")
    );
    let mut group = c.benchmark_group("diagnose");
    group.bench_function("one_point_10_edges_1000_samples", |b| {
        b.iter(|| diagnose::diagnose(&tree, &query, &[known], &provenance, &options).unwrap())
    });
    // For reference: a point nothing explains, so the pair search runs too.
    let mut off = known;
    off.expected_m[2] += 3.0;
    let declined = diagnose::diagnose(&tree, &query, &[off], &provenance, &options).unwrap();
    assert!(!declined.explained);
    group.bench_function("unexplained_point_with_pair_search", |b| {
        b.iter(|| diagnose::diagnose(&tree, &query, &[off], &provenance, &options).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
