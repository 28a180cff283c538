//! The checks of [`crate::check::audit_edge`] on each edge of the chain, as stored:
//! when two hypotheses explain the points equally well, the one on an edge whose own
//! checks fail (a 450 m camera mount, an optical frame without its rotation) is the likelier
//! culprit, and is ranked first.

use super::chain::Chain;
use crate::check::{self, Severity, Tolerances};
use crate::transform::Transform;

/// For each hop of `chain`, the names of the checks that warn or fail on its edge's
/// stored value (empty when the edge passes, or when its value cannot be rebuilt as a
/// transform, which the tree would not have stored).
pub(crate) fn failing_checks(chain: &Chain, tolerances: &Tolerances) -> Vec<Vec<&'static str>> {
    chain
        .edges
        .iter()
        .map(|edge| {
            // The value is in metres; the checks read the numbers in the declared unit.
            let per_unit = edge.unit.meters_per_unit();
            let given = edge.value.translation_m.map(|m| m / per_unit);
            let transform = Transform::builder(edge.parent, edge.child)
                .quat_xyzw(edge.value.rotation_xyzw)
                .translation(given, edge.unit)
                .build();
            let Ok(transform) = transform else {
                return Vec::new();
            };
            let mut names: Vec<&'static str> = check::audit_edge(&transform, tolerances)
                .iter()
                .filter(|f| f.severity >= Severity::Warn)
                .map(|f| f.check.name())
                .collect();
            names.dedup();
            names
        })
        .collect()
}
