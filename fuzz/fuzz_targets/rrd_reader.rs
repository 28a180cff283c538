//! The body is shared with the seed replay on stable (`tests/fuzz_seeds.rs`). Built with
//! `--features rerun`: `cargo +nightly fuzz run rrd_reader --features rerun`.
//!
//! The reader skips a message on which Rerun's Arrow decoder panics inside `catch_unwind`.
//! libfuzzer-sys's panic hook aborts on every panic, caught or not, so the hook is replaced
//! by one that only prints: a panic the reader catches is its documented behaviour, one it
//! does not still unwinds into libfuzzer-sys, which aborts and reports the input.
#![no_main]

use std::sync::Once;

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/fuzz/rrd_reader.rs"]
mod body;

static HOOK: Once = Once::new();

fuzz_target!(|data: &[u8]| {
    HOOK.call_once(|| std::panic::set_hook(Box::new(|info| eprintln!("{info}"))));
    body::run(data);
});
