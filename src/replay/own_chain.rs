//! Replaying a chain of the caller's own (a check, a composition, an inverse, a
//! known-point check): its transforms rebuilt from their exact values, with the reference
//! chain and the expected point the evidence keeps.

use crate::evidence::LookupEvidence;
use crate::evidence::{EdgeEvidence, HopSource, PoseEvidence, SampleEvidence};
use crate::frame::{LengthUnit, Stamp};
use crate::record::replayed::{self, ReplayedChain};
use crate::record::{Recorder, RecorderOptions};
use crate::transform::Transform;

use super::rebuild;

/// The rows of a rotation given as a unit quaternion `[x, y, z, w]`.
fn rows_of_quat([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
    let m = q.to_rotation_matrix();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// The one sample of a hop of the caller's own, and whether it is static.
fn own_sample(edge: &EdgeEvidence) -> Result<(SampleEvidence, bool), String> {
    match edge.source {
        HopSource::Static(s) => Ok((s, true)),
        HopSource::Exact(s) => Ok((s, false)),
        HopSource::Between { .. } => {
            Err("an interpolated hop in a chain of the caller's own".to_owned())
        }
    }
}

/// A transform of the caller's own, `edge.parent_from_child`, rebuilt from its exact
/// values: the linear part as given (`linear_rows`, which may be no rotation; the pose's
/// rotation when a record has none), the translation in metres, at the stamp of the
/// edge's sample.
fn own_transform(
    edge: &EdgeEvidence,
    linear_rows: Option<[[f64; 3]; 3]>,
    pose: PoseEvidence,
    unit: LengthUnit,
    authority: Option<&str>,
) -> Result<Transform, String> {
    let rows = linear_rows.unwrap_or_else(|| rows_of_quat(pose.quat_xyzw));
    let translation_m = pose.translation_m;
    let (sample, is_static) = own_sample(edge)?;
    let stamp_ns = sample.stamp_ns;
    let mut builder = Transform::builder(edge.parent.as_str(), edge.child.as_str())
        .matrix3_row_major(rows)
        .translation(translation_m.map(|m| rebuild::given_for(unit, m)), unit)
        .stamp(Stamp::from_nanos(stamp_ns));
    if is_static {
        builder = builder.static_edge();
    }
    if let Some(authority) = authority {
        builder = builder.authority(authority);
    }
    builder
        .build()
        .map_err(|e| format!("its transforms cannot be rebuilt: {e}"))
}

/// The caller's own transforms of a recorded chain, in composition order.
fn own_chain(lookup: &LookupEvidence) -> Result<Vec<Transform>, String> {
    lookup
        .edges
        .iter()
        .rev()
        .map(|edge| {
            let (sample, _) = own_sample(edge)?;
            own_transform(
                edge,
                sample.linear_rows,
                sample.pose,
                edge.unit,
                edge.authority.as_deref(),
            )
        })
        .collect()
}

/// The reference chain a chain of the caller's own was audited against, in composition
/// order, or `None` when it had none.
fn own_reference(lookup: &LookupEvidence) -> Result<Option<Vec<Transform>>, String> {
    if lookup.edges.iter().all(|e| e.reference.is_none()) {
        if lookup
            .output
            .as_ref()
            .is_some_and(|o| !o.residual_per_hop_m.is_empty())
        {
            // Recorded by a frame-audit that did not keep the reference chain.
            return Err("its reference chain is not in the evidence".to_owned());
        }
        return Ok(None);
    }
    lookup
        .edges
        .iter()
        .rev()
        .map(|edge| {
            let reference = edge.reference.ok_or_else(|| {
                format!(
                    "the hop {} -> {} has no reference value",
                    edge.parent, edge.child
                )
            })?;
            own_transform(
                edge,
                reference.linear_rows,
                reference.parent_from_child,
                reference.unit,
                None,
            )
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// One chain of the caller's own (a known-point check too), replayed.
pub(super) fn replay_own(
    lookup: &LookupEvidence,
    kind: &'static str,
    options: &RecorderOptions,
    seq: i64,
) -> Result<(replayed::ChainRecord, LookupEvidence), String> {
    if lookup.edges.is_empty() {
        return Err(match &lookup.error {
            Some(error) => format!("it failed ({error}): no transforms to rebuild"),
            None => "it holds no transforms".to_owned(),
        });
    }
    let output = lookup.output.as_ref();
    let chain = own_chain(lookup)?;
    let reference = own_reference(lookup)?;
    let probe_m = output.map_or(options.probe_m, |o| o.probe_in_source_m);
    let _quiet = crate::observe::Quiet::enter();
    let composed = match kind {
        "inverse" => chain.first().map(Transform::rigid_inverse),
        _ => crate::check::compose_chain(&chain).ok(),
    }
    .ok_or_else(|| "its transforms do not compose".to_owned())?;
    let (expected_m, extra_findings) = if kind == "known_point" {
        let expected = output.and_then(|o| o.expected_in_target_m).ok_or_else(|| {
            "its known point's expected position is not in the evidence".to_owned()
        })?;
        let report = crate::check::known_point(
            &chain,
            probe_m,
            expected,
            reference.as_deref(),
            &options.tolerances,
        )
        .map_err(|e| format!("its known-point check does not run: {e}"))?;
        (Some(expected), report.findings)
    } else {
        (None, Vec::new())
    };
    Ok(replayed::replayed_chain(
        ReplayedChain {
            kind,
            composed: &composed,
            chain: &chain,
            reference: reference.as_deref(),
            query: lookup.query.checked_at_ns.map(Stamp::from_nanos),
            probe_m,
            expected_m,
            extra_findings,
            category: lookup.failures.iter().find_map(|f| f.category),
        },
        options,
        seq,
    ))
}

/// A replayed known-point check's point and where the chain puts it, drawn as the
/// recorder's `known_point` draws them.
pub(super) fn log_known_point(recorder: &Recorder, evidence: &LookupEvidence, stamp: Stamp) {
    let Some(output) = &evidence.output else {
        return;
    };
    let Some(expected_m) = output.expected_in_target_m else {
        return;
    };
    let target = evidence.query.target.as_str();
    let _ = recorder.log_target("known point", target, expected_m, stamp);
    let _ = recorder.log_observed(
        "where the chain puts it",
        target,
        output.probe_in_target_m,
        stamp,
    );
}
