//! Any bytes after the MCAP magic: the bag reader and the whole audit must return a report
//! or a typed error, never panic, and never allocate more than the input allows.

use frame_audit::bag::{BagOptions, audit_mcap_bytes};

pub fn run(data: &[u8]) {
    let options = BagOptions::default();
    // As given (the seed corpus holds real bags), and behind the magic so random bytes get
    // past the first check.
    let _ = audit_mcap_bytes("fuzz.mcap", data, &options);
    let mut with_magic = b"\x89MCAP0\r\n".to_vec();
    with_magic.extend_from_slice(data);
    if let Ok(report) = audit_mcap_bytes("fuzz.mcap", &with_magic, &options) {
        let _ = report.to_string();
    }
}
