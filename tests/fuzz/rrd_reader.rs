//! Any bytes as a recording, and any bytes behind a valid rrd stream header (so random
//! input gets past the magic to the message framing, Rerun's decoder and the tables): the
//! reader must return a recording or a typed error, never panic, and never allocate more
//! than the input allows. Needs the `rerun` feature: in the fuzz crate
//! `cargo +nightly fuzz run rrd_reader --features rerun -- -max_total_time=30`.
//!
//! The reader skips a message on which Rerun's Arrow decoder panics (arrow-ipc 58 asserts
//! on some corrupt buffers) inside `catch_unwind`: such a panic is the reader's documented
//! behaviour, not a finding (the fuzz target's panic hook lets it through).

use std::path::Path;

use frame_audit::inspect::read_recording_bytes;

/// `RRF2`, Rerun 0.36.3, LZ4, protobuf: the header every frame-audit recording starts with.
const STREAM_HEADER: [u8; 12] = [
    b'R', b'R', b'F', b'2', 0x00, 0x24, 0x03, 0x00, 0x01, 0x02, 0x00, 0x00,
];

fn read(bytes: &[u8]) {
    if let Ok(recording) = read_recording_bytes(Path::new("fuzz.rrd"), bytes) {
        let _ = recording.report();
        let _ = recording.evidence_record(Path::new("fuzz.rrd"));
    }
}

pub fn run(data: &[u8]) {
    read(data);
    let mut with_header = STREAM_HEADER.to_vec();
    with_header.extend_from_slice(data);
    read(&with_header);
}
