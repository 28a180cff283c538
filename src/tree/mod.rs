//! A time-buffered frame tree with ROS tf2 semantics, where every edge is typed: parent,
//! child, length unit, authority, static or dynamic, and its samples' stamps.
//!
//! ```
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::{LengthUnit, Stamp, Transform};
//!
//! let tree = FrameTree::new();
//! tree.set_static_transform(
//!     &Transform::builder("base_link", "camera_link")
//!         .translation([120.0, 0.0, 300.0], LengthUnit::Millimeter)
//!         .authority("robot.urdf")
//!         .build()?,
//! )?;
//! for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
//!     tree.set_transform(
//!         &Transform::builder("odom", "base_link")
//!             .translation_m([x, 0.0, 0.0])
//!             .stamp(Stamp::from_secs_f64(t_s)?)
//!             .authority("wheel_odometry")
//!             .build()?,
//!     )?;
//! }
//! let odom_from_camera = tree.lookup("odom", "camera_link", Stamp::from_secs_f64(1.5)?)?;
//! let p = odom_from_camera.apply_point([0.0; 3]);
//! assert!((p[0] - 0.62).abs() < 1e-12 && (p[2] - 0.3).abs() < 1e-12);
//! assert_eq!(tree.latest_common_time("odom", "camera_link")?, Stamp::from_secs_f64(2.0)?);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Policies where frame-audit deliberately differs from tf2 are listed in the README and
//! on [`FrameTree`].

mod buffer;
mod error;
pub mod export;
mod lookup;
mod names;
pub mod observer;
pub mod pose;
mod summary;
mod waiters;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{OnceLock, RwLock, RwLockReadGuard, RwLockWriteGuard};

use serde::Serialize;

use crate::check::{self, Tolerances};
use crate::frame::{FrameId, FrameName, FrameRef, LengthUnit, Stamp};
use crate::transform::{Authority, Transform};
use buffer::{EdgeBuffer, Refusal};
use names::NameTable;
use waiters::{Change, Waiters};

pub use error::{Side, TreeError};
pub use lookup::{Hop, HopDirection, HopSamples, LookupTrace};
pub use pose::Pose;
pub use summary::{EdgeSummary, TEXT_TREE_DRAWN_LEVELS};

const NONE: u32 = u32::MAX;

/// tf2's `QUATERNION_NORMALIZATION_TOLERANCE`, on the squared norm.
const QUATERNION_SQUARED_NORM_TOLERANCE: f64 = 0.01;

/// The largest translation component an edge may hold, in metres (0.1 light-year). With
/// unit quaternions, a chain of even 2^32 such edges stays below 1e25 m, so no lookup,
/// composition or interpolation of stored samples can overflow to infinity.
pub const MAX_TRANSLATION_M: f64 = 1e15;

/// How much history the tree keeps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreeConfig {
    /// Samples older than an edge's newest sample by more than this are pruned, and older
    /// inserts refused (default 10 s, as tf2).
    pub cache_window_ns: i64,
    /// At most this many samples per edge (default: no cap beyond the window).
    pub max_samples_per_edge: Option<usize>,
}

impl Default for TreeConfig {
    fn default() -> Self {
        TreeConfig {
            cache_window_ns: 10_000_000_000,
            max_samples_per_edge: None,
        }
    }
}

impl TreeConfig {
    /// Whether a tree with this configuration can hold data: a negative window or a cap
    /// of zero samples would accept every insert and store nothing.
    ///
    /// # Errors
    ///
    /// [`TreeError::InvalidConfig`] naming the field and the value.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{TreeConfig, TreeError};
    /// assert!(TreeConfig::default().validate().is_ok());
    /// let never_stores = TreeConfig { max_samples_per_edge: Some(0), ..TreeConfig::default() };
    /// assert!(matches!(never_stores.validate(), Err(TreeError::InvalidConfig { .. })));
    /// ```
    pub fn validate(&self) -> Result<(), TreeError> {
        if self.cache_window_ns < 0 {
            return Err(TreeError::InvalidConfig {
                field: "cache_window_ns",
                value: self.cache_window_ns.to_string(),
                reason: "a negative window is older than the newest sample itself",
            });
        }
        if self.max_samples_per_edge == Some(0) {
            return Err(TreeError::InvalidConfig {
                field: "max_samples_per_edge",
                value: "Some(0)".to_owned(),
                reason: "an edge capped at zero samples can hold no data",
            });
        }
        Ok(())
    }
}

