//! The record of an operation that failed before producing a chain.

use super::chain_record::ChainRecord;
use crate::frame::{FrameId, Stamp};

/// The record of an operation that failed before producing a chain.
pub(crate) fn failure_record(
    kind: &'static str,
    target: FrameId,
    source: FrameId,
    query: Stamp,
    error: String,
) -> ChainRecord {
    ChainRecord {
        kind,
        target,
        source,
        query,
        hops: Vec::new(),
        findings: Vec::new(),
        error: Some(error),
        error_is_finding: true,
        waited_ns: None,
        lookup_seq: 0,
        first_step: 0,
        call_seq: 0,
        residual_tolerance_m: f64::INFINITY,
        probe_m: [0.0; 3],
        tree_query: None,
        category: None,
        own_query: None,
        expected_m: None,
    }
}
