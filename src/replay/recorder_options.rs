//! The options of a recorder that replays a record as it was recorded.

use std::sync::Arc;

use crate::check::Tolerances;
use crate::evidence::EvidenceRecord;
use crate::record::RecorderOptions;
use crate::tree::FrameTree;

/// Options for a recorder that replays `record`: its tolerances (or `tolerances`), its
/// probe point, its seed, and a nominal tree when its residuals had one.
pub fn recorder_options(
    record: &EvidenceRecord,
    tolerances: Option<&Tolerances>,
) -> RecorderOptions {
    let configuration = &record.configuration;
    RecorderOptions {
        tolerances: tolerances
            .cloned()
            .unwrap_or_else(|| configuration.tolerances.clone()),
        probe_m: configuration.probe_m,
        // Each lookup gets its own nominal tree; this one only says there is a reference.
        nominal: configuration
            .reference
            .as_ref()
            .map(|_| Arc::new(FrameTree::new())),
        seed: record.seed,
        ..RecorderOptions::default()
    }
}