/// When a lookup is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LookupTime {
    /// tf2's latest common time: the earliest of the newest stamps of the dynamic edges on
    /// the path (static edges hold at every time). tf2 spells this as time 0.
    Latest,
    /// At this stamp. Zero is an ordinary time here, not "latest".
    At(Stamp),
}

impl From<Stamp> for LookupTime {
    fn from(stamp: Stamp) -> Self {
        LookupTime::At(stamp)
    }
}

/// What an edge is declared as, for [`FrameTree::edge_handle`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EdgeSpec {
    /// The unit its samples' translations are given in.
    pub unit: LengthUnit,
    /// Who publishes it.
    pub authority: Option<Authority>,
    /// Whether it holds at every time.
    pub is_static: bool,
}

/// A sample for an edge handle: rotation and translation (in the edge's unit) at a stamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeSample {
    /// When it was measured.
    pub stamp: Stamp,
    /// Rotation `parent_from_child`, `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
    /// Translation `parent_from_child`, in the edge's unit.
    pub translation: [f64; 3],
}

/// A pre-resolved edge: inserting through it skips every name lookup.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EdgeHandle {
    tree_id: u64,
    node: u32,
    parent_node: u32,
    epoch: u32,
    parent: FrameId,
    child: FrameId,
}

impl EdgeHandle {
    /// The edge's parent frame.
    pub fn parent(&self) -> FrameId {
        self.parent
    }

    /// The edge's child frame.
    pub fn child(&self) -> FrameId {
        self.child
    }
}

/// The samples inserted in a batch and those refused, each with its reason.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchReport {
    /// How many samples were stored.
    pub inserted: usize,
    /// The refused samples' errors, in input order.
    pub refused: Vec<TreeError>,
}

#[derive(Debug)]
pub(crate) struct Edge {
    pub(crate) parent: u32,
    pub(crate) unit: LengthUnit,
    pub(crate) is_static: bool,
    pub(crate) authority: Option<Authority>,
    pub(crate) buffer: EdgeBuffer,
    pub(crate) first_stamp: Option<Stamp>,
    pub(crate) inserted: u64,
    pub(crate) refused: u64,
    pub(crate) epoch: u32,
}

impl Edge {
    /// Seconds between the oldest and newest buffered samples (zero for a static edge).
    pub(crate) fn span_s(&self) -> f64 {
        match (
            self.is_static,
            self.buffer.oldest_ns(),
            self.buffer.newest_ns(),
        ) {
            // abs_diff: the span of stamps near both ends of i64 does not fit in i64.
            (false, Some(oldest), Some(newest)) => newest.abs_diff(oldest) as f64 * 1e-9,
            _ => 0.0,
        }
    }

    /// tf2's rate: buffered samples over the span, the span floored at 0.1 ms (so a single
    /// sample reads as 10 kHz, as in tf2's summary).
    pub(crate) fn rate_hz(&self) -> f64 {
        self.buffer.len() as f64 / self.span_s().max(0.0001)
    }
}

#[derive(Debug)]
pub(crate) struct Node {
    pub(crate) frame: FrameId,
    /// The interned text of `frame`, kept here so no tree operation takes the interner's
    /// lock.
    pub(crate) name: &'static str,
    /// Strictly greater than the parent's level (not the depth: a level only has to keep
    /// that order). Lookups climb from the higher level; keeping only the order lets a
    /// new parent above a whole subtree take `level - 1` instead of renumbering it.
    pub(crate) level: i64,
    pub(crate) children: Vec<u32>,
    /// Where this node sits in its parent's `children`, for an O(1) detach.
    pub(crate) slot: u32,
    pub(crate) edge: Option<Edge>,
}

impl Node {
    #[inline]
    pub(crate) fn parent(&self) -> u32 {
        self.edge.as_ref().map_or(NONE, |e| e.parent)
    }
}

#[derive(Debug, Default)]
pub(crate) struct Inner {
    pub(crate) nodes: Vec<Node>,
    pub(crate) names: NameTable,
    /// Changes whenever a frame or an edge appears or moves, so writers can tell waiting
    /// lookups whether an insert was structural.
    pub(crate) structure_version: u64,
}

impl Inner {
    /// The node holding `frame`, if the tree knows it.
    #[inline]
    pub(crate) fn find(&self, frame: FrameName<'_>) -> Option<u32> {
        self.names.get(frame)
    }

