//! The record of a check function's result in user code: its findings, no hops.

use super::chain_record::ChainRecord;
use crate::check::Finding;
use crate::frame::FrameId;
use crate::transform::Transform;

/// The record of a check result computed by a check function in user code: the check's
/// own findings, no hops.
pub(crate) fn check_record(
    kind: &'static str,
    subjects: &[Transform],
    findings: Result<&[Finding], String>,
) -> Option<ChainRecord> {
    let (target, source) = match (subjects.first(), subjects.last()) {
        (Some(first), Some(last)) => (first.into_frame(), last.from_frame()),
        // An empty chain: the check's error says so.
        _ => {
            let none = FrameId::new("<empty chain>").ok()?;
            (none, none)
        }
    };
    let query = subjects
        .iter()
        .map(Transform::stamp)
        .max()
        .unwrap_or_default();
    let (findings, error) = match findings {
        Ok(findings) => (findings.to_vec(), None),
        Err(error) => (Vec::new(), Some(error)),
    };
    Some(ChainRecord {
        kind,
        target,
        source,
        query,
        hops: Vec::new(),
        findings,
        error,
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
    })
}
