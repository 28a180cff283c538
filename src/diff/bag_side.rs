//! A bag's side: the audit's edges (topic, rate, delay, longest gap) and, read while the
//! audit streams the bag, each static edge's last value and its changes (with their log
//! times, the first [`STATIC_HISTORY_KEPT`]), each dynamic edge's translation range and
//! its value at the time asked for.

use std::collections::HashMap;
use std::path::Path;

use super::side::{EdgeKind, PublishedValue, SideEdge, SideKind, TreeSide};
use crate::bag::{BagError, BagOptions, BagReport};
use crate::tree::{LookupTime, Pose};

impl TreeSide {
    /// The side a bag audit's report gives: every edge with its topic as authority, its
    /// kind and sample count, and a dynamic edge's rate, mean delay and longest gap (over
    /// log time). The report holds no values: [`read_bag`] adds them. A bag declares no
    /// unit (tf is metres), so none is compared.
    pub fn from_bag_report(report: &BagReport) -> TreeSide {
        let mut side = TreeSide::new(SideKind::Bag);
        for e in &report.edges {
            let mut edge = SideEdge::moving(&e.parent, &e.child);
            edge.kind = if e.is_static {
                EdgeKind::Static
            } else {
                EdgeKind::Dynamic
            };
            edge.authority = Some(e.topic.clone());
            edge.samples = e.count;
            if !e.is_static {
                edge.rate_hz = e.rate_hz;
                edge.delay_mean_s = e.delay_mean_s;
                edge.max_gap_s = e.max_gap_s;
            }
            side.push(edge);
        }
        side
    }
}

/// How many changes of a static edge a bag's side keeps, with their log times and values
/// (the first ones); later changes are only counted, so a bag that republishes
/// `/tf_static` with a new value at every message costs a bounded memory per edge.
const STATIC_HISTORY_KEPT: usize = 100;

/// What is kept of one edge's samples while the bag streams: bounded memory per edge.
#[derive(Default)]
struct Values {
    count: u64,
    last: Option<(i64, Pose)>,
    changes: usize,
    /// A static edge's first value, the start of its history once it changes.
    first: Option<PublishedValue>,
    /// A static edge's first value and its changes, the first `STATIC_HISTORY_KEPT`.
    history: Vec<PublishedValue>,
    /// Its changes after those.
    history_dropped: usize,
    range: Option<[[f64; 3]; 2]>,
    /// The latest sample at or before the time asked for, and the earliest after it.
    before: Option<(i64, Pose)>,
    after: Option<(i64, Pose)>,
}

/// Collects values per (parent, child, static) as the audit hears each accepted sample.
struct Collector {
    at: Option<LookupTime>,
    edges: HashMap<(String, String, bool), Values>,
}

fn pose_of(sample: &crate::bag::TransformSample<'_>) -> Pose {
    let [x, y, z, w] = sample.rotation_xyzw;
    // Accepted samples are within tf2's norm tolerance; the tree normalises them too.
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    Pose {
        rotation_xyzw: [x / norm, y / norm, z / norm, w / norm],
        translation_m: sample.translation_m,
    }
}

impl crate::bag::SampleObserver for Collector {
    fn sample(
        &mut self,
        _edge: usize,
        is_static: bool,
        sample: &crate::bag::TransformSample<'_>,
        log_ns: i64,
    ) {
        let key = (sample.parent.to_owned(), sample.child.to_owned(), is_static);
        let values = self.edges.entry(key).or_default();
        let pose = pose_of(sample);
        let stamp = sample.stamp_ns;
        values.count += 1;
        let published = PublishedValue {
            log_time_ns: log_ns,
            value: pose,
        };
        if is_static && values.first.is_none() {
            values.first = Some(published);
        }
        if values.last.is_some_and(|(_, p)| p != pose) {
            values.changes += 1;
            if is_static {
                values.add_change(published);
            }
        }
        values.last = Some((stamp, pose));
        let t = pose.translation_m;
        let range = values.range.get_or_insert([t, t]);
        for axis in 0..3 {
            range[0][axis] = range[0][axis].min(t[axis]);
            range[1][axis] = range[1][axis].max(t[axis]);
        }
        if let Some(LookupTime::At(t)) = self.at {
            let t = t.nanos();
            if stamp <= t && values.before.is_none_or(|(s, _)| stamp >= s) {
                values.before = Some((stamp, pose));
            }
            if stamp >= t && values.after.is_none_or(|(s, _)| stamp < s) {
                values.after = Some((stamp, pose));
            }
        }
    }
}

