//! Issue 12, defect 12 with a recorder attached: recording a lookup of a name no tree
//! holds must not intern it either (the recorder writes a placeholder frame and keeps the
//! name in the error). Interning is process-wide, so this binary holds a single test.

#![cfg(feature = "rerun")]

use std::time::Duration;

use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::{FrameTree, LookupTime};
use frame_audit::{FrameId, Stamp, Transform};

#[test]
fn recorded_lookups_of_unknown_names_intern_nothing() {
    let (recorder, storage) = Recorder::in_memory(RecorderOptions::default()).unwrap();
    let tree = FrameTree::new();
    tree.attach(&recorder);
    tree.set_transform(
        &Transform::builder("odom", "base_link")
            .translation_m([1.0, 0.0, 0.0])
            .stamp(Stamp::from_nanos(1))
            .build()
            .unwrap(),
    )
    .unwrap();
    // Warm up what is interned once (the placeholders).
    let _ = tree.lookup("warm_up", "odom", LookupTime::Latest);
    let _ = tree.lookup("", "odom", LookupTime::Latest);

    let before = FrameId::new("probe_before").unwrap().index();
    for k in 0..2_000 {
        let name = format!("request_{k}");
        let name = name.as_str();
        let error = tree.lookup(name, "odom", LookupTime::Latest).unwrap_err();
        assert!(error.to_string().contains(name), "{error}");
        assert!(
            tree.lookup_traced("odom", name, LookupTime::Latest)
                .is_err()
        );
        assert!(!tree.can_transform(name, "base_link", LookupTime::Latest));
        assert!(
            tree.lookup_wait(name, "odom", LookupTime::Latest, Duration::ZERO)
                .is_err()
        );
        assert!(
            tree.lookup_at_times(name, LookupTime::Latest, "odom", LookupTime::Latest, "odom")
                .is_err()
        );
    }
    let after = FrameId::new("probe_after").unwrap().index();
    assert_eq!(
        after,
        before + 1,
        "recorded lookups of 2,000 unknown names interned {} names",
        after - before - 1
    );

    // Every one of those calls was recorded nonetheless.
    recorder.flush().unwrap();
    assert!(recorder.stats().written_records >= 5 * 2_000);
    assert_eq!(recorder.stats().dropped_records, 0);
    assert!(!storage.take().is_empty());
}
