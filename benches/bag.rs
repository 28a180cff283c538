//! The bag audit's throughput in transforms per second: the committed zstd bag, and the big
//! bags (not committed) that these variables name:
//!
//! - `FRAME_AUDIT_FLEET_BAG`: few large messages, `tests/bags/make_bags.py --fleet`
//!   (12,000 messages of 200 transforms);
//! - `FRAME_AUDIT_ROBOT_BAG`: many small ones, `benches/make_bench_bags.py --robot`
//!   (336,000 messages of about 7 transforms);
//! - `FRAME_AUDIT_SENSOR_BAG`: images and point clouds, `benches/make_bench_bags.py
//!   --sensors` (read for their headers only).
//!
//! The side-by-side figures, against `rerun mcap convert` and against decompressing the
//! chunks alone (`examples/chunk_decompression.rs`), are measured with the command line by
//! `benches/bag_vs_rerun.py`; this benchmark tracks the library on its own.

use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use frame_audit::bag::{BagOptions, audit_bag};

fn bags() -> Vec<(String, PathBuf)> {
    let mut bags = vec![(
        "clean_zstd".to_owned(),
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bags/clean_zstd.mcap"),
    )];
    for (name, variable) in [
        ("fleet", "FRAME_AUDIT_FLEET_BAG"),
        ("robot", "FRAME_AUDIT_ROBOT_BAG"),
        ("sensors", "FRAME_AUDIT_SENSOR_BAG"),
    ] {
        if let Some(path) = std::env::var_os(variable) {
            bags.push((name.to_owned(), PathBuf::from(path)));
        }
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