    fn add_node(&mut self, frame: FrameId, level: i64) -> u32 {
        self.structure_version = self.structure_version.wrapping_add(1);
        let n = self.nodes.len() as u32;
        let name = frame.as_str();
        self.nodes.push(Node {
            frame,
            name,
            level,
            children: Vec::new(),
            slot: 0,
            edge: None,
        });
        self.names.insert(frame, name, n);
        n
    }

    /// The root above `node` (itself for a root), without allocating.
    pub(crate) fn root(&self, mut node: u32) -> u32 {
        while let Some(edge) = &self.nodes[node as usize].edge {
            node = edge.parent;
        }
        node
    }

    /// Hangs `child` (whose edge already names `parent`) under `parent`, raising the
    /// child's subtree only when its levels would not stay above the parent's.
    fn attach(&mut self, parent: u32, child: u32) {
        self.structure_version = self.structure_version.wrapping_add(1);
        let siblings = &mut self.nodes[parent as usize].children;
        let slot = siblings.len() as u32;
        siblings.push(child);
        self.nodes[child as usize].slot = slot;
        let parent_level = self.nodes[parent as usize].level;
        if self.nodes[child as usize].level <= parent_level {
            match parent_level.checked_add(1) {
                Some(level) => self.set_levels_below(child, level),
                None => self.renumber_levels(),
            }
        }
    }

    /// Gives `node` the level `level` and each node below it one more than its parent,
    /// with an explicit stack (a subtree can be 100,000 deep).
    fn set_levels_below(&mut self, node: u32, level: i64) {
        let mut stack = vec![(node, level)];
        while let Some((n, level)) = stack.pop() {
            self.nodes[n as usize].level = level;
            let Some(below) = level.checked_add(1) else {
                self.renumber_levels();
                return;
            };
            stack.extend(self.nodes[n as usize].children.iter().map(|&c| (c, below)));
        }
    }

    /// Levels equal to depths everywhere: the fallback if levels ever drift to the edge of
    /// `i64` (each operation moves them by at most the tree's size, so in practice never).
    fn renumber_levels(&mut self) {
        let roots: Vec<u32> = (0..self.nodes.len() as u32)
            .filter(|&n| self.nodes[n as usize].edge.is_none())
            .collect();
        let mut stack: Vec<(u32, i64)> = roots.into_iter().map(|r| (r, 0)).collect();
        while let Some((n, level)) = stack.pop() {
            self.nodes[n as usize].level = level;
            stack.extend(
                self.nodes[n as usize]
                    .children
                    .iter()
                    .map(|&c| (c, level + 1)),
            );
        }
    }

    /// Takes `child` out of its parent's children in O(1) (the order of children carries
    /// no meaning: outputs sort by name). The child's levels stay valid.
    fn detach(&mut self, child: u32) {
        self.structure_version = self.structure_version.wrapping_add(1);
        let parent = self.nodes[child as usize].parent();
        if parent == NONE {
            return;
        }
        let slot = self.nodes[child as usize].slot as usize;
        let siblings = &mut self.nodes[parent as usize].children;
        if siblings.get(slot) != Some(&child) {
            // Not reachable while `slot` is maintained; fall back to a search.
            siblings.retain(|&c| c != child);
            return;
        }
        siblings.swap_remove(slot);
        if let Some(&moved) = siblings.get(slot) {
            self.nodes[moved as usize].slot = slot as u32;
        }
    }
}

/// The frame tree. `Send + Sync`: share it behind an `Arc`; lookups take a read lock and
/// proceed in parallel, inserts take the write lock briefly.
///
/// Where it deliberately differs from tf2 (each has a test):
/// - an edge that would close a cycle is refused on insert (tf2 finds cycles only at
///   lookup, by a depth limit of 1000);
/// - a child keeps one parent: a sample naming another parent is refused with
///   [`TreeError::Reparent`] (tf2 stores a parent per sample); [`FrameTree::reparent`]
///   moves a frame on purpose and starts its history afresh;
/// - an edge is static or dynamic for life ([`TreeError::StaticDynamicConflict`]), and its
///   unit is fixed ([`TreeError::UnitConflict`]);
/// - quaternions are normalised on insert (tf2 stores them unnormalised, so its answers for
///   a quaternion of norm 1.005 carry that error into every rotation and translation);
///   both refuse `| |q|^2 - 1 | > 0.01`;
/// - infinities are refused like NaN (tf2 accepts them and answers NaN);
/// - leading `/`s are stripped everywhere, lookups included (tf2 strips one on insert and
///   refuses it in lookups);
/// - a frame looked up against itself is the identity only if the tree knows the frame (tf2
///   returns the identity for any name);
/// - [`LookupTime::Latest`] is explicit; a stamp of zero is an ordinary time.
#[derive(Debug)]
pub struct FrameTree {
    id: u64,
    config: TreeConfig,
    // Why `config` cannot hold data, if it cannot: every insert returns it.
    config_error: Option<TreeError>,
    inner: RwLock<Inner>,
    waiters: Waiters,
    observer: observer::ObserverSlot,
}

