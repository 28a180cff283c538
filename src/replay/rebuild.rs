//! The tree a recorded lookup saw, rebuilt from its exact edges: each sample it used, at
//! its stamp, with the edge's unit, static flag and authority, stored bit for bit.

use std::sync::Arc;

use crate::evidence::{EdgeEvidence, HopSource, LookupEvidence, SampleEvidence};
use crate::frame::{LengthUnit, Stamp};
use crate::tree::{EdgeSample, EdgeSpec, FrameTree, TreeError};

/// The translation to give in `unit` so that the tree, converting it to metres, stores
/// exactly `meters`: the plain conversion, or the nearest float that lands on it (division
/// by 1000 does not always invert multiplication by 1000). A recorded sample's metres
/// came from such a conversion, so one exists; otherwise the nearest is taken.
pub(super) fn given_for(unit: LengthUnit, meters: f64) -> f64 {
    if unit == LengthUnit::Meter {
        return meters;
    }
    let mut given = unit.from_meters(meters);
    for _ in 0..8 {
        let back = unit.to_meters(given);
        if back == meters || !given.is_finite() {
            break;
        }
        // Step one ulp towards the target (the conversion is monotonic).
        let bits = given.to_bits();
        let up = (back < meters) == (given > 0.0);
        given = f64::from_bits(if up { bits + 1 } else { bits - 1 });
    }
    given
}

fn samples_of(edge: &EdgeEvidence) -> Vec<SampleEvidence> {
    match edge.source {
        HopSource::Static(s) | HopSource::Exact(s) => vec![s],
        HopSource::Between { earlier, later, .. } => vec![earlier, later],
    }
}

/// Inserts the samples of `edges` into `tree` (a sample two hops share goes in once).
fn insert_edges<'a>(
    tree: &FrameTree,
    edges: impl IntoIterator<Item = (&'a EdgeEvidence, Vec<SampleEvidence>)>,
) -> Result<(), TreeError> {
    let mut inserted: Vec<(&str, &str, i64)> = Vec::new();
    for (edge, samples) in edges {
        let handle = tree.edge_handle(
            edge.parent.as_str(),
            edge.child.as_str(),
            EdgeSpec {
                unit: edge.unit,
                authority: edge.authority.as_deref().map(Arc::from),
                is_static: edge.is_static,
            },
        )?;
        for sample in samples {
            let key = (edge.parent.as_str(), edge.child.as_str(), sample.stamp_ns);
            if inserted.contains(&key) {
                continue;
            }
            inserted.push(key);
            tree.insert(
                &handle,
                &EdgeSample {
                    stamp: Stamp::from_nanos(sample.stamp_ns),
                    rotation_xyzw: sample.pose.quat_xyzw,
                    translation: sample.pose.translation_m.map(|m| given_for(edge.unit, m)),
                },
            )?;
        }
    }
    Ok(())
}

/// The tree holding exactly the samples `lookup` used.
pub(super) fn tree_of(lookup: &LookupEvidence) -> Result<FrameTree, TreeError> {
    let tree = FrameTree::new();
    insert_edges(&tree, lookup.edges.iter().map(|e| (e, samples_of(e))))?;
    Ok(tree)
}

/// The nominal tree holding the reference value of each edge that had one, as a static
/// edge (the value it had at the evaluation time).
pub(super) fn nominal_of(lookup: &LookupEvidence) -> Result<FrameTree, TreeError> {
    let tree = FrameTree::new();
    let references: Vec<(EdgeEvidence, SampleEvidence)> = lookup
        .edges
        .iter()
        .filter_map(|e| {
            let reference = e.reference?;
            let edge = EdgeEvidence {
                unit: reference.unit,
                is_static: true,
                authority: None,
                ..e.clone()
            };
            let sample = SampleEvidence {
                stamp_ns: 0,
                pose: reference.parent_from_child,
                linear_rows: None,
            };
            Some((edge, sample))
        })
        .collect();
    insert_edges(&tree, references.iter().map(|(e, s)| (e, vec![*s])))?;
    Ok(tree)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_length_in_another_unit_lands_on_the_same_metres() {
        for unit in [
            LengthUnit::Millimeter,
            LengthUnit::Centimeter,
            LengthUnit::Inch,
            LengthUnit::Foot,
        ] {
            // A stored length is always some given length converted (not every f64 is
            // one: near a power of two the conversion skips some).
            for given in [
                0.1,
                0.123456789012345,
                0.3,
                1e-9,
                -2.5831,
                12.5,
                120.75,
                310.0,
            ] {
                let meters = unit.to_meters(given);
                assert_eq!(
                    unit.to_meters(given_for(unit, meters)),
                    meters,
                    "{unit:?} {given}"
                );
            }
        }
    }
}
