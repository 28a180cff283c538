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

/// Translation and rotation of a sample: `[x, y, z]` metres, quaternion `[x, y, z, w]`,
/// and the quaternion's squared norm.
type Value = [f64; 8];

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

/// Running state of the rule on one dynamic edge: three values and a few counters.
#[derive(Debug, Clone, Default)]
pub(crate) struct PublisherTrack {
    /// Samples seen.
    seen: u64,
    last: Value,
    before_last: Value,
    /// The last value of the group the edge left at its latest jump (after one jump).
    other: Option<Value>,
    /// Running median of the own step, squared, in floor units (1 = 1 cm or 0.01 rad).
    own_step_sq: f64,
    /// Which group the latest sample is in (0 is the first sample's).
    group: usize,
    samples: [u64; 2],
    returns: [u64; 2],
    /// Log time of each group's first return, and of the latest return.
    first_return_log_ns: [i64; 2],
    last_return_log_ns: i64,
}

const PER_M_SQ: f64 = 1.0 / (JUMP_FLOOR_M * JUMP_FLOOR_M);
const PER_CHORD_SQ: f64 = 1.0 / (JUMP_FLOOR_CHORD * JUMP_FLOOR_CHORD);

/// The squared distance of two values in floor units: the larger of the translation and
/// the rotation (the quaternion chord of the nearer sign, `|a|^2 + |b|^2 - 2 |a.b|`), each
/// over its floor. About twenty multiplications and additions, no division or root.
fn distance_sq(a: &Value, b: &Value) -> f64 {
    let [ax, ay, az, aqx, aqy, aqz, aqw, an] = *a;
    let [bx, by, bz, bqx, bqy, bqz, bqw, bn] = *b;
    let (dx, dy, dz) = (ax - bx, ay - by, az - bz);
    let t = dx * dx + dy * dy + dz * dz;
    let dot = aqx * bqx + aqy * bqy + aqz * bqz + aqw * bqw;
    let q = an + bn - 2.0 * dot.abs();
    (t * PER_M_SQ).max(q * PER_CHORD_SQ)
}

impl PublisherTrack {
    /// Observes one accepted sample of the edge, logged at `log_ns`.
    pub(crate) fn observe(&mut self, sample: &TransformSample<'_>, log_ns: i64) {
        let [x, y, z] = sample.translation_m;
        let [qx, qy, qz, qw] = sample.rotation_xyzw;
        let value = [
            x,
            y,
            z,
            qx,
            qy,
            qz,
            qw,
            qx * qx + qy * qy + qz * qz + qw * qw,
        ];
        self.seen += 1;
        if self.seen == 1 {
            self.last = value;
            self.samples[0] = 1;
            return;
        }
        let to_last = distance_sq(&value, &self.last);
        // The running median moves up only when the own step is above it, and the own
        // step is at most `to_last`: the second distance is needed only then.
        let above = to_last > self.own_step_sq
            && (self.seen == 2 || distance_sq(&value, &self.before_last) > self.own_step_sq);
        self.own_step_sq = if above {
            (self.own_step_sq * MEDIAN_STEP).max(MEDIAN_FLOOR_SQ)
        } else {
            (self.own_step_sq / MEDIAN_STEP).max(MEDIAN_FLOOR_SQ)
        };
        if to_last > (JUMP_STEPS_SQ * self.own_step_sq).max(1.0) {
            self.jump(&value, to_last, log_ns);
        }
        if let Some(n) = self.samples.get_mut(self.group) {
            *n += 1;
        }
        self.before_last = self.last;
        self.last = value;
    }

    /// A sample far from the previous one: a return to the other group, or a new group.
    fn jump(&mut self, value: &Value, to_last: f64, log_ns: i64) {
        let back = self
            .other
            .is_some_and(|o| distance_sq(value, &o) * RETURN_NEARER_SQ < to_last);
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
        } else if let (Some(r), Some(n)) =
            (self.returns.get_mut(group), self.samples.get_mut(group))
        {
            // A value near neither group replaces the group left before, whose counts
            // start again (an outlier, or a correction, is a group nothing returns to).
            *r = 0;
            *n = 0;
        }
        self.other = Some(self.last);
    }

    /// Whether the edge alternated between two groups often enough to be two publishers.
    fn alternates(&self) -> bool {
        let returns = self.returns[0] + self.returns[1];
        self.returns.iter().all(|&r| r >= MIN_RETURNS_EACH)
            && returns as f64 >= MIN_RETURN_SHARE * self.seen as f64
    }

    /// The latest value of each group.
    fn latest(&self) -> [Value; 2] {
        let other = self.other.unwrap_or(self.last);
        if self.group == 0 {
            [self.last, other]
        } else {
            [other, self.last]
        }
    }
}

fn describe(value: &Value) -> String {
    let [x, y, z, qx, qy, qz, qw, _] = *value;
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
    if edge.is_static || !track.alternates() {
        return;
    }
    let (parent, child, topic) = (&edge.parent, &edge.child, &edge.topic);
    let [a, b] = track.samples;
    let latest = track.latest();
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
                describe(&latest[0]),
                describe(&latest[1])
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
        assert!(two.alternates());
        // The first B starts the second group (a reset of its count), then no more resets.
        assert!(two.samples[0] + two.samples[1] >= 96, "{:?}", two.samples);
        assert_eq!(fast.returns, [0, 0]);
    }

    /// Gaussian noise from a small linear congruential generator (Box-Muller).
    struct Noise(u64);

    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }

        fn gauss(&mut self, sigma: f64) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            sigma * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    #[test]
    fn a_noisy_odometry_standing_or_driving_is_one_publisher() {
        for (speed_m_per_sample, sigma_m) in [(0.0, 0.005), (0.0, 0.02), (0.04, 0.01)] {
            let mut noise = Noise(7);
            let mut track = PublisherTrack::default();
            for i in 0..100_000 {
                let x = speed_m_per_sample * f64::from(i) + noise.gauss(sigma_m);
                let mut s = sample(x, noise.gauss(sigma_m));
                s.translation_m[1] = noise.gauss(sigma_m);
                s.translation_m[2] = noise.gauss(sigma_m);
                track.observe(&s, i64::from(i));
            }
            assert!(
                !track.alternates(),
                "{speed_m_per_sample} {sigma_m}: {:?}",
                track.returns
            );
        }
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
        assert!(
            track.returns.iter().sum::<u64>() >= 1,
            "{:?}",
            track.returns
        );
    }
}
