//! [`TreeSide`]: one side of a diff, the tree a tree file, a URDF, a bag or a recording
//! holds, with what each container knows of its edges (values, units, authorities, and for
//! dynamic edges their rate, delay, gaps and range).

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use crate::LengthUnit;
use crate::tree::export::EdgeSamples;
use crate::tree::{FrameTree, LookupTime, Pose};

/// What a side was read from. Two sides of different kinds compare what both know: a bag
/// declares no unit (tf is metres) and its authority is a topic, so units and authorities
/// are compared only where both sides can say them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SideKind {
    /// A tree file (YAML or JSON).
    TreeFile,
    /// A URDF: fixed joints are static edges, movable joints dynamic ones.
    Urdf,
    /// A ROS 2 bag (MCAP, `.db3`, a rosbag2 directory).
    Bag,
    /// A frame-audit recording (`.rrd`).
    Recording,
}

impl SideKind {
    /// The snake_case name used in JSON: `tree_file`, `urdf`, `bag`, `recording`.
    pub fn name(self) -> &'static str {
        match self {
            SideKind::TreeFile => "tree_file",
            SideKind::Urdf => "urdf",
            SideKind::Bag => "bag",
            SideKind::Recording => "recording",
        }
    }

    /// A bag or a recording: what a running robot published, against which a URDF's
    /// joints are checked.
    pub fn is_published(self) -> bool {
        matches!(self, SideKind::Bag | SideKind::Recording)
    }
}

/// Static (holds at every time) or dynamic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeKind {
    /// Holds at every time (`/tf_static`, a fixed joint).
    Static,
    /// Has samples over time (`/tf`, a movable joint).
    Dynamic,
}

impl EdgeKind {
    /// `static` or `dynamic`.
    pub fn name(self) -> &'static str {
        match self {
            EdgeKind::Static => "static",
            EdgeKind::Dynamic => "dynamic",
        }
    }
}

/// One value a static edge was published with, and when: a bag's log time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PublishedValue {
    /// The bag's log time of the message that carried it, ns.
    pub log_time_ns: i64,
    /// `parent_from_child` as published (normalised).
    #[serde(flatten)]
    pub value: Pose,
}

/// One edge `parent_from_child` of a side, with what its container knows of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SideEdge {
    /// The parent frame, as the container names it (a bag's leading `/` kept).
    pub parent: String,
    /// The child frame, as the container names it.
    pub child: String,
    /// Static or dynamic.
    pub kind: EdgeKind,
    /// The unit the edge was declared in; `None` where the container declares none (a
    /// bag: tf is metres).
    pub unit: Option<LengthUnit>,
    /// Who published it (a file, a topic), when known.
    pub authority: Option<String>,
    /// `parent_from_child`: a static edge's last value; a dynamic edge's value at the time
    /// asked for (none when no time was asked, or the edge has no sample there).
    pub value: Option<Pose>,
    /// How many times a static edge's value changed after its first one (a bag that
    /// republished `/tf_static` with another value).
    pub static_changes: usize,
    /// A bag's static edge that changed: the values it was published with, in log-time
    /// order: its first value, then each change, up to the first 100 changes. Empty when
    /// it never changed, and for the other containers (they hold no log time).
    pub static_history: Vec<PublishedValue>,
    /// The changes after the first 100, counted but not kept in `static_history`.
    pub static_history_dropped: usize,
    /// Samples the container holds for the edge.
    pub samples: u64,
    /// A dynamic edge's rate, samples per second (log time for a bag, stamps elsewhere).
    pub rate_hz: Option<f64>,
    /// A dynamic edge's mean delay (log time minus stamp), seconds; only a bag knows it.
    pub delay_mean_s: Option<f64>,
    /// A dynamic edge's longest gap between two samples, seconds.
    pub max_gap_s: Option<f64>,
    /// A dynamic edge's translation range, metres: `[min xyz, max xyz]`.
    pub translation_range_m: Option<[[f64; 3]; 2]>,
}

