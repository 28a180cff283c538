//! The tree a bag holds at one time, with tf2's semantics, for a diagnosis from a bag
//! (`frame-audit diagnose BAG`).
//!
//! How a time is read and which samples are kept is on [`tree_at`], where users see it.

use std::path::{Path, PathBuf};

use serde::Serialize;
use thiserror::Error;

use super::audit::SampleObserver;
use super::cdr::TransformSample;
use super::{BagError, BagOptions, audit_bag_observed};
use crate::frame::Stamp;
use crate::transform::Transform;
use crate::tree::{FrameTree, LookupTime, TreeConfig};

/// The clock a time given for a bag is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BagClock {
    /// The transforms' `header.stamp`.
    Stamp,
    /// The time the recorder logged the message.
    Log,
}

impl BagClock {
    /// `stamp` or `log time`, for sentences.
    pub fn name(self) -> &'static str {
        match self {
            BagClock::Stamp => "stamp",
            BagClock::Log => "log time",
        }
    }
}

/// How [`tree_at`] reads the bag.
#[derive(Debug, Clone)]
pub struct TreeAtOptions {
    /// How much history each dynamic edge keeps behind its newest stamp (default 10 s,
    /// tf2's cache).
    pub cache_window_ns: i64,
    /// Read the time on this clock instead of choosing (the time must then be inside that
    /// clock's range).
    pub clock: Option<BagClock>,
    /// The audit options the bag is streamed with (extra transform topics).
    pub bag: BagOptions,
}

impl Default for TreeAtOptions {
    fn default() -> Self {
        TreeAtOptions {
            cache_window_ns: TreeConfig::default().cache_window_ns,
            clock: None,
            bag: BagOptions::default(),
        }
    }
}

/// How the time was read: the clock, why, and the bag's two ranges.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BagTime {
    /// The clock the time was read on.
    pub clock: BagClock,
    /// The time given, nanoseconds (`None` for `latest`).
    pub at_ns: Option<i64>,
    /// The stamp the chain is looked up at (`None`: the latest common time of the chain,
    /// tf2's `Time(0)`, which the diagnosis names).
    pub lookup_ns: Option<i64>,
    /// Why that clock: which range the time is in.
    pub reason: String,
    /// The oldest and newest `/tf` stamp (of `/tf_static` when the bag has no dynamic
    /// edge).
    pub stamp_range_ns: [i64; 2],
    /// The first and last log time of a transform sample.
    pub log_range_ns: [i64; 2],
}

/// A sample the tree refused (tf2 would have dropped it too, or kept the first): a second
/// parent, a repeated stamp, a static edge that is also dynamic.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RefusedSample {
    /// The published parent frame.
    pub parent: String,
    /// The published child frame.
    pub child: String,
    /// Its stamp, nanoseconds.
    pub stamp_ns: i64,
    /// Why the tree refused it.
    pub reason: String,
}

/// The tree a bag holds at one time.
#[derive(Debug)]
pub struct BagTree {
    /// The tree (edges in metres, each dynamic edge's buffer as tf2's at that time).
    pub tree: FrameTree,
    /// How the time was read.
    pub time: BagTime,
    /// The samples inserted (dynamic and static).
    pub samples: usize,
    /// The samples the tree refused.
    pub refused: Vec<RefusedSample>,
}

impl BagTime {
    /// The lookup time for the chain: the stamp, or the latest common time.
    pub fn lookup_time(&self) -> LookupTime {
        match self.lookup_ns {
            Some(ns) => LookupTime::At(Stamp::from_nanos(ns)),
            None => LookupTime::Latest,
        }
    }
}

