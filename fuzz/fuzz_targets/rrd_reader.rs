//! Any bytes as a recording, and any bytes behind a valid rrd stream header (so random
//! input gets past the magic to the message framing, Rerun's decoder and the tables): the
//! reader must return a recording or a typed error, never panic, and never allocate more
//! than the input allows. Built with `--features rerun` (Rerun is heavy: see fuzz/README).
#![no_main]

use std::path::Path;

use frame_audit::inspect::read_recording_bytes;
use libfuzzer_sys::fuzz_target;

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

fuzz_target!(|data: &[u8]| {
    read(data);
    let mut with_header = STREAM_HEADER.to_vec();
    with_header.extend_from_slice(data);
    read(&with_header);
});
