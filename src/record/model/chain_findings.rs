//! The findings of an audited chain: the edge checks, the chain checks, and each edge
//! against its reference.

use crate::check::{self, Finding, Tolerances};
use crate::frame::Stamp;
use crate::transform::Transform;

/// The findings for an audited chain (composition order): every check on every edge, the
/// chain checks at the query time, and each edge against its reference edge, if any.
pub(crate) fn chain_findings(
    chain: &[Transform],
    reference: Option<&[Transform]>,
    query: Option<Stamp>,
    tolerances: &Tolerances,
) -> Vec<Finding> {
    let mut findings = check::audit_chain(chain, query, tolerances).unwrap_or_default();
    if let Some(reference) = reference {
        let expected: Vec<Option<Transform>> = reference.iter().cloned().map(Some).collect();
        findings.extend(check::nominal_chain(chain, &expected, tolerances).unwrap_or_default());
    }
    findings
}
