//! The record of a traced tree lookup, with each hop against the nominal tree's value of
//! the same edge.

use super::chain_findings::chain_findings;
use super::chain_record::{ChainRecord, TreeHop, TreeQuery};
use super::hop_records::{HopInput, hop_records};
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::Transform;
use crate::tree::{FrameTree, HopDirection, HopSamples, LookupTime, LookupTrace, Pose};

/// The reference hop for each hop of a trace: the nominal tree's value of the same edge
/// (same parent and child) at the lookup's time when it has one, else the hop itself. An
/// edge with no nominal value is assumed right, so the residual jumps only where an edge
/// departs from its nominal value.
/// A reference hop, and the nominal edge's exact value and unit when the nominal holds it.
type ReferenceHop = (Transform, Option<(Pose, LengthUnit)>);

/// Each reference hop comes with the nominal edge's exact value and unit (for the
/// evidence), when the nominal tree holds the edge.
fn reference_hops(
    trace: &LookupTrace,
    applied: &[Transform],
    nominal: Option<&FrameTree>,
) -> Option<Vec<ReferenceHop>> {
    let nominal = nominal?;
    Some(
        trace
            .hops
            .iter()
            .zip(applied)
            .map(|(hop, own)| {
                let same_edge = nominal.parent_of(hop.child).ok().flatten() == Some(hop.parent);
                // Traced, so the evidence holds the nominal edge's own stored value.
                let nominal_edge = same_edge
                    .then(|| {
                        nominal
                            .lookup_traced(
                                hop.into_frame(),
                                hop.from_frame(),
                                LookupTime::At(trace.stamp),
                            )
                            .ok()
                    })
                    .flatten();
                match nominal_edge {
                    Some(n) => {
                        let exact = n.hops.first().map(|h| (h.parent_from_child, h.unit));
                        (
                            n.transform
                                .with_stamp(own.stamp())
                                .with_static(own.is_static()),
                            exact,
                        )
                    }
                    None => (own.clone(), None),
                }
            })
            .collect(),
    )
}

/// Builds the record of a traced tree lookup; stamps are checked against `data_time` (the
/// lookup's own time, or the time of the data a latest lookup was used for).
pub(crate) fn lookup_record(
    trace: &LookupTrace,
    target: FrameId,
    source: FrameId,
    data_time: Stamp,
    options: &crate::record::RecorderOptions,
    check_stamps: bool,
) -> ChainRecord {
    let (nominal, probe_m, tolerances) = (
        options.nominal.as_deref(),
        options.probe_m,
        &options.tolerances,
    );
    let applied: Vec<Transform> = trace.hops.iter().map(|h| h.transform()).collect();
    let reference_exact = reference_hops(trace, &applied, nominal);
    let exact_of = |k: usize| {
        reference_exact
            .as_ref()
            .and_then(|r| r.get(k))
            .and_then(|(_, exact)| *exact)
    };
    let inputs: Vec<HopInput<'_>> = trace
        .hops
        .iter()
        .zip(&applied)
        .enumerate()
        .map(|(k, (hop, transform))| {
            let (edge_stamp, factor) = match hop.samples {
                HopSamples::Static { stamp } | HopSamples::Exact { stamp } => (stamp, None),
                HopSamples::Between { factor, .. } => (hop.stamp, Some(factor)),
            };
            let parent_from_child = match hop.direction {
                HopDirection::Up => transform.clone(),
                HopDirection::Down => transform.rigid_inverse(),
            };
            HopInput {
                transform,
                parent: hop.parent,
                child: hop.child,
                direction: hop.direction,
                edge_stamp,
                factor,
                parent_from_child,
                tree: Some(TreeHop {
                    samples: hop.samples,
                    parent_from_child: hop.parent_from_child,
                    reference: exact_of(k),
                }),
            }
        })
        .collect();
    let reference: Option<Vec<Transform>> =
        reference_exact.map(|r| r.into_iter().map(|(t, _)| t).collect());
    let hops = hop_records(&inputs, reference.as_deref(), probe_m, data_time);
    let composition_order: Vec<Transform> = applied.into_iter().rev().collect();
    let reference_composition_order: Option<Vec<Transform>> =
        reference.map(|r| r.into_iter().rev().collect());
    let findings = if composition_order.is_empty() {
        Vec::new()
    } else {
        chain_findings(
            &composition_order,
            reference_composition_order.as_deref(),
            check_stamps.then_some(data_time),
            tolerances,
        )
    };
    ChainRecord {
        kind: "lookup",
        target,
        source,
        query: data_time,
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
        // The caller says when it asked; `Latest` until it does.
        tree_query: Some(Box::new(TreeQuery {
            at: LookupTime::Latest,
            time_travel: None,
            evaluated_at: Some(trace.stamp),
            checks_stamps: check_stamps,
            answer: trace.transform.quat_xyzw().ok().map(|rotation_xyzw| Pose {
                rotation_xyzw,
                translation_m: trace.transform.translation_m().into(),
            }),
        })),
        category: None,
        own_query: None,
        expected_m: None,
    }
}
