//! `--rrd`: the recording of a bag audit is written and carries the same report.
#![cfg(feature = "rerun")]

use std::path::Path;

use frame_audit::bag::{BagOptions, audit_bag};
use frame_audit::record::{BagRecordingError as RecordError, record_bag};

fn bag(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bags")
        .join(name)
}

#[test]
fn a_recording_carries_the_same_report_as_the_audit() {
    let out = std::env::temp_dir().join(format!("frame-audit-bag-{}.rrd", std::process::id()));
    let options = BagOptions::default();
    let recorded = record_bag(&bag("fault_stall.mcap"), &out, &options).expect("recorded");
    let audited = audit_bag(&bag("fault_stall.mcap"), &options).expect("audited");
    assert_eq!(recorded, audited);
    let bytes = std::fs::read(&out).expect("the .rrd exists");
    // Every transform sample is in it: far more than the header and blueprint alone.
    assert!(bytes.len() > 20_000, "{} bytes", bytes.len());
    assert!(
        bytes.starts_with(b"RRF"),
        "{:?}",
        &bytes[..4.min(bytes.len())]
    );
    let _ = std::fs::remove_file(&out);
}

#[test]
fn an_unreadable_bag_is_a_bag_error_not_a_recording() {
    let out = std::env::temp_dir().join(format!("frame-audit-garbage-{}.rrd", std::process::id()));
    let error = record_bag(&bag("garbage.mcap"), &out, &BagOptions::default()).unwrap_err();
    assert!(matches!(error, RecordError::Bag(_)), "{error}");
    let _ = std::fs::remove_file(&out);
}
