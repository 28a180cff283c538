//! Any bytes as a recording, and any bytes behind a valid rrd stream header (so random
//! input gets past the magic to the message framing, Rerun's decoder and the tables): the
//! reader must return a recording or a typed error, never panic, and never allocate more
//! than the input allows. Built with `--features rerun`:
//! `cargo +nightly fuzz run rrd_reader --features rerun -- -max_total_time=30`.
//!
//! The reader skips a message on which Rerun's Arrow decoder panics (arrow-ipc 58 asserts
//! on some corrupt buffers) inside `catch_unwind`. libfuzzer-sys's panic hook aborts on
//! every panic, caught or not, so the hook is replaced by one that only prints: a panic
//! the reader catches is its documented behaviour, one it does not still unwinds into
//! libfuzzer-sys, which aborts and reports the input.
#![no_main]

use std::path::Path;
use std::sync::Once;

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

static HOOK: Once = Once::new();

fuzz_target!(|data: &[u8]| {
    HOOK.call_once(|| std::panic::set_hook(Box::new(|info| eprintln!("{info}"))));
    read(data);
    let mut with_header = STREAM_HEADER.to_vec();
    with_header.extend_from_slice(data);
    read(&with_header);
});