/// Why [`tree_at`] has no tree.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TreeAtError {
    /// The bag cannot be read at all.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// The bag holds no transform sample tf2 would accept.
    #[error("{path}: no /tf or /tf_static sample to build a tree from")]
    NoTransforms {
        /// The bag.
        path: PathBuf,
    },
    /// The time is in neither of the bag's ranges (or not in the clock's range asked for).
    #[error(
        "{path}: {at} is {missed}: the bag's stamps run from {} to {}, its log times from {} to {}",
        Stamp::from_nanos(stamp_range_ns[0]),
        Stamp::from_nanos(stamp_range_ns[1]),
        Stamp::from_nanos(log_range_ns[0]),
        Stamp::from_nanos(log_range_ns[1])
    )]
    OutsideBag {
        /// The bag.
        path: PathBuf,
        /// The time given.
        at: Stamp,
        /// Which range it missed: `in neither range`, or `not a stamp of the bag`.
        missed: &'static str,
        /// The oldest and newest stamp.
        stamp_range_ns: [i64; 2],
        /// The first and last log time.
        log_range_ns: [i64; 2],
    },
    /// The cache window is negative.
    #[error("cache window {cache_window_ns} ns: expected a positive window")]
    BadCacheWindow {
        /// The window given.
        cache_window_ns: i64,
    },
}

/// One sample as kept: its stamp, log time and value.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kept {
    stamp_ns: i64,
    log_ns: i64,
    translation_m: [f64; 3],
    rotation_xyzw: [f64; 4],
}

impl Kept {
    fn of(sample: &TransformSample<'_>, log_ns: i64) -> Kept {
        Kept {
            stamp_ns: sample.stamp_ns,
            log_ns,
            translation_m: sample.translation_m,
            rotation_xyzw: sample.rotation_xyzw,
        }
    }

    fn same_value(&self, other: &Kept) -> bool {
        self.translation_m == other.translation_m && self.rotation_xyzw == other.rotation_xyzw
    }
}

/// What is kept of one edge while the bag streams: enough for either reading of the time.
#[derive(Debug)]
struct EdgeKept {
    parent: String,
    child: String,
    is_static: bool,
    /// Stamp reading: samples stamped in `[at - window, at]`.
    by_stamp: Vec<Kept>,
    /// Stamp reading: the earliest-stamped sample after `at`.
    after: Option<Kept>,
    /// Log reading: samples logged up to `at`, pruned to the window behind the newest.
    by_log: Vec<Kept>,
    /// A static edge's values, each change once, in log order.
    statics: Vec<Kept>,
}

/// Above this many samples kept for the log reading, the ones outside the window are
/// dropped (memory stays bounded by the window, not by the bag).
const PRUNE_AT: usize = 4096;

/// The observer that keeps, per edge, what either reading of `at_ns` needs.
struct Collector {
    /// `None`: `latest` (everything logged, pruned to the window).
    at_ns: Option<i64>,
    window_ns: i64,
    edges: Vec<Option<EdgeKept>>,
    dynamic_stamps: Option<[i64; 2]>,
    static_stamps: Option<[i64; 2]>,
    logs: Option<[i64; 2]>,
}

fn widen(range: &mut Option<[i64; 2]>, value: i64) {
    *range = Some(match *range {
        Some([lo, hi]) => [lo.min(value), hi.max(value)],
        None => [value, value],
    });
}

fn prune(samples: &mut Vec<Kept>, window_ns: i64) {
    if let Some(newest) = samples.iter().map(|s| s.stamp_ns).max() {
        let oldest = newest.saturating_sub(window_ns);
        samples.retain(|s| s.stamp_ns >= oldest);
    }
}

