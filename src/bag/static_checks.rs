//! Static edges: a value that changes, a first sample that arrives late, and an edge sent
//! both as static and as dynamic.

use super::edge::EdgeState;
use super::finding::{BagCheck, FindingSet};
use super::options::BagOptions;
use crate::check::Severity;

/// The angle of the rotation between two unit quaternions `[x, y, z, w]`, radians.
/// `atan2` of the relative rotation keeps full precision for tiny angles.
pub(crate) fn angle_between_rad(a: [f64; 4], b: [f64; 4]) -> f64 {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    // conj(a) * b
    let w = aw * bw + ax * bx + ay * by + az * bz;
    let x = aw * bx - ax * bw - ay * bz + az * by;
    let y = aw * by + ax * bz - ay * bw - az * bx;
    let z = aw * bz - ax * by + ay * bx - az * bw;
    2.0 * (x * x + y * y + z * z).sqrt().atan2(w.abs())
}

/// Observes one accepted sample of a static edge (`rotation_xyzw` normalised).
pub(crate) fn observe(
    edge: &mut EdgeState,
    stamp_ns: i64,
    translation_m: [f64; 3],
    rotation_xyzw: [f64; 4],
    log_ns: i64,
    options: &BagOptions,
    findings: &mut FindingSet,
) {
    edge.observe(stamp_ns, log_ns);
    let Some((first_t, first_q)) = edge.static_value else {
        edge.static_value = Some((translation_m, rotation_xyzw));
        return;
    };
    let moved_m = first_t
        .iter()
        .zip(&translation_m)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let turned_rad = angle_between_rad(first_q, rotation_xyzw);
    if moved_m <= options.static_change && turned_rad <= options.static_change {
        return;
    }
    let (parent, child, topic) = (&edge.parent, &edge.child, &edge.topic);
    findings.add(
        BagCheck::StaticChanged,
        Severity::Error,
        parent,
        child,
        log_ns,
        moved_m.max(turned_rad),
        || {
            format!(
                "static {parent} -> {child} on {topic} changed: translation {translation_m:?} m \
                 is {moved_m:.6} m from the first value {first_t:?} m, rotation {:.4} deg away. \
                 tf2 keeps only the latest static value, so lookups before and after disagree \
                 on a mount that should never move",
                turned_rad.to_degrees()
            )
        },
    );
}

/// End-of-bag checks of a static edge: sent late.
pub(crate) fn finish(
    edge: &EdgeState,
    bag_first_log_ns: i64,
    options: &BagOptions,
    findings: &mut FindingSet,
) {
    let late_ns = edge.first_log_ns.saturating_sub(bag_first_log_ns);
    if late_ns <= options.static_late_ns {
        return;
    }
    let (parent, child, topic) = (&edge.parent, &edge.child, &edge.topic);
    findings.add(
        BagCheck::StaticLate,
        Severity::Warn,
        parent,
        child,
        edge.first_log_ns,
        late_ns as f64 * 1e-9,
        || {
            format!(
                "static {parent} -> {child} first arrives on {topic} {:.3} s after the bag \
                 starts: every lookup through {child} before then fails",
                late_ns as f64 * 1e-9
            )
        },
    );
}

/// An edge that is sent both on a static and on a dynamic topic.
pub(crate) fn static_and_dynamic(
    static_edge: &EdgeState,
    dynamic_edge: &EdgeState,
    findings: &mut FindingSet,
) {
    let (parent, child) = (&static_edge.parent, &static_edge.child);
    findings.add_many(
        BagCheck::StaticAndDynamic,
        Severity::Warn,
        parent,
        child,
        dynamic_edge.count,
        (dynamic_edge.first_log_ns, dynamic_edge.last_log_ns),
        0.0,
        || {
            format!(
                "{parent} -> {child} is sent as static on {} ({} samples) and as dynamic on {} \
                 ({} samples): tf2 mixes a fixed and a timed value for one edge",
                static_edge.topic, static_edge.count, dynamic_edge.topic, dynamic_edge.count
            )
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_angle_between_quaternions_is_exact_for_small_and_opposite_signs() {
        let identity = [0.0, 0.0, 0.0, 1.0];
        let half = 1e-7_f64 / 2.0;
        let tiny = [0.0, 0.0, half.sin(), half.cos()];
        assert!((angle_between_rad(identity, tiny) - 1e-7).abs() < 1e-15);
        // q and -q are the same rotation.
        assert!(angle_between_rad(identity, [0.0, 0.0, 0.0, -1.0]).abs() < 1e-15);
        let quarter = std::f64::consts::FRAC_PI_4;
        let yaw_90 = [0.0, 0.0, quarter.sin(), quarter.cos()];
        assert!((angle_between_rad(identity, yaw_90) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
