//! Two publishers on one edge, in the manner of roswtf's "multiple authority" rule: the
//! samples of one dynamic edge alternate between two groups of values (A, B, A, B ...,
//! or A A A B A A A B), as when a localisation node and a stray static publisher, or two
//! odometry sources, both publish the same child.
//!
//! A ROS 2 bag does not say who published a transform: `TFMessage` has no authority
//! field, rosbag2 keeps one channel per topic whatever the publishers, and its MCAP
//! storage writes `sequence = 0` and `publish_time` = the send time (rosbag2
//! `mcap_storage.cpp`), nothing that names a node. So the rule reads the values, one
//! sample at a time, in constant memory and without allocation:
//!
//! - the edge's own step is the median (a multiplicative running median) of
//!   `min(d(i, i-1), d(i, i-2))`: the motion between a sample and the nearer of the two
//!   before it, which is a publisher's own motion even when two alternate;
//! - a sample **jumps** when it is farther from the previous sample than four own steps
//!   and than 1 cm or 0.01 rad;
//! - a jump **returns** when it lands at least four times nearer to the value the edge held
//!   before the previous jump than to the previous sample: it went back to the other group.
//!
//! A finding needs at least 3 returns into each of the two groups and returns on at least
//! 1 % of the edge's samples. A robot that moves fast moves by about one own step per
//! sample, so it never jumps; a noisy odometry jumps only on an outlier, and the next
//! outlier does not land back on the first; a single correction of a localisation (map ->
//! odom) is one jump with no return.

use super::cdr::TransformSample;
use super::edge::EdgeState;
use super::finding::{BagCheck, FindingSet};
use crate::check::Severity;

/// Translation and rotation of a sample: `[x, y, z]` metres, quaternion `[x, y, z, w]`.
type Value = [f64; 7];

/// Distances below these are no jump whatever the edge's own step: 1 cm, and the
/// quaternion chord of 0.01 rad (`|q_a - q_b| ~ angle / 2`).
const JUMP_FLOOR_M: f64 = 0.01;
const JUMP_FLOOR_CHORD: f64 = 0.005;
/// A jump is farther than this many own steps (squared: 4 own steps).
const JUMP_STEPS_SQ: f64 = 16.0;
/// A return lands this many times nearer the other group (squared: 4 times).
const RETURN_NEARER_SQ: f64 = 16.0;
/// The running median (of squared steps) moves by this factor per sample. It starts at,
/// and never goes below, the floor (a quarter of the jump floor, squared), so it climbs
/// to a fast robot's step within about 16 samples and cannot start at a jump.
const MEDIAN_STEP: f64 = 1.5;
const MEDIAN_FLOOR_SQ: f64 = 1.0 / JUMP_STEPS_SQ;
/// Returns needed into each group, and as a share of the edge's samples.
const MIN_RETURNS_EACH: u64 = 3;
const MIN_RETURN_SHARE: f64 = 0.01;

/// Running state of the rule on one dynamic edge.
#[derive(Debug, Clone, Default)]
pub(crate) struct PublisherTrack {
    last: Option<Value>,
    before_last: Option<Value>,
    /// The last value of the group the edge left at its latest jump.
    other: Option<Value>,
    /// Running median of the own step, squared, in floor units (1 = 1 cm or 0.01 rad).
    own_step_sq: f64,
    /// Which group the latest sample is in (0 is the first sample's).
    group: usize,
    samples: [u64; 2],
    returns: [u64; 2],
    /// The latest value of each group.
    values: [Value; 2],
    /// Log time of each group's first return, and of the latest return.
    first_return_log_ns: [i64; 2],
    last_return_log_ns: i64,
}

/// The squared distance of two values in floor units: the larger of the translation and
/// the rotation (quaternion chord, either sign), each over its floor.
fn distance_sq(a: &Value, b: &Value) -> f64 {
    let [ax, ay, az, aqx, aqy, aqz, aqw] = *a;
    let [bx, by, bz, bqx, bqy, bqz, bqw] = *b;
    let t = (ax - bx).powi(2) + (ay - by).powi(2) + (az - bz).powi(2);
    let dot = aqx * bqx + aqy * bqy + aqz * bqz + aqw * bqw;
    let s = if dot < 0.0 { -1.0 } else { 1.0 };
    let q = (aqx - s * bqx).powi(2)
        + (aqy - s * bqy).powi(2)
        + (aqz - s * bqz).powi(2)
        + (aqw - s * bqw).powi(2);
    (t / (JUMP_FLOOR_M * JUMP_FLOOR_M)).max(q / (JUMP_FLOOR_CHORD * JUMP_FLOOR_CHORD))
}