impl SideEdge {
    /// A static edge with its value; the other fields empty.
    pub fn fixed(parent: &str, child: &str, parent_from_child: Pose) -> SideEdge {
        SideEdge {
            value: Some(parent_from_child),
            samples: 1,
            ..SideEdge::bare(parent, child, EdgeKind::Static)
        }
    }

    /// A dynamic edge with no value and no statistics yet.
    pub fn moving(parent: &str, child: &str) -> SideEdge {
        SideEdge::bare(parent, child, EdgeKind::Dynamic)
    }

    fn bare(parent: &str, child: &str, kind: EdgeKind) -> SideEdge {
        SideEdge {
            parent: parent.to_owned(),
            child: child.to_owned(),
            kind,
            unit: None,
            authority: None,
            value: None,
            static_changes: 0,
            static_history: Vec::new(),
            static_history_dropped: 0,
            samples: 0,
            rate_hz: None,
            delay_mean_s: None,
            max_gap_s: None,
            translation_range_m: None,
        }
    }
}

/// One side of a diff: its kind and its edges, one per child frame (a tree's child has one
/// parent; a bag that gives a child two parents keeps the first edge here, and its own
/// audit names the other as `two_parents`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreeSide {
    /// What it was read from.
    pub kind: SideKind,
    /// Its edges, by child frame.
    pub edges: BTreeMap<String, SideEdge>,
    /// Frames the side names that no edge joins (a tree file's frame listed alone).
    pub lone_frames: BTreeSet<String>,
    /// Edges dropped because their child already had one (a bag that gives a child two
    /// parents, or publishes it both static and dynamic): the diff does not see them.
    pub dropped: Vec<SideEdge>,
}

impl TreeSide {
    /// An empty side of `kind`.
    pub fn new(kind: SideKind) -> TreeSide {
        TreeSide {
            kind,
            edges: BTreeMap::new(),
            lone_frames: BTreeSet::new(),
            dropped: Vec::new(),
        }
    }

    /// Adds an edge; a second edge for the same child is kept in [`TreeSide::dropped`]
    /// instead, as the tree would refuse its second parent.
    pub fn push(&mut self, edge: SideEdge) {
        if let Some(first) = self.edges.get(&edge.child) {
            log::debug!(
                "diff: {} has a second edge {} -> {} beside {} -> {}; kept the first",
                self.kind.name(),
                edge.parent,
                edge.child,
                first.parent,
                first.child
            );
            self.dropped.push(edge);
            return;
        }
        self.edges.insert(edge.child.clone(), edge);
    }

    /// Every frame the side names: each edge's parent and child, and the lone frames.
    pub fn frames(&self) -> BTreeSet<String> {
        let mut frames = self.frames_of_edges();
        frames.extend(self.lone_frames.iter().cloned());
        frames
    }

    fn frames_of_edges(&self) -> BTreeSet<String> {
        let mut frames = BTreeSet::new();
        for edge in self.edges.values() {
            frames.insert(edge.parent.clone());
            frames.insert(edge.child.clone());
        }
        frames
    }

    /// The side a tree holds (read from a tree file or a URDF): every edge with its unit
    /// and authority, a static edge's value, and a dynamic edge's rate and longest gap
    /// over its stamps; with `at`, a dynamic edge's value then (interpolated between its
    /// samples, its only sample for any time, none outside its samples).
    pub fn from_tree(tree: &FrameTree, kind: SideKind, at: Option<LookupTime>) -> TreeSide {
        let mut side = TreeSide::new(kind);
        for frame in tree.frames() {
            side.lone_frames.insert(frame.as_str().to_owned());
        }
        for exported in tree.export_edges() {
            side.push(edge_of_samples(&exported, at));
        }
        let named = side.frames_of_edges();
        side.lone_frames.retain(|f| !named.contains(f));
        side
    }
}

