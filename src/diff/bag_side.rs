//! A bag's side: the audit's edges (topic, rate, delay, longest gap) and, read while the
//! audit streams the bag, each static edge's last value and its changes, each dynamic
//! edge's translation range and its value at the time asked for.

use std::collections::HashMap;
use std::path::Path;

use super::side::{EdgeKind, SideEdge, SideKind, TreeSide};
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

/// What is kept of one edge's samples while the bag streams: constant memory per edge.
#[derive(Default)]
struct Values {
    count: u64,
    last: Option<(i64, Pose)>,
    changes: usize,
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
        _log_ns: i64,
    ) {
        let key = (sample.parent.to_owned(), sample.child.to_owned(), is_static);
        let values = self.edges.entry(key).or_default();
        let pose = pose_of(sample);
        let stamp = sample.stamp_ns;
        values.count += 1;
        if values.last.is_some_and(|(_, p)| p != pose) {
            values.changes += 1;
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
/// each static edge, its last value and how often it changed; for each dynamic edge, its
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
            }
            EdgeKind::Dynamic => {
                edge.translation_range_m = values.range;
                edge.value = at.and_then(|at| values.value_at(at));
            }
        }
    }
    Ok((side, report))
}
