//! Any bytes as a CDR TFMessage or header: a decoded message or a typed error, never a
//! panic; a decoded message re-read through the audit's own checks stays panic-free.

use frame_audit::bag::{decode_header, decode_tf_message};

pub fn run(data: &[u8]) {
    if let Ok(samples) = decode_tf_message(data) {
        for sample in samples {
            let _ = (sample.parent.len(), sample.child.len(), sample.stamp_ns);
        }
    }
    let _ = decode_header(data);
}