impl Values {
    /// One more change of a static edge: kept while fewer than `STATIC_HISTORY_KEPT` are,
    /// counted after.
    fn add_change(&mut self, changed: PublishedValue) {
        if self.history.is_empty() {
            self.history.extend(self.first);
        }
        // The history holds the first value besides the changes.
        if self.history.len() <= STATIC_HISTORY_KEPT {
            self.history.push(changed);
        } else {
            self.history_dropped += 1;
        }
    }

    fn value_at(&self, at: LookupTime) -> Option<Pose> {
        if self.count == 1 {
            return self.last.map(|(_, p)| p);
        }
        match at {
            LookupTime::Latest => self.last.map(|(_, p)| p),
            LookupTime::At(t) => {
                let t = t.nanos();
                match (self.before, self.after) {
                    (Some((s, p)), _) if s == t => Some(p),
                    (_, Some((s, p))) if s == t => Some(p),
                    (Some((s0, p0)), Some((s1, p1))) => {
                        let factor = (t - s0) as f64 / (s1 - s0) as f64;
                        Some(p0.interpolate(&p1, factor))
                    }
                    _ => None,
                }
            }
        }
    }
}

/// Audits the bag at `path` and gives its side: [`TreeSide::from_bag_report`] with, for
/// each static edge, its last value, how often it changed and, when it did, its first
/// value and each change with their log times (the first 100 changes, the rest counted
/// in [`SideEdge::static_history_dropped`]); for each dynamic edge, its
/// translation range and, with `at`, its value then (interpolated between the samples
/// around it by stamp; none outside them). Also gives the audit's report.
///
/// # Errors
///
/// [`BagError`] when the path cannot be read as a bag at all (as
/// [`crate::bag::audit_bag`]).
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{BagError, BagOptions};
/// use frame_audit::diff;
/// let path = std::env::temp_dir().join("frame-audit-diff-doc-empty.mcap");
/// std::fs::write(&path, b"")?;
/// let error = diff::read_bag(&path, None, &BagOptions::default()).unwrap_err();
/// assert!(matches!(error, BagError::Empty { .. }));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn read_bag(
    path: &Path,
    at: Option<LookupTime>,
    options: &BagOptions,
) -> Result<(TreeSide, BagReport), BagError> {
    let mut collector = Collector {
        at,
        edges: HashMap::new(),
    };
    let report = crate::bag::audit_bag_observed(path, options, Some(&mut collector))?;
    let mut side = TreeSide::from_bag_report(&report);
    for edge in side.edges.values_mut() {
        let key = (
            edge.parent.clone(),
            edge.child.clone(),
            edge.kind == EdgeKind::Static,
        );
        let Some(values) = collector.edges.get(&key) else {
            continue;
        };
        match edge.kind {
            EdgeKind::Static => {
                edge.value = values.last.map(|(_, p)| p);
                edge.static_changes = values.changes;
                edge.static_history.clone_from(&values.history);
                edge.static_history_dropped = values.history_dropped;
            }
            EdgeKind::Dynamic => {
                edge.translation_range_m = values.range;
                edge.value = at.and_then(|at| values.value_at(at));
            }
        }
    }
    Ok((side, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::{SampleObserver, TransformSample};

    fn laser_at(x_m: f64) -> TransformSample<'static> {
        TransformSample {
            parent: "base_link",
            child: "laser",
            stamp_ns: 0,
            translation_m: [x_m, 0.0, 0.15],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }

    #[test]
    fn a_static_edge_keeps_its_first_changes_and_counts_the_rest() {
        let mut collector = Collector {
            at: None,
            edges: HashMap::new(),
        };
        // 1 + 150 values, each republished once unchanged (no change then).
        for i in 0..=150_u32 {
            let sample = laser_at(0.2 + f64::from(i) * 1e-3);
            collector.sample(0, true, &sample, i64::from(i) * 10);
            collector.sample(0, true, &sample, i64::from(i) * 10 + 5);
        }
        let values = &collector.edges[&("base_link".into(), "laser".into(), true)];
        assert_eq!(values.changes, 150);
        assert_eq!(values.history.len(), 1 + STATIC_HISTORY_KEPT);
        assert_eq!(values.history_dropped, 150 - STATIC_HISTORY_KEPT);
        assert_eq!(values.history[0].log_time_ns, 0);
        assert_eq!(values.history[1].log_time_ns, 10);
        let last_kept = &values.history[STATIC_HISTORY_KEPT];
        assert_eq!(last_kept.log_time_ns, 1000);
        assert!((last_kept.value.translation_m[0] - 0.3).abs() < 1e-12);
        // A dynamic edge keeps no history.
        collector.sample(1, false, &laser_at(0.0), 0);
        collector.sample(1, false, &laser_at(1.0), 1);
        let moving = &collector.edges[&("base_link".into(), "laser".into(), false)];
        assert!(moving.history.is_empty() && moving.first.is_none());
    }
}