impl PublisherTrack {
    /// Observes one accepted sample of the edge, logged at `log_ns`.
    pub(crate) fn observe(&mut self, sample: &TransformSample<'_>, log_ns: i64) {
        let [x, y, z] = sample.translation_m;
        let [qx, qy, qz, qw] = sample.rotation_xyzw;
        let value = [x, y, z, qx, qy, qz, qw];
        let Some(last) = self.last else {
            self.last = Some(value);
            self.values[0] = value;
            self.samples[0] = 1;
            return;
        };
        let to_last = distance_sq(&value, &last);
        let own = self
            .before_last
            .map_or(to_last, |b| to_last.min(distance_sq(&value, &b)));
        // A multiplicative running median of the own step.
        self.own_step_sq = if own > self.own_step_sq {
            (self.own_step_sq * MEDIAN_STEP).max(MEDIAN_FLOOR_SQ)
        } else {
            (self.own_step_sq / MEDIAN_STEP).max(MEDIAN_FLOOR_SQ)
        };
        if to_last > (JUMP_STEPS_SQ * self.own_step_sq).max(1.0) {
            let back = self
                .other
                .is_some_and(|o| distance_sq(&value, &o) * RETURN_NEARER_SQ < to_last);
            self.group = 1 - self.group.min(1);
            let group = self.group;
            if back {
                if let (Some(r), Some(first)) = (
                    self.returns.get_mut(group),
                    self.first_return_log_ns.get_mut(group),
                ) {
                    if *r == 0 {
                        *first = log_ns;
                    }
                    *r += 1;
                }
                self.last_return_log_ns = log_ns;
            } else {
                // A value near neither group: it replaces the group left before, whose
                // count starts again (an outlier, or a correction, is a group of its own
                // that nothing returns to).
                if let (Some(r), Some(n)) =
                    (self.returns.get_mut(group), self.samples.get_mut(group))
                {
                    *r = 0;
                    *n = 0;
                }
            }
            self.other = Some(last);
        }
        if let Some(n) = self.samples.get_mut(self.group) {
            *n += 1;
        }
        if let Some(v) = self.values.get_mut(self.group) {
            *v = value;
        }
        self.before_last = Some(last);
        self.last = Some(value);
    }
}

fn describe(value: &Value) -> String {
    let [x, y, z, qx, qy, qz, qw] = *value;
    let yaw_deg = (2.0 * (qw * qz + qx * qy))
        .atan2(1.0 - 2.0 * (qy * qy + qz * qz))
        .to_degrees();
    format!("({x:.3}, {y:.3}, {z:.3}) m, yaw {yaw_deg:.1} deg")
}

/// The finding of one edge at the end of the bag, when its samples alternated between two
/// groups often enough.
pub(crate) fn finish(edge: &EdgeState, findings: &mut FindingSet) {
    let track = &edge.publishers;
    let returns = track.returns[0] + track.returns[1];
    let enough_each = track.returns.iter().all(|&r| r >= MIN_RETURNS_EACH);
    if edge.is_static
        || !enough_each
        || (returns as f64) < MIN_RETURN_SHARE * edge.count as f64
    {
        return;
    }
    let (parent, child, topic) = (&edge.parent, &edge.child, &edge.topic);
    let [a, b] = track.samples;
    findings.add_many(
        BagCheck::TwoPublishers,
        Severity::Warn,
        parent,
        child,
        returns,
        (
            track.first_return_log_ns[0].min(track.first_return_log_ns[1]),
            track.last_return_log_ns,
        ),
        returns as f64,
        || {
            format!(
                "{parent} -> {child} on {topic} alternates between two groups of values, as \
                 two publishers of one edge do: {a} sample(s) (the latest at {}) and {b} \
                 (the latest at {}), switching back {returns} time(s). tf2 keeps whichever came last, so lookups \
                 jump between the two; find the second node that publishes {child} (ros2 \
                 topic info -v {topic})",
                describe(&track.values[0]),
                describe(&track.values[1])
            )
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(x: f64, yaw: f64) -> TransformSample<'static> {
        TransformSample {
            parent: "odom",
            child: "base_link",
            stamp_ns: 0,
            translation_m: [x, 0.0, 0.0],
            rotation_xyzw: [0.0, 0.0, (yaw / 2.0).sin(), (yaw / 2.0).cos()],
        }
    }

    #[test]
    fn two_groups_alternating_return_into_both_and_a_fast_robot_never_jumps() {
        let mut two = PublisherTrack::default();
        let mut fast = PublisherTrack::default();
        for i in 0..100 {
            let t = f64::from(i) * 0.02;
            // A A B: an odometry and a localisation 0.4 m apart.
            let x = if i % 3 == 2 { 0.4 + t } else { t };
            two.observe(&sample(x, 0.0), i64::from(i));
            // 3 m/s and 2 rad/s at 50 Hz: 6 cm and 0.04 rad per sample.
            fast.observe(&sample(3.0 * t, 2.0 * t), i64::from(i));
        }
        assert!(two.returns.iter().all(|&r| r >= 30), "{:?}", two.returns);
        // The first B starts the second group (a reset of its count), then no more resets.
        assert!(two.samples[0] + two.samples[1] >= 96, "{:?}", two.samples);
        assert_eq!(fast.returns, [0, 0]);
    }

    #[test]
    fn one_correction_and_single_outliers_are_no_second_publisher() {
        let mut track = PublisherTrack::default();
        for i in 0..200 {
            let mut x = if i < 100 { 0.0 } else { 0.2 }; // one localisation correction
            if i % 50 == 25 {
                x += [1.0, -3.0, 5.0, -7.0][(i / 50) as usize]; // outliers, far apart
            }
            track.observe(&sample(x, 0.0), i64::from(i));
        }
        // Each outlier is followed by one return to the main group, never into its own.
        assert!(track.returns.contains(&0), "{:?}", track.returns);
        assert!(track.returns.iter().sum::<u64>() >= 1, "{:?}", track.returns);
    }
}