fn edge_of_samples(exported: &EdgeSamples, at: Option<LookupTime>) -> SideEdge {
    let parent = exported.parent.as_str();
    let child = exported.child.as_str();
    let mut edge = if exported.is_static {
        let last = exported.samples.last().map(|(_, pose)| *pose);
        SideEdge {
            value: last,
            static_changes: changes(exported.samples.iter().map(|(_, p)| p)),
            ..SideEdge::bare(parent, child, EdgeKind::Static)
        }
    } else {
        let stamps: Vec<i64> = exported.samples.iter().map(|(s, _)| s.nanos()).collect();
        let poses = exported.samples.iter().map(|(_, p)| p);
        SideEdge {
            value: at.and_then(|at| value_at(&exported.samples, at)),
            rate_hz: rate_of(&stamps),
            max_gap_s: max_gap_of(&stamps),
            translation_range_m: range_of(poses),
            ..SideEdge::bare(parent, child, EdgeKind::Dynamic)
        }
    };
    edge.unit = Some(exported.unit);
    edge.authority = exported.authority.as_deref().map(str::to_owned);
    edge.samples = exported.samples.len() as u64;
    edge
}

/// How many values of a sequence differ from the one before.
pub(super) fn changes<'p>(poses: impl Iterator<Item = &'p Pose>) -> usize {
    let mut count = 0;
    let mut previous: Option<&Pose> = None;
    for pose in poses {
        if previous.is_some_and(|p| p != pose) {
            count += 1;
        }
        previous = Some(pose);
    }
    count
}

/// Samples per second over the stamps: one fewer than the samples over their span.
pub(super) fn rate_of(stamps_ns: &[i64]) -> Option<f64> {
    let (first, last) = (stamps_ns.first()?, stamps_ns.last()?);
    let span_s = last.saturating_sub(*first) as f64 * 1e-9;
    (stamps_ns.len() >= 2 && span_s > 0.0).then(|| (stamps_ns.len() - 1) as f64 / span_s)
}

/// The longest gap between two consecutive stamps, seconds.
pub(super) fn max_gap_of(stamps_ns: &[i64]) -> Option<f64> {
    stamps_ns
        .windows(2)
        .map(|w| w[1].saturating_sub(w[0]))
        .max()
        .map(|ns| ns as f64 * 1e-9)
}

/// The smallest and largest translation, axis by axis.
pub(super) fn range_of<'p>(poses: impl Iterator<Item = &'p Pose>) -> Option<[[f64; 3]; 2]> {
    let mut range: Option<[[f64; 3]; 2]> = None;
    for pose in poses {
        let t = pose.translation_m;
        let r = range.get_or_insert([t, t]);
        for axis in 0..3 {
            r[0][axis] = r[0][axis].min(t[axis]);
            r[1][axis] = r[1][axis].max(t[axis]);
        }
    }
    range
}

/// The value at `at` of stamped samples (oldest first), as the tree would interpolate it:
/// the only sample at any time, the last for `Latest`, none outside the samples.
pub(super) fn value_at(samples: &[(crate::Stamp, Pose)], at: LookupTime) -> Option<Pose> {
    if let [(_, only)] = samples {
        return Some(*only);
    }
    let t = match at {
        LookupTime::Latest => return samples.last().map(|(_, p)| *p),
        LookupTime::At(stamp) => stamp.nanos(),
    };
    let after = samples.partition_point(|(s, _)| s.nanos() < t);
    let (later_stamp, later) = samples.get(after)?;
    if later_stamp.nanos() == t {
        return Some(*later);
    }
    let (earlier_stamp, earlier) = samples.get(after.checked_sub(1)?)?;
    let span = later_stamp.nanos().saturating_sub(earlier_stamp.nanos()) as f64;
    let factor = t.saturating_sub(earlier_stamp.nanos()) as f64 / span;
    Some(earlier.interpolate(later, factor))
}
