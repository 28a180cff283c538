//! A chain's hops measured: the probe pushed through each hop and through the
//! reference, the partial transform's origin and axes, and each edge's check values.

use nalgebra::{Matrix3, Vector3};

use super::chain_record::{HopRecord, TreeHop};
use crate::frame::{FrameId, Stamp};
use crate::transform::Transform;
use crate::tree::HopDirection;

pub(crate) fn rows_of(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (Vector3::from(a) - Vector3::from(b)).norm()
}

/// The hop's view of one edge of a chain, with its check values.
pub(super) struct HopInput<'a> {
    pub(super) transform: &'a Transform,
    pub(super) parent: FrameId,
    pub(super) child: FrameId,
    pub(super) direction: HopDirection,
    pub(super) edge_stamp: Stamp,
    pub(super) factor: Option<f64>,
    pub(super) parent_from_child: Transform,
    pub(super) tree: Option<TreeHop>,
}

/// Pushes the probe through `hops` (application order) and through `reference` (same
/// frames), and measures each edge.
pub(super) fn hop_records(
    hops: &[HopInput<'_>],
    reference: Option<&[Transform]>,
    probe_m: [f64; 3],
    query: Stamp,
) -> Vec<HopRecord> {
    let mut point = probe_m;
    let mut reference_point = reference.map(|_| probe_m);
    let mut partial: Option<Transform> = None;
    hops.iter()
        .enumerate()
        .map(|(k, hop)| {
            let t = hop.transform;
            point = t.apply_point(point);
            if let (Some(r), Some(edge)) = (
                reference_point.as_mut(),
                reference.and_then(|reference| reference.get(k)),
            ) {
                *r = edge.apply_point(*r);
            }
            // The partial transform into_k_from_source, composed in metres (the hops
            // chain by construction, so the fallback is never taken).
            let into_k_from_source = match &partial {
                None => t.clone(),
                Some(below) => t.compose(below).unwrap_or_else(|_| t.clone()),
            };
            let origin = into_k_from_source.apply_point([0.0; 3]);
            let axes = [
                into_k_from_source.apply_vector([1.0, 0.0, 0.0]),
                into_k_from_source.apply_vector([0.0, 1.0, 0.0]),
                into_k_from_source.apply_vector([0.0, 0.0, 1.0]),
            ];
            partial = Some(into_k_from_source);
            let r = t.linear();
            HopRecord {
                into: t.into_frame(),
                from: t.from_frame(),
                parent: hop.parent,
                child: hop.child,
                direction: hop.direction,
                unit: t.unit(),
                authority: t.authority().cloned(),
                is_static: t.is_static(),
                edge_stamp: hop.edge_stamp,
                factor: hop.factor,
                parent_from_child_rows: rows_of(hop.parent_from_child.linear()),
                parent_from_child_m: hop.parent_from_child.translation_m().into(),
                point_m: point,
                reference_m: reference_point,
                residual_m: reference_point.map(|r| distance(point, r)),
                partial_origin_m: origin,
                partial_axes: axes,
                determinant: r.determinant(),
                orthonormality: (r.transpose() * r - Matrix3::identity()).norm(),
                translation_length_m: t.translation_m().norm(),
                age_s: (!t.is_static()).then(|| query.nanos_since(t.stamp()) as f64 * 1e-9),
                tree: hop.tree,
                own_reference: None,
            }
        })
        .collect()
}