impl SampleObserver for Collector {
    fn sample(&mut self, edge: usize, is_static: bool, sample: &TransformSample<'_>, log_ns: i64) {
        if self.edges.len() <= edge {
            self.edges.resize_with(edge + 1, || None);
        }
        let Some(slot) = self.edges.get_mut(edge) else {
            return;
        };
        let kept = slot.get_or_insert_with(|| EdgeKept {
            parent: sample.parent.to_owned(),
            child: sample.child.to_owned(),
            is_static,
            by_stamp: Vec::new(),
            after: None,
            by_log: Vec::new(),
            statics: Vec::new(),
        });
        let value = Kept::of(sample, log_ns);
        widen(&mut self.logs, log_ns);
        if is_static {
            widen(&mut self.static_stamps, sample.stamp_ns);
            if kept
                .statics
                .last()
                .is_none_or(|last| !last.same_value(&value))
            {
                kept.statics.push(value);
            }
            return;
        }
        widen(&mut self.dynamic_stamps, sample.stamp_ns);
        let at_ns = self.at_ns.unwrap_or(i64::MAX);
        if sample.stamp_ns <= at_ns {
            if sample.stamp_ns >= at_ns.saturating_sub(self.window_ns) {
                kept.by_stamp.push(value);
            }
        } else if kept.after.is_none_or(|a| sample.stamp_ns < a.stamp_ns) {
            kept.after = Some(value);
        }
        if log_ns <= at_ns {
            kept.by_log.push(value);
            if kept.by_log.len() >= PRUNE_AT {
                prune(&mut kept.by_log, self.window_ns);
            }
        }
    }
}

/// Reads the time on a clock: why, or `None` when it is outside that clock's range.
fn choose(
    at_ns: Option<i64>,
    asked: Option<BagClock>,
    stamps: [i64; 2],
    logs: [i64; 2],
) -> Option<(BagClock, String)> {
    let inside = |range: [i64; 2], t: i64| range[0] <= t && t <= range[1];
    let range_text = |range: [i64; 2]| {
        format!(
            "{} to {}",
            Stamp::from_nanos(range[0]),
            Stamp::from_nanos(range[1])
        )
    };
    let Some(at) = at_ns else {
        return Some((
            BagClock::Log,
            "the tree at the end of the bag, looked up at the latest common time".to_owned(),
        ));
    };
    let stamp_range = format!("the bag's stamp range, {}", range_text(stamps));
    let log_tree = "the tree is what was logged up to it, looked up at the latest common time";
    match asked {
        Some(BagClock::Stamp) => {
            inside(stamps, at).then(|| (BagClock::Stamp, format!("as asked; inside {stamp_range}")))
        }
        Some(BagClock::Log) => inside(logs, at).then(|| {
            (
                BagClock::Log,
                format!(
                    "as asked; inside the bag's log-time range, {}: {log_tree}",
                    range_text(logs)
                ),
            )
        }),
        None if inside(stamps, at) => Some((BagClock::Stamp, format!("inside {stamp_range}"))),
        None if inside(logs, at) => Some((
            BagClock::Log,
            format!(
                "outside {stamp_range}, inside its log-time range, {}: {log_tree}",
                range_text(logs)
            ),
        )),
        None => None,
    }
}

/// The samples of one edge for the chosen reading, oldest stamp first, one per stamp.
fn samples_for(edge: &EdgeKept, clock: BagClock, at_ns: Option<i64>, window_ns: i64) -> Vec<Kept> {
    let at = at_ns.unwrap_or(i64::MAX);
    if edge.is_static {
        // The last value logged by the time (as a stamp, the same clock in a live
        // recording), else the first: a static holds whenever it was sent.
        let value = edge
            .statics
            .iter()
            .rev()
            .find(|s| s.log_ns <= at)
            .or(match clock {
                BagClock::Stamp => edge.statics.first(),
                BagClock::Log => None,
            });
        return value.into_iter().copied().collect();
    }
    let mut samples = match clock {
        BagClock::Stamp => {
            let mut s = edge.by_stamp.clone();
            s.extend(edge.after);
            s
        }
        BagClock::Log => {
            let mut s = edge.by_log.clone();
            prune(&mut s, window_ns);
            s
        }
    };
    // Oldest stamp first; of two samples with one stamp, the first logged stays (the tree
    // refuses a repeated stamp; it is counted below).
    samples.sort_by_key(|s| (s.stamp_ns, s.log_ns));
    samples
}

