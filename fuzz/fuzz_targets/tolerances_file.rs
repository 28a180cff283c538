//! The body is shared with the seed replay on stable (`tests/fuzz_seeds.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/fuzz/tolerances_file.rs"]
mod body;

fuzz_target!(|data: &[u8]| body::run(data));