impl Default for FrameTree {
    fn default() -> Self {
        FrameTree::new()
    }
}

fn next_tree_id() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// Validates and normalises a sample's numbers into a pose in metres.
fn validated_pose(
    parent: FrameId,
    child: FrameId,
    stamp: Stamp,
    rotation_xyzw: [f64; 4],
    translation: [f64; 3],
    unit: LengthUnit,
) -> Result<Pose, TreeError> {
    if rotation_xyzw.iter().any(|v| !v.is_finite()) {
        return Err(TreeError::NonFinite {
            parent,
            child,
            stamp,
            field: "rotation",
            values: rotation_xyzw.to_vec(),
        });
    }
    if translation.iter().any(|v| !v.is_finite()) {
        return Err(TreeError::NonFinite {
            parent,
            child,
            stamp,
            field: "translation",
            values: translation.to_vec(),
        });
    }
    let [x, y, z, w] = rotation_xyzw;
    let squared_norm = x * x + y * y + z * z + w * w;
    // A squared norm that overflowed is infinite, and refused here too.
    if (squared_norm - 1.0).abs() > QUATERNION_SQUARED_NORM_TOLERANCE {
        return Err(TreeError::DenormalizedQuaternion {
            parent,
            child,
            stamp,
            norm: squared_norm.sqrt(),
        });
    }
    // Skip the square root for quaternions that are already unit to rounding.
    let rotation_xyzw = if (squared_norm - 1.0).abs() <= 4.0 * f64::EPSILON {
        rotation_xyzw
    } else {
        let norm = squared_norm.sqrt();
        rotation_xyzw.map(|v| v / norm)
    };
    let translation_m = match unit {
        LengthUnit::Meter => translation,
        other => translation.map(|v| other.to_meters(v)),
    };
    if translation_m.iter().any(|v| v.abs() > MAX_TRANSLATION_M) {
        return Err(TreeError::TranslationTooLarge {
            parent,
            child,
            stamp,
            translation_m,
            limit_m: MAX_TRANSLATION_M,
        });
    }
    Ok(Pose {
        rotation_xyzw,
        translation_m,
    })
}

impl FrameTree {
    /// An empty tree with the default 10 s window.
    pub fn new() -> FrameTree {
        FrameTree::with_config(TreeConfig::default())
    }

    /// An empty tree with the given window and cap. A configuration that
    /// [`TreeConfig::validate`] refuses gives a tree that refuses every insert with that
    /// error (never one that says `Ok` and stores nothing); [`FrameTree::try_with_config`]
    /// reports it at once.
    pub fn with_config(config: TreeConfig) -> FrameTree {
        FrameTree {
            id: next_tree_id(),
            config_error: config.validate().err(),
            config,
            inner: RwLock::new(Inner::default()),
            waiters: Waiters::default(),
            observer: observer::ObserverSlot::default(),
        }
    }

    /// An empty tree with the given window and cap, if they can hold data.
    ///
    /// # Errors
    ///
    /// [`TreeError::InvalidConfig`] for a negative window or a cap of zero samples.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeConfig};
    /// let tree = FrameTree::try_with_config(TreeConfig {
    ///     cache_window_ns: 1_000_000_000,
    ///     max_samples_per_edge: Some(100),
    /// })?;
    /// assert_eq!(tree.config().max_samples_per_edge, Some(100));
    /// assert!(FrameTree::try_with_config(TreeConfig { cache_window_ns: -1, ..TreeConfig::default() }).is_err());
    /// # Ok::<(), frame_audit::tree::TreeError>(())
    /// ```
    pub fn try_with_config(config: TreeConfig) -> Result<FrameTree, TreeError> {
        config.validate()?;
        Ok(FrameTree::with_config(config))
    }

    /// The window and cap.
    pub fn config(&self) -> &TreeConfig {
        &self.config
    }