/// The tree the bag at `path` holds at `at`.
///
/// The bag is streamed once through the bag audit's own reader (MCAP, `.db3`, a rosbag2
/// directory); its observer hook sees every `/tf` and `/tf_static` sample the
/// audit accepts (tf2 refuses the rest: NaN, a zero quaternion, an empty frame id, a
/// frame that is its own parent). A time given for the bag is read on one of its two
/// clocks ([`BagClock`]):
///
/// - **a header stamp** ([`BagClock::Stamp`]), when it lies inside the range of the bag's
///   `/tf` stamps: the tree holds, per dynamic edge, the samples stamped within the cache
///   window before that time and the first sample after it (what a tf2 buffer that has
///   received the data around the time holds), and every static edge whenever it was sent
///   (an edge sent with several values takes the last one logged by that time, or its
///   first); the chain is looked up at that stamp;
/// - **a log time** ([`BagClock::Log`]), when it lies outside the stamp range but inside
///   the range of the samples' log times: the tree is what a tf2 buffer that had been
///   listening would hold at that moment (every sample logged up to it, each dynamic edge
///   pruned to the cache window behind its newest stamp, the statics logged up to it), and
///   the chain is looked up at the latest common time, tf2's `Time(0)`;
/// - `latest`: the tree at the end of the bag, looked up at the latest common time.
///
/// Anything else is [`TreeAtError::OutsideBag`], naming both ranges. Bags are in metres
/// and follow REP 103 (`x` forward, `y` left, `z` up; `*_optical_frame` `z` forward), so
/// every edge is declared in metres.
///
/// # Errors
///
/// [`TreeAtError::Bag`] when the bag cannot be read ([`audit_bag`](super::audit_bag)'s
/// errors), [`TreeAtError::NoTransforms`] when it holds no transform,
/// [`TreeAtError::OutsideBag`] when `at` is in neither the stamp nor the log-time range,
/// [`TreeAtError::BadCacheWindow`] for a negative window.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{TreeAtError, TreeAtOptions, tree_at};
/// use frame_audit::tree::LookupTime;
/// let path = std::env::temp_dir().join("frame-audit-doc-tree-at-empty.mcap");
/// std::fs::write(&path, b"")?;
/// let error = tree_at(&path, LookupTime::Latest, &TreeAtOptions::default()).unwrap_err();
/// assert!(matches!(error, TreeAtError::Bag(_)));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn tree_at(
    path: &Path,
    at: LookupTime,
    options: &TreeAtOptions,
) -> Result<BagTree, TreeAtError> {
    let window_ns = options.cache_window_ns;
    if window_ns < 0 {
        return Err(TreeAtError::BadCacheWindow {
            cache_window_ns: window_ns,
        });
    }
    let at_ns = match at {
        LookupTime::At(stamp) => Some(stamp.nanos()),
        LookupTime::Latest => None,
    };
    let mut collector = Collector {
        at_ns,
        window_ns,
        edges: Vec::new(),
        dynamic_stamps: None,
        static_stamps: None,
        logs: None,
    };
    audit_bag_observed(path, &options.bag, Some(&mut collector))?;
    let (Some(stamps), Some(logs)) = (
        collector.dynamic_stamps.or(collector.static_stamps),
        collector.logs,
    ) else {
        return Err(TreeAtError::NoTransforms {
            path: path.to_owned(),
        });
    };
    let Some((clock, reason)) = choose(at_ns, options.clock, stamps, logs) else {
        return Err(TreeAtError::OutsideBag {
            path: path.to_owned(),
            at: Stamp::from_nanos(at_ns.unwrap_or_default()),
            missed: match options.clock {
                Some(BagClock::Stamp) => "not a stamp of the bag",
                Some(BagClock::Log) => "not a log time of the bag",
                None => "in neither range",
            },
            stamp_range_ns: stamps,
            log_range_ns: logs,
        });
    };
    let tree = FrameTree::with_config(TreeConfig {
        cache_window_ns: window_ns,
        ..TreeConfig::default()
    });
    let mut inserted = 0;
    let mut refused = Vec::new();
    // Statics first, then each dynamic edge oldest first, so no sample arrives older than
    // one the tree already pruned by.
    let mut edges: Vec<&EdgeKept> = collector.edges.iter().flatten().collect();
    edges.sort_by_key(|e| !e.is_static);
    for edge in edges {
        for sample in samples_for(edge, clock, at_ns, window_ns) {
            match insert(&tree, edge, &sample) {
                Ok(()) => inserted += 1,
                Err(reason) => refused.push(RefusedSample {
                    parent: edge.parent.clone(),
                    child: edge.child.clone(),
                    stamp_ns: sample.stamp_ns,
                    reason,
                }),
            }
        }
    }
    if !refused.is_empty() {
        log::debug!(
            "{}: the tree refused {} sample(s), first: {:?}",
            path.display(),
            refused.len(),
            refused.first()
        );
    }
    let lookup_ns = match clock {
        BagClock::Stamp => at_ns,
        BagClock::Log => None,
    };
    Ok(BagTree {
        tree,
        time: BagTime {
            clock,
            at_ns,
            lookup_ns,
            reason,
            stamp_range_ns: stamps,
            log_range_ns: logs,
        },
        samples: inserted,
        refused,
    })
}

