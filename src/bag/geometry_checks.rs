//! The library's own geometry checks ([`crate::check::audit_edge`]: determinant,
//! orthonormality, inverse round trip, distance preservation, unit plausibility, the
//! optical convention) on the bag's samples.
//!
//! A sample built from a finite quaternion that tf2 accepts is normalised into an exact
//! rotation, so the rigidity checks can only fail on the translation's size (unit
//! plausibility) or on the rotation of an optical frame pair. The audit therefore runs the
//! full check on the first sample of each edge, on every static sample, on every sample of
//! an edge that names an optical frame, and on any sample longer than the robot's extent:
//! the same findings as checking every sample, at a fraction of the cost.

use super::cdr::TransformSample;
use super::edge::EdgeState;
use super::finding::{BagCheck, FindingSet};
use super::options::BagOptions;
use crate::check::{CheckKind, Severity, audit_edge, optical_coverage};
use crate::frame::Stamp;
use crate::transform::Transform;

/// Runs the geometry checks on one accepted sample when it could produce a finding.
pub(crate) fn observe(
    edge: &EdgeState,
    sample: &TransformSample<'_>,
    log_ns: i64,
    options: &BagOptions,
    findings: &mut FindingSet,
) {
    let [x, y, z] = sample.translation_m;
    let long = (x * x + y * y + z * z).sqrt() > options.tolerances.robot_extent_m;
    if !(edge.count <= 1 || edge.is_static || edge.geometry_every_sample || long) {
        return;
    }
    let mut builder = Transform::builder(sample.parent, sample.child)
        .quat_xyzw(sample.rotation_xyzw)
        .translation_m(sample.translation_m)
        .stamp(Stamp::from_nanos(sample.stamp_ns));
    if edge.is_static {
        builder = builder.static_edge();
    }
    // Refused samples never get here; what remains (a name that is only slashes, or "/a"
    // against "a") is reported by the structure checks.
    let Ok(transform) = builder.build() else {
        return;
    };
    for finding in audit_edge(&transform, &options.tolerances) {
        if matches!(finding.check, CheckKind::Finite | CheckKind::QuaternionNorm) {
            continue; // the sample checks judge these with tf2's thresholds
        }
        let topic = &edge.topic;
        findings.add(
            BagCheck::Geometry(finding.check),
            finding.severity,
            &edge.parent,
            &edge.child,
            log_ns,
            finding.measured,
            || format!("{} (on {topic})", finding.message),
        );
    }
}

/// The optical frames of the bag's tree the optical check does not judge, one
/// informational finding each, with the reason ([`optical_coverage`]).
pub(crate) fn optical_not_judged(edges: &[EdgeState], findings: &mut FindingSet) {
    let coverage = optical_coverage(edges.iter().map(|e| (e.parent.as_str(), e.child.as_str())));
    for skipped in &coverage.skipped {
        let parent = skipped.parent.as_deref().unwrap_or("");
        let seen = edges
            .iter()
            .filter(|e| e.child == skipped.frame || e.parent == skipped.frame);
        let first = seen.clone().map(|e| e.first_log_ns).min().unwrap_or(0);
        let last = seen.map(|e| e.last_log_ns).max().unwrap_or(first);
        findings.add_many(
            BagCheck::OpticalNotJudged,
            Severity::Info,
            parent,
            &skipped.frame,
            1,
            (first, last),
            0.0,
            || format!("{} ({})", skipped.message, skipped.reason.name()),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_skipped_optical_frame_is_one_informational_finding() {
        let edges = [
            EdgeState::new(
                "camera_link",
                "camera_color_optical_frame",
                true,
                "/tf_static",
            ),
            EdgeState::new(
                "camera_color_optical_frame",
                "camera_depth_optical_frame",
                true,
                "/tf_static",
            ),
        ];
        let mut findings = FindingSet::default();
        optical_not_judged(&edges, &mut findings);
        let findings = findings.into_sorted();
        assert_eq!(findings.len(), 1, "{findings:#?}");
        assert_eq!(findings[0].check.name(), "optical_not_judged");
        assert_eq!(findings[0].child, "camera_depth_optical_frame");
        assert_eq!(findings[0].parent, "camera_color_optical_frame");
        assert_eq!(findings[0].severity, Severity::Info);
        assert!(findings[0].message.contains("optical_parent"));
    }
}