    #[inline]
    pub(crate) fn read(&self) -> RwLockReadGuard<'_, Inner> {
        // Nothing panics while holding the lock, so a poisoned lock still holds a
        // consistent tree.
        self.inner.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self) -> RwLockWriteGuard<'_, Inner> {
        self.inner.write().unwrap_or_else(|e| e.into_inner())
    }

    /// Wakes the waiting lookups that `change` can help; `structure_before` is the tree's
    /// structure version when the writer took the lock.
    fn notify_waiters(&self, structure_before: u64, structure_after: u64) {
        let change = if structure_after == structure_before {
            Change::Samples
        } else {
            Change::Structure
        };
        self.waiters.notify(change);
    }

    fn refuse_if_misconfigured(&self) -> Result<(), TreeError> {
        match &self.config_error {
            Some(error) => Err(error.clone()),
            None => Ok(()),
        }
    }

    /// Inserts a dynamic sample of the edge `parent_from_child` (the transform's into- and
    /// from-frames). The edge takes the transform's unit and authority.
    ///
    /// # Errors
    ///
    /// The sample is refused, and the tree unchanged, with [`TreeError::NotRigid`] (a
    /// linear part that is no rotation), [`TreeError::DenormalizedQuaternion`],
    /// [`TreeError::SelfParent`], [`TreeError::Cycle`], [`TreeError::Reparent`] (another
    /// parent), [`TreeError::StaticDynamicConflict`], [`TreeError::UnitConflict`],
    /// [`TreeError::RepeatedStamp`] or [`TreeError::OutsideWindow`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// tree.set_transform(&Transform::builder("odom", "base_link").stamp(at(1.0)?).build()?)?;
    /// let other_parent = Transform::builder("map", "base_link").stamp(at(2.0)?).build()?;
    /// assert!(matches!(tree.set_transform(&other_parent), Err(TreeError::Reparent { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_transform(&self, parent_from_child: &Transform) -> Result<(), TreeError> {
        if let Some(observed) = self.observed_checking() {
            return observed.set_transform(self, parent_from_child, false);
        }
        self.set_from_transform(parent_from_child, false)
    }

    /// Inserts or replaces a static edge: one value that holds at every time.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::set_transform`] (a dynamic edge of the same frames is a
    /// [`TreeError::StaticDynamicConflict`]).
    pub fn set_static_transform(&self, parent_from_child: &Transform) -> Result<(), TreeError> {
        if let Some(observed) = self.observed_checking() {
            return observed.set_transform(self, parent_from_child, true);
        }
        self.set_from_transform(parent_from_child, true)
    }

    fn set_from_transform(&self, t: &Transform, is_static: bool) -> Result<(), TreeError> {
        self.refuse_if_misconfigured()?;
        let (parent, child) = (t.into_frame(), t.from_frame());
        let sample = rigid_sample(t)?;
        // Everything about the numbers is checked before the tree is touched, so a refused
        // sample leaves no trace but the edge's refusal count.
        let pose = match validated_pose(
            parent,
            child,
            sample.stamp,
            sample.rotation_xyzw,
            sample.translation,
            t.unit(),
        ) {
            Ok(pose) => pose,
            Err(error) => {
                self.count_refusal(parent, child);
                return Err(error);
            }
        };
        let declared = Declared {
            unit: t.unit(),
            is_static,
            authority: t.authority(),
        };
        let (result, before, after) = {
            // One lock for both finding the edge and inserting into it.
            let mut inner = self.write();
            let before = inner.structure_version;
            let result = self
                .resolve_edge_locked(&mut inner, parent, child, &declared)
                .and_then(|handle| {
                    self.store_locked(&mut inner, &handle, sample.stamp, pose, t.authority())
                });
            (result, before, inner.structure_version)
        };
        self.notify_waiters(before, after);
        result
    }

    /// Counts a refused sample on the edge `parent -> child`, if it exists.
    fn count_refusal(&self, parent: FrameId, child: FrameId) {
        let mut inner = self.write();
        let (Some(p), Some(c)) = (
            inner.find(FrameName::Id(parent)),
            inner.find(FrameName::Id(child)),
        ) else {
            return;
        };
        if let Some(edge) = inner.nodes[c as usize].edge.as_mut()
            && edge.parent == p
        {
            edge.refused += 1;
        }
    }

    /// Resolves (creating if needed) the edge `parent -> child` and returns a handle that
    /// inserts without name lookups. Fails like an insert would: self-parent, cycle,
    /// another parent, static/dynamic or unit conflict.
    pub fn edge_handle(
        &self,
        parent: impl FrameRef,
        child: impl FrameRef,
        spec: EdgeSpec,
    ) -> Result<EdgeHandle, TreeError> {
        self.refuse_if_misconfigured()?;
        let (parent, child) = (parent.to_frame_id()?, child.to_frame_id()?);
        let declared = Declared {
            unit: spec.unit,
            is_static: spec.is_static,
            authority: spec.authority.as_ref(),
        };
        let (handle, before, after) = {
            let mut inner = self.write();
            let before = inner.structure_version;
            let handle = self.resolve_edge_locked(&mut inner, parent, child, &declared);
            (handle, before, inner.structure_version)
        };
        // A new edge is a structural change even before it holds data.
        self.notify_waiters(before, after);
        handle
    }

    /// Finds the edge `parent -> child` as declared, or creates it; refuses a self-parent,
    /// a cycle, a second parent and a conflicting declaration. A refusal creates nothing:
    /// nodes are added only once the edge is sure to be.
    fn resolve_edge_locked(
        &self,
        inner: &mut Inner,
        parent: FrameId,
        child: FrameId,
        declared: &Declared<'_>,
    ) -> Result<EdgeHandle, TreeError> {
        if parent == child {
            return Err(TreeError::SelfParent { frame: parent });
        }
        let p = inner.find(FrameName::Id(parent));
        let c = inner.find(FrameName::Id(child));
        if let Some(c) = c
            && let Some(edge) = &inner.nodes[c as usize].edge
        {
            if Some(edge.parent) != p {
                return Err(TreeError::Reparent {
                    child,
                    current_parent: inner.nodes[edge.parent as usize].frame,
                    new_parent: parent,
                });
            }
            check_declared(parent, child, edge, declared)?;
            return Ok(self.handle(c, edge, parent, child));
        }
        let (p, c) = match (p, c) {
            (Some(p), Some(c)) => {
                refuse_cycle(inner, p, c, parent, child)?;
                (p, c)
            }
            // A new parent goes just above the child's subtree, a new child just below the
            // parent: neither moves any existing level.
            (None, Some(c)) => {
                let level = inner.nodes[c as usize].level.saturating_sub(1);
                (inner.add_node(parent, level), c)
            }
            (Some(p), None) => {
                let level = inner.nodes[p as usize].level.saturating_add(1);
                (p, inner.add_node(child, level))
            }
            (None, None) => (inner.add_node(parent, 0), inner.add_node(child, 1)),
        };
        let edge = Edge {
            parent: p,
            unit: declared.unit,
            is_static: declared.is_static,
            authority: declared.authority.cloned(),
            buffer: EdgeBuffer::default(),
            first_stamp: None,
            inserted: 0,
            refused: 0,
            epoch: 0,
        };
        let handle = self.handle(c, &edge, parent, child);
        inner.nodes[c as usize].edge = Some(edge);
        inner.attach(p, c);
        Ok(handle)
    }

    fn handle(&self, node: u32, edge: &Edge, parent: FrameId, child: FrameId) -> EdgeHandle {
        EdgeHandle {
            tree_id: self.id,
            node,
            parent_node: edge.parent,
            epoch: edge.epoch,
            parent,
            child,
        }
    }

    /// Inserts one sample through a handle (the hot path for a publisher).
    ///
    /// # Errors
    ///
    /// [`TreeError::InvalidHandle`] for a handle of another tree or of an edge since
    /// reparented; otherwise the sample's refusal, as [`FrameTree::set_transform`].
    pub fn insert(&self, handle: &EdgeHandle, sample: &EdgeSample) -> Result<(), TreeError> {
        if let Some(observed) = self.observed() {
            return observed.insert(self, handle, sample);
        }
        let result = {
            let mut inner = self.write();
            self.insert_locked(&mut inner, handle, sample, None)
        };
        // A handle names an edge that exists: never a structural change.
        self.waiters.notify(Change::Samples);
        result
    }

    /// Inserts many samples through a handle under one lock. Refused samples are reported,
    /// not fatal: every valid sample is stored.
    pub fn insert_batch(&self, handle: &EdgeHandle, samples: &[EdgeSample]) -> BatchReport {
        if let Some(observed) = self.observed() {
            return observed.insert_batch(self, handle, samples);
        }
        let mut report = BatchReport::default();
        {
            let mut inner = self.write();
            for sample in samples {
                match self.insert_locked(&mut inner, handle, sample, None) {
                    Ok(()) => report.inserted += 1,
                    Err(e) => report.refused.push(e),
                }
            }
        }
        self.waiters.notify(Change::Samples);
        report
    }

    /// The edge a handle names, if the handle is still valid for this tree.
    fn handle_edge<'a>(
        &self,
        inner: &'a mut Inner,
        handle: &EdgeHandle,
    ) -> Result<&'a mut Edge, TreeError> {
        let invalid = || TreeError::InvalidHandle {
            parent: handle.parent,
            child: handle.child,
        };
        if handle.tree_id != self.id {
            return Err(invalid());
        }
        inner
            .nodes
            .get_mut(handle.node as usize)
            .and_then(|n| n.edge.as_mut())
            .filter(|e| e.parent == handle.parent_node && e.epoch == handle.epoch)
            .ok_or_else(invalid)
    }

    fn insert_locked(
        &self,
        inner: &mut Inner,
        handle: &EdgeHandle,
        sample: &EdgeSample,
        authority: Option<&Authority>,
    ) -> Result<(), TreeError> {
        self.refuse_if_misconfigured()?;
        let edge = self.handle_edge(inner, handle)?;
        let pose = match validated_pose(
            handle.parent,
            handle.child,
            sample.stamp,
            sample.rotation_xyzw,
            sample.translation,
            edge.unit,
        ) {
            Ok(pose) => pose,
            Err(e) => {
                edge.refused += 1;
                return Err(e);
            }
        };
        self.store_locked(inner, handle, sample.stamp, pose, authority)
    }

    /// Stores a validated pose on the handle's edge.
    fn store_locked(
        &self,
        inner: &mut Inner,
        handle: &EdgeHandle,
        stamp: Stamp,
        pose: Pose,
        authority: Option<&Authority>,
    ) -> Result<(), TreeError> {
        let edge = self.handle_edge(inner, handle)?;
        let stamp_ns = stamp.nanos();
        let stored = if edge.is_static {
            edge.buffer.set_only(stamp_ns, pose);
            Ok(())
        } else {
            let cap = self.config.max_samples_per_edge.unwrap_or(usize::MAX);
            edge.buffer
                .insert(stamp_ns, pose, self.config.cache_window_ns, cap)
        };
        match stored {
            Ok(()) => {
                edge.inserted += 1;
                // Like tf2, the edge reports the authority of its latest sample.
                if let Some(authority) = authority
                    && edge.authority.as_ref() != Some(authority)
                {
                    edge.authority = Some(authority.clone());
                }
                edge.first_stamp = Some(edge.first_stamp.map_or(stamp, |f| f.min(stamp)));
                Ok(())
            }
            Err(refusal) => {
                edge.refused += 1;
                Err(match refusal {
                    Refusal::Repeated { kept } => TreeError::RepeatedStamp {
                        parent: handle.parent,
                        child: handle.child,
                        stamp,
                        kept: Box::new(kept),
                        refused: Box::new(pose),
                    },
                    Refusal::OutsideWindow { newest_ns } => TreeError::OutsideWindow {
                        parent: handle.parent,
                        child: handle.child,
                        stamp,
                        newest: Stamp::from_nanos(newest_ns),
                        window_ns: self.config.cache_window_ns,
                    },
                })
            }
        }
    }

    /// Moves `child` under the transform's into-frame on purpose: its old edge and samples
    /// are dropped, and the new edge starts with this sample. Refuses a cycle; a refusal
    /// changes nothing.
    ///
    /// # Errors
    ///
    /// [`TreeError::Cycle`], [`TreeError::SelfParent`], or the sample's refusal (the tree
    /// is unchanged for a refused sample).
    pub fn reparent(&self, new_parent_from_child: &Transform) -> Result<(), TreeError> {
        if let Some(observed) = self.observed_checking() {
            return observed.reparent(self, new_parent_from_child);
        }
        let t = new_parent_from_child;
        let (parent, child) = (t.into_frame(), t.from_frame());
        if parent == child {
            return Err(TreeError::SelfParent { frame: parent });
        }
        self.refuse_if_misconfigured()?;
        // Refuse a bad sample before changing the tree.
        let sample = rigid_sample(t)?;
        let pose = validated_pose(
            parent,
            child,
            sample.stamp,
            sample.rotation_xyzw,
            sample.translation,
            t.unit(),
        )?;
        let result = {
            let mut inner = self.write();
            let inner = &mut *inner;
            let p = inner.find(FrameName::Id(parent));
            let c = inner.find(FrameName::Id(child));
            if let (Some(p), Some(c)) = (p, c) {
                refuse_cycle(inner, p, c, parent, child)?;
            }
            let (p, c) = match (p, c) {
                (Some(p), Some(c)) => (p, c),
                (None, Some(c)) => {
                    let level = inner.nodes[c as usize].level.saturating_sub(1);
                    (inner.add_node(parent, level), c)
                }
                (Some(p), None) => {
                    let level = inner.nodes[p as usize].level.saturating_add(1);
                    (p, inner.add_node(child, level))
                }
                (None, None) => (inner.add_node(parent, 0), inner.add_node(child, 1)),
            };
            let old_epoch = inner.nodes[c as usize].edge.as_ref().map(|e| e.epoch);
            if old_epoch.is_some() {
                inner.detach(c);
            }
            let mut buffer = EdgeBuffer::default();
            buffer.set_only(sample.stamp.nanos(), pose);
            inner.nodes[c as usize].edge = Some(Edge {
                parent: p,
                unit: t.unit(),
                is_static: t.is_static(),
                authority: t.authority().cloned(),
                buffer,
                first_stamp: Some(sample.stamp),
                inserted: 1,
                refused: 0,
                epoch: old_epoch.map_or(0, |e| e.wrapping_add(1)),
            });
            inner.attach(p, c);
            Ok(())
        };
        if result.is_ok() {
            self.waiters.notify(Change::Structure);
        }
        result
    }
}