/// Inserts one sample (rotation normalised, as tf2 does; the audit already refused a
/// quaternion too far from unit length), or says why the tree refused it.
fn insert(tree: &FrameTree, edge: &EdgeKept, sample: &Kept) -> Result<(), String> {
    let [x, y, z, w] = sample.rotation_xyzw;
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    let transform = Transform::builder(edge.parent.as_str(), edge.child.as_str())
        .quat_xyzw([x / norm, y / norm, z / norm, w / norm])
        .translation_m(sample.translation_m)
        .stamp(Stamp::from_nanos(sample.stamp_ns))
        .build()
        .map_err(|e| e.to_string())?;
    let result = if edge.is_static {
        tree.set_static_transform(&transform)
    } else {
        tree.set_transform(&transform)
    };
    result.map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_is_a_stamp_inside_the_stamp_range_else_a_log_time() {
        let (stamps, logs) = ([100, 200], [102, 205]);
        assert_eq!(
            choose(Some(150), None, stamps, logs).unwrap().0,
            BagClock::Stamp
        );
        assert_eq!(
            choose(Some(200), None, stamps, logs).unwrap().0,
            BagClock::Stamp
        );
        let (clock, reason) = choose(Some(203), None, stamps, logs).unwrap();
        assert_eq!(clock, BagClock::Log);
        assert!(reason.contains("outside the bag's stamp range"), "{reason}");
        assert!(choose(Some(99), None, stamps, logs).is_none());
        assert!(choose(Some(206), None, stamps, logs).is_none());
        assert_eq!(
            choose(Some(150), Some(BagClock::Log), stamps, logs)
                .unwrap()
                .0,
            BagClock::Log
        );
        assert!(choose(Some(203), Some(BagClock::Stamp), stamps, logs).is_none());
        assert_eq!(choose(None, None, stamps, logs).unwrap().0, BagClock::Log);
    }

    #[test]
    fn the_log_reading_keeps_the_window_behind_the_newest_stamp() {
        let kept = |stamp_ns, log_ns| Kept {
            stamp_ns,
            log_ns,
            translation_m: [0.0; 3],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        };
        let edge = EdgeKept {
            parent: "odom".into(),
            child: "base_link".into(),
            is_static: false,
            by_stamp: vec![kept(50, 51), kept(40, 41)],
            after: Some(kept(60, 61)),
            by_log: vec![kept(10, 11), kept(30, 31), kept(40, 41), kept(50, 51)],
            statics: Vec::new(),
        };
        let log = samples_for(&edge, BagClock::Log, Some(55), 15);
        assert_eq!(log.iter().map(|s| s.stamp_ns).collect::<Vec<_>>(), [40, 50]);
        let stamp = samples_for(&edge, BagClock::Stamp, Some(55), 15);
        assert_eq!(
            stamp.iter().map(|s| s.stamp_ns).collect::<Vec<_>>(),
            [40, 50, 60]
        );
    }
}
