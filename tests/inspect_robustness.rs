//! The recording reader on damaged recordings: bytes flipped anywhere, message lengths
//! overwritten with any number, random bytes behind a valid header, cuts. It returns a
//! recording or a typed error and never panics. (The cargo-fuzz target
//! `fuzz/fuzz_targets/rrd_reader.rs` does the same with coverage guidance; this runs with
//! the ordinary test build.)
#![cfg(feature = "rerun")]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use frame_audit::inspect::{self, read_recording_bytes};
use frame_audit::record::{Recorder, RecorderOptions};
use frame_audit::tree::FrameTree;
use frame_audit::{LengthUnit, Stamp, Transform};
use proptest::prelude::*;

/// A small recording with findings, evidence rows and a few lookups, made once.
fn recording() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let path: PathBuf =
            std::env::temp_dir().join(format!("frame-audit-robust-{}.rrd", std::process::id()));
        {
            let recorder = Recorder::to_file(&path, RecorderOptions::default()).unwrap();
            let tree = FrameTree::new();
            recorder
                .set_static_transform(
                    &tree,
                    &Transform::builder("base_link", "camera_link")
                        .translation([120.0, 0.0, 300.0], LengthUnit::Meter)
                        .static_edge()
                        .build()
                        .unwrap(),
                )
                .unwrap();
            for k in 0..3_i64 {
                recorder
                    .set_transform(
                        &tree,
                        &Transform::builder("odom", "base_link")
                            .translation_m([0.1 * k as f64, 0.0, 0.0])
                            .stamp(Stamp::from_nanos(k * 100_000_000))
                            .build()
                            .unwrap(),
                    )
                    .unwrap();
                recorder
                    .lookup(
                        &tree,
                        "odom",
                        "camera_link",
                        Stamp::from_nanos(k * 100_000_000),
                    )
                    .unwrap();
                recorder.flush().unwrap();
            }
        }
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        bytes
    })
}

/// Where each message header's length field is: after the 12-byte stream header, each
/// message is an 8-byte kind, an 8-byte length and the payload.
fn length_fields(bytes: &[u8]) -> Vec<usize> {
    let mut fields = Vec::new();
    let mut pos = 12;
    while pos + 16 <= bytes.len() {
        let kind = u64::from_le_bytes(bytes[pos..pos + 8].try_into().unwrap());
        let len = u64::from_le_bytes(bytes[pos + 8..pos + 16].try_into().unwrap()) as usize;
        fields.push(pos + 8);
        pos += 16 + len;
        if kind == 0 {
            break; // the end message; the stream footer follows
        }
    }
    fields
}

fn read_all_of(bytes: &[u8]) {
    let name = Path::new("damaged.rrd");
    if let Ok(recording) = read_recording_bytes(name, bytes) {
        let report = recording.report();
        // Damage can only lose rows: the file holds three lookups.
        assert!(report.lookups <= 3, "{}", report.lookups);
        let _ = recording.evidence_record(name);
    }
}

fn recording_bytes() -> &'static [u8] {
    recording()
}

#[test]
fn the_undamaged_recording_reads_whole() {
    let recording = read_recording_bytes(Path::new("whole.rrd"), recording_bytes()).unwrap();
    assert!(recording.truncation.is_none());
    assert_eq!(recording.lookups.len(), 3);
    assert!(length_fields(recording_bytes()).len() > 5);
    assert!(inspect::read_recording_bytes(Path::new("x"), &recording_bytes()[..12]).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn flipped_bytes_never_panic(flips in prop::collection::vec((any::<prop::sample::Index>(), 1_u8..=255), 1..24)) {
        let mut bytes = recording_bytes().to_vec();
        for (index, mask) in flips {
            let i = index.index(bytes.len());
            bytes[i] ^= mask;
        }
        read_all_of(&bytes);
    }

    #[test]
    fn any_message_length_never_panics(which in any::<prop::sample::Index>(), len in any::<u64>(), small in 0_u64..4096) {
        let mut bytes = recording_bytes().to_vec();
        let fields = length_fields(&bytes);
        let at = fields[which.index(fields.len())];
        for value in [len, small] {
            bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
            read_all_of(&bytes);
        }
    }

    #[test]
    fn random_bytes_behind_a_valid_header_never_panic(tail in prop::collection::vec(any::<u8>(), 0..2048)) {
        let mut bytes = recording_bytes()[..12].to_vec();
        bytes.extend_from_slice(&tail);
        read_all_of(&bytes);
    }

    #[test]
    fn a_cut_and_damaged_file_never_panics(cut in any::<prop::sample::Index>(), flip in any::<prop::sample::Index>()) {
        let whole = recording_bytes();
        let mut bytes = whole[..cut.index(whole.len())].to_vec();
        if !bytes.is_empty() {
            let i = flip.index(bytes.len());
            bytes[i] ^= 0x5a;
        }
        read_all_of(&bytes);
    }
}
