//! The fuzz targets' seed corpora, replayed on stable in every `cargo test`: each target's
//! body (`tests/fuzz/<target>.rs`, shared with `fuzz/fuzz_targets/<target>.rs`) runs on
//! every file of its seed directories (the table in `fuzz/seeds`) and on empty input. A
//! crash found by `scripts/fuzz-sanitizers` stays fixed once its input is in a seed
//! directory. The sanitizers and the mutation run only there, on nightly.

use std::panic;
use std::path::{Path, PathBuf};

#[cfg(feature = "bag")]
#[path = "fuzz/bag_reader.rs"]
mod bag_reader;
#[cfg(feature = "bag")]
#[path = "fuzz/cdr.rs"]
mod cdr;
#[path = "fuzz/evidence_json.rs"]
mod evidence_json;
#[cfg(feature = "rerun")]
#[path = "fuzz/rrd_reader.rs"]
mod rrd_reader;
#[cfg(any(feature = "spec", feature = "bag", feature = "rerun"))]
#[path = "fuzz/tolerances_file.rs"]
mod tolerances_file;
#[cfg(feature = "spec")]
#[path = "fuzz/tree_file.rs"]
mod tree_file;
#[path = "fuzz/tree_ops.rs"]
mod tree_ops;
#[cfg(feature = "spec")]
#[path = "fuzz/urdf.rs"]
mod urdf;

/// The seed table, one copy for this test and the sanitizer script.
const SEEDS: &str = include_str!("../fuzz/seeds");

/// Every fuzz target, as named in `fuzz/Cargo.toml` and `fuzz/seeds`.
const TARGETS: [&str; 8] = [
    "bag_reader",
    "cdr",
    "evidence_json",
    "rrd_reader",
    "tolerances_file",
    "tree_file",
    "tree_ops",
    "urdf",
];

/// The lines of the seed table that are not comments or blank: `(target, dirs)`.
fn seed_table() -> Vec<(&'static str, Vec<&'static str>)> {
    SEEDS
        .lines()
        .map(str::trim)
        .filter(|line| !line.is_empty() && !line.starts_with('#'))
        .map(|line| {
            let mut words = line.split_whitespace();
            let target = words.next().expect("a line that is not blank has a word");
            (target, words.collect())
        })
        .collect()
}

/// The seed directories of `target`.
fn seed_dirs(target: &str) -> Vec<&'static str> {
    let table = seed_table();
    let mut lines = table.iter().filter(|(name, _)| *name == target);
    let (_, dirs) = lines
        .next()
        .unwrap_or_else(|| panic!("fuzz/seeds has no line for {target}"));
    assert!(
        lines.next().is_none(),
        "fuzz/seeds has two lines for {target}"
    );
    assert!(
        !dirs.is_empty(),
        "fuzz/seeds names no directory for {target}"
    );
    dirs.clone()
}

/// The files under `dir`, recursively, in sorted order.
fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("seed directory {}: {e}", dir.display()))
        .map(|entry| entry.expect("a directory entry reads").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files_under(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// Runs the body `run` of `target` on empty input and on every file of its seed
/// directories; fails naming every input on which it panicked.
fn replay(target: &str, run: fn(&[u8])) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in seed_dirs(target) {
        files_under(&root.join(dir), &mut files);
    }
    assert!(!files.is_empty(), "{target}: no seed file was read");
    let mut failed = Vec::new();
    if panic::catch_unwind(|| run(b"")).is_err() {
        eprintln!("{target}: the panic above is on the empty input");
        failed.push("the empty input".to_owned());
    }
    for path in &files {
        let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // The panic's message goes to stderr (shown with a failed test's output), then the file.
        if panic::catch_unwind(|| run(&data)).is_err() {
            let shown = path.strip_prefix(root).unwrap_or(path).display();
            eprintln!("{target}: the panic above is on {shown}");
            failed.push(shown.to_string());
        }
    }
    assert!(
        failed.is_empty(),
        "{target} panicked on {} of {} inputs: {}",
        failed.len(),
        files.len() + 1,
        failed.join(", ")
    );
}

#[test]
fn seed_table_names_every_target_once() {
    let mut named: Vec<&str> = seed_table().iter().map(|(target, _)| *target).collect();
    named.sort_unstable();
    assert_eq!(named, TARGETS, "fuzz/seeds, one line per fuzz target");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources: Vec<String> = std::fs::read_dir(root.join("fuzz/fuzz_targets"))
        .expect("fuzz/fuzz_targets reads")
        .map(|entry| entry.expect("a directory entry reads").path())
        .filter_map(|path| Some(path.file_stem()?.to_str()?.to_owned()))
        .collect();
    sources.sort_unstable();
    assert_eq!(sources, TARGETS, "fuzz/fuzz_targets, one file per target");
}

#[cfg(feature = "bag")]
#[test]
fn bag_reader_seeds() {
    replay("bag_reader", bag_reader::run);
}

#[cfg(feature = "bag")]
#[test]
fn cdr_seeds() {
    replay("cdr", cdr::run);
}

#[test]
fn evidence_json_seeds() {
    replay("evidence_json", evidence_json::run);
}

#[cfg(any(feature = "spec", feature = "bag", feature = "rerun"))]
#[test]
fn tolerances_file_seeds() {
    replay("tolerances_file", tolerances_file::run);
}

#[cfg(feature = "rerun")]
#[test]
fn rrd_reader_seeds() {
    replay("rrd_reader", rrd_reader::run);
}

#[cfg(feature = "spec")]
#[test]
fn tree_file_seeds() {
    replay("tree_file", tree_file::run);
}

#[test]
fn tree_ops_seeds() {
    replay("tree_ops", tree_ops::run);
}

#[cfg(feature = "spec")]
#[test]
fn urdf_seeds() {
    replay("urdf", urdf::run);
}
