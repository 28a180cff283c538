//! The record of a chain of the caller's own transforms (a chain, a composition, a
//! check, a known point).

use super::chain_findings::chain_findings;
use super::chain_record::ChainRecord;
use super::hop_records::{HopInput, hop_records};
use crate::check::{Finding, Tolerances};
use crate::frame::Stamp;
use crate::transform::Transform;
use crate::tree::HopDirection;

/// A chain of the caller's own transforms to record.
pub(crate) struct OwnChain<'a> {
    /// `"chain"`, `"compose"`, `"check"` or `"known_point"`.
    pub(crate) kind: &'static str,
    /// The chain, composed (the caller has checked that it composes).
    pub(crate) composed: &'a Transform,
    /// The chain in composition order.
    pub(crate) chain: &'a [Transform],
    /// A reference chain with the same frames, for the residual per hop.
    pub(crate) reference: Option<&'a [Transform]>,
    /// The time to check the stamps against.
    pub(crate) query: Option<Stamp>,
    /// The point pushed through, in the chain's source frame.
    pub(crate) probe_m: [f64; 3],
}

/// Builds the record of a chain of the caller's own transforms.
pub(crate) fn chain_record(
    own: OwnChain<'_>,
    extra_findings: Vec<Finding>,
    tolerances: &Tolerances,
) -> ChainRecord {
    let OwnChain {
        kind,
        composed,
        chain,
        reference,
        query,
        probe_m,
    } = own;
    let inputs: Vec<HopInput<'_>> = chain
        .iter()
        .rev()
        .map(|t| HopInput {
            transform: t,
            parent: t.into_frame(),
            child: t.from_frame(),
            direction: HopDirection::Up,
            edge_stamp: t.stamp(),
            factor: None,
            parent_from_child: t.clone(),
            tree: None,
        })
        .collect();
    let reference_applied: Option<Vec<Transform>> =
        reference.map(|r| r.iter().rev().cloned().collect());
    let query_stamp =
        query.unwrap_or_else(|| chain.iter().map(Transform::stamp).max().unwrap_or_default());
    let mut hops = hop_records(&inputs, reference_applied.as_deref(), probe_m, query_stamp);
    if let Some(reference_applied) = reference_applied {
        for (hop, reference) in hops.iter_mut().zip(reference_applied) {
            hop.own_reference = Some(reference);
        }
    }
    let mut findings = chain_findings(chain, reference, query, tolerances);
    findings.extend(extra_findings);
    ChainRecord {
        kind,
        target: composed.into_frame(),
        source: composed.from_frame(),
        query: query_stamp,
        hops,
        findings,
        error: None,
        error_is_finding: true,
        waited_ns: None,
        lookup_seq: 0,
        first_step: 0,
        call_seq: 0,
        residual_tolerance_m: tolerances.nominal_m,
        probe_m,
        tree_query: None,
        category: None,
        own_query: query,
        expected_m: None,
    }
}