/// The sample a rigid transform contributes to its edge, or why it cannot be one: a
/// linear part that is not a rotation (with the check's finding), or a quaternion that tf2
/// would refuse.
fn rigid_sample(t: &Transform) -> Result<EdgeSample, TreeError> {
    let (parent, child) = (t.into_frame(), t.from_frame());
    // The default tolerances own heap data: build them once, not per insert.
    static RIGIDITY: OnceLock<Tolerances> = OnceLock::new();
    let rigidity = RIGIDITY.get_or_init(Tolerances::default);
    let mut findings = check::finite(t);
    findings.extend(check::determinant(t, rigidity));
    findings.extend(check::orthonormality(t, rigidity));
    if let Some(finding) = findings.into_iter().next() {
        return Err(TreeError::NotRigid {
            parent,
            child,
            finding: Box::new(finding),
        });
    }
    if let Some(norm) = t.quaternion_norm()
        && (norm * norm - 1.0).abs() > QUATERNION_SQUARED_NORM_TOLERANCE
    {
        return Err(TreeError::DenormalizedQuaternion {
            parent,
            child,
            stamp: t.stamp(),
            norm,
        });
    }
    // Re-derive the quaternion from the (rigid) matrix: exact to rounding.
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*t.linear()),
    );
    Ok(EdgeSample {
        stamp: t.stamp(),
        rotation_xyzw: [q.i, q.j, q.k, q.w],
        translation: t.translation_given(),
    })
}

