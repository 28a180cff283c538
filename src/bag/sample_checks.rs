//! Samples tf2 would refuse (NaN, denormalized quaternion, empty frame, self transform),
//! and quaternions tf2 accepts but that should not be trusted.

use super::cdr::TransformSample;
use super::finding::{BagCheck, FindingSet};
use super::options::BagOptions;
use crate::check::Severity;

/// Checks one sample before it reaches the tree. Returns `false` when tf2 would refuse
/// it (the sample then counts nowhere else).
pub(crate) fn accept(
    sample: &TransformSample<'_>,
    topic: &str,
    log_ns: i64,
    options: &BagOptions,
    findings: &mut FindingSet,
) -> bool {
    let (parent, child) = (sample.parent, sample.child);
    if parent.is_empty() || child.is_empty() {
        let which = if parent.is_empty() {
            "frame_id"
        } else {
            "child_frame_id"
        };
        findings.add(
            BagCheck::EmptyFrame,
            Severity::Error,
            parent,
            child,
            log_ns,
            0.0,
            || {
                format!(
                    "a transform on {topic} has an empty {which} (parent \"{parent}\", child \
                     \"{child}\"); tf2 refuses it"
                )
            },
        );
        return false;
    }
    if parent == child {
        findings.add(
            BagCheck::SelfParent,
            Severity::Error,
            parent,
            child,
            log_ns,
            0.0,
            || format!("\"{child}\" is published on {topic} as its own parent; tf2 refuses it"),
        );
        return false;
    }
    let [x, y, z, w] = sample.rotation_xyzw;
    let values = sample.translation_m.iter().chain(&sample.rotation_xyzw);
    if values.clone().any(|v| !v.is_finite()) {
        findings.add(
            BagCheck::NonFinite,
            Severity::Error,
            parent,
            child,
            log_ns,
            0.0,
            || {
                format!(
                    "{parent} -> {child} on {topic} holds a NaN or infinite value \
                     (translation {:?}, rotation xyzw {:?}); tf2 refuses it",
                    sample.translation_m, sample.rotation_xyzw
                )
            },
        );
        return false;
    }
    let norm_squared = x * x + y * y + z * z + w * w;
    let refused_by = (norm_squared - 1.0).abs();
    if refused_by > options.refused_quaternion {
        findings.add(
            BagCheck::QuaternionInvalid,
            Severity::Error,
            parent,
            child,
            log_ns,
            refused_by,
            || {
                format!(
                    "{parent} -> {child} on {topic} has quaternion xyzw {:?} with |q|^2 = \
                     {norm_squared:.6}, {refused_by:.2e} from 1 (tf2 refuses more than {}): \
                     tf2 drops the sample",
                    sample.rotation_xyzw, options.refused_quaternion
                )
            },
        );
        return false;
    }
    let off = (norm_squared.sqrt() - 1.0).abs();
    if off > options.untrusted_quaternion {
        findings.add(
            BagCheck::QuaternionUntrusted,
            Severity::Warn,
            parent,
            child,
            log_ns,
            off,
            || {
                format!(
                    "{parent} -> {child} on {topic} has |q| = {:.9} ({off:.2e} from 1, above \
                     {:e}): tf2 accepts it, but whatever produced it is not emitting unit \
                     quaternions (float32 round trip, hand-typed values, a dropped term)",
                    norm_squared.sqrt(),
                    options.untrusted_quaternion
                )
            },
        );
    }
    true
}
