//! The bag audit's throughput in transforms per second: the committed zstd bag, and, when
//! `FRAME_AUDIT_FLEET_BAG` names one, a fleet-sized bag made by
//! `tests/bags/make_bags.py --fleet` (2.4 M transforms; not committed).
//!
//! The side-by-side figure against `rerun mcap convert` is measured with the command line
//! (see CHANGELOG.md); this benchmark tracks the library on its own.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use frame_audit::bag::{BagOptions, audit_bag};

fn bags() -> Vec<(String, PathBuf)> {
    let mut bags = vec![(
        "clean_zstd".to_owned(),
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bags/clean_zstd.mcap"),
    )];
    if let Some(fleet) = std::env::var_os("FRAME_AUDIT_FLEET_BAG") {
        bags.push(("fleet".to_owned(), PathBuf::from(fleet)));
    }
    bags
}

fn audit(c: &mut Criterion) {
    let options = BagOptions::default();
    let mut group = c.benchmark_group("bag_audit");
    group.sample_size(10);
    for (name, path) in bags() {
        let Ok(report) = audit_bag(&path, &options) else {
            eprintln!("skipping {}: not readable", path.display());
            continue;
        };
        group.throughput(Throughput::Elements(report.bag.transforms));
        group.bench_function(&name, |b| b.iter(|| audit_bag(&path, &options)));
    }
    group.finish();
}

criterion_group!(benches, audit);
criterion_main!(benches);