/// How an insert declares its edge.
struct Declared<'a> {
    unit: LengthUnit,
    is_static: bool,
    authority: Option<&'a Authority>,
}

fn check_declared(
    parent: FrameId,
    child: FrameId,
    edge: &Edge,
    declared: &Declared<'_>,
) -> Result<(), TreeError> {
    if edge.is_static != declared.is_static {
        return Err(TreeError::StaticDynamicConflict {
            parent,
            child,
            edge_is_static: edge.is_static,
        });
    }
    if edge.unit != declared.unit {
        return Err(TreeError::UnitConflict {
            parent,
            child,
            edge_unit: edge.unit,
            given_unit: declared.unit,
        });
    }
    Ok(())
}

/// Refuses `parent -> child` when `child` is `parent` or one of its ancestors. Levels
/// rise strictly from parent to child, so the climb from `parent` stops at the child's
/// level: a leaf child, the common case, costs nothing.
fn refuse_cycle(
    inner: &Inner,
    p: u32,
    c: u32,
    parent: FrameId,
    child: FrameId,
) -> Result<(), TreeError> {
    if p != c && inner.nodes[c as usize].children.is_empty() {
        return Ok(());
    }
    let child_level = inner.nodes[c as usize].level;
    let mut path = vec![p];
    let mut node = p;
    while node != c && inner.nodes[node as usize].level > child_level {
        node = inner.nodes[node as usize].parent();
        if node == NONE {
            return Ok(());
        }
        path.push(node);
    }
    if node != c {
        return Ok(());
    }
    let mut path: Vec<FrameId> = path
        .iter()
        .map(|&n| inner.nodes[n as usize].frame)
        .collect();
    path.reverse();
    Err(TreeError::Cycle {
        parent,
        child,
        path,
    })
}
