//! Lookups: the walk through the lowest common ancestor, latest common time, traced
//! lookups, time travel through a fixed frame, and waiting for data.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::buffer::{Bracket, Miss};
use super::names::rank_suggestions;
use super::pose::Pose;
use super::{FrameTree, Inner, LookupTime, NONE, Side, TreeError};
use crate::frame::{FrameId, FrameName, FrameRef, LengthUnit, Stamp};
use crate::transform::{Authority, EdgeLabel, Transform};

/// Which way a hop crosses its edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HopDirection {
    /// From the child up to the parent: applies `parent_from_child`.
    Up,
    /// From the parent down to the child: applies `child_from_parent`.
    Down,
}

/// Which samples a hop's value came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum HopSamples {
    /// A static edge's one value.
    Static {
        /// The stamp it was inserted with.
        stamp: Stamp,
    },
    /// A sample at exactly the lookup time.
    Exact {
        /// Its stamp.
        stamp: Stamp,
    },
    /// Interpolated between two samples.
    Between {
        /// The earlier sample's stamp.
        earlier: Stamp,
        /// The later sample's stamp.
        later: Stamp,
        /// Position between them, 0 at `earlier`, 1 at `later`.
        factor: f64,
        /// The earlier sample.
        earlier_pose: Pose,
        /// The later sample.
        later_pose: Pose,
    },
}

/// One hop of a traced lookup.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hop {
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// Which way the hop crosses the edge.
    pub direction: HopDirection,
    /// The edge's declared unit.
    pub unit: LengthUnit,
    /// The edge's authority.
    pub authority: Option<Authority>,
    /// Whether the edge is static.
    pub is_static: bool,
    /// The samples used.
    pub samples: HopSamples,
    /// The edge's value `parent_from_child` at the lookup time.
    pub parent_from_child: Pose,
    /// The time the hop was evaluated at.
    pub stamp: Stamp,
}

impl Hop {
    /// The frame the hop maps into.
    pub fn into_frame(&self) -> FrameId {
        match self.direction {
            HopDirection::Up => self.parent,
            HopDirection::Down => self.child,
        }
    }

    /// The frame the hop maps from.
    pub fn from_frame(&self) -> FrameId {
        match self.direction {
            HopDirection::Up => self.child,
            HopDirection::Down => self.parent,
        }
    }

    /// The hop as a typed transform in the direction it is applied
    /// (`into_frame_from_from_frame`), labelled with the edge's unit and authority.
    pub fn transform(&self) -> Transform {
        let pose = match self.direction {
            HopDirection::Up => self.parent_from_child,
            HopDirection::Down => self.parent_from_child.inverse(),
        };
        let label = EdgeLabel {
            into: self.into_frame(),
            from: self.from_frame(),
            unit: self.unit,
            stamp: self.stamp,
            is_static: self.is_static,
            authority: self.authority.clone(),
        };
        Transform::from_rigid_parts(label, pose.rotation_xyzw, pose.translation_m)
    }
}

/// A lookup's answer with the chain that produced it.
#[derive(Debug, Clone, PartialEq)]
pub struct LookupTrace {
    /// `target_from_source`, as [`FrameTree::lookup`] returns it.
    pub transform: Transform,
    /// The time the chain was evaluated at (the latest common time for
    /// [`LookupTime::Latest`]).
    pub stamp: Stamp,
    /// The hops from the source frame to the target frame, in the order they are applied.
    pub hops: Vec<Hop>,
}

impl LookupTrace {
    /// The hops as typed transforms in composition order (`chain[0]` is the hop into the
    /// target frame), ready for [`crate::check::audit_chain`].
    pub fn chain(&self) -> Vec<Transform> {
        self.hops.iter().rev().map(Hop::transform).collect()
    }
}

/// When each edge is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Eval {
    /// Every edge at its newest sample (tf2's time 0 when the path has no dynamic edge
    /// with a stamp).
    Newest,
    /// Every edge at this time.
    At(i64),
}

impl Eval {
    fn stamp(self) -> Stamp {
        match self {
            Eval::Newest => Stamp::ZERO,
            Eval::At(t) => Stamp::from_nanos(t),
        }
    }
}

/// A hop as the walk reports it to a tracer.
struct WalkStep {
    node: u32,
    direction: HopDirection,
    pose: Pose,
    bracket: Bracket,
}

/// The error for a frame the tree does not hold, without suggestions: those are ranked
/// by [`FrameTree::suggest`] after the lock is released.
#[cold]
fn unknown_frame(frame: FrameName<'_>) -> TreeError {
    TreeError::UnknownFrame {
        frame: match frame {
            FrameName::Id(id) => id.as_str().to_owned(),
            FrameName::Name(name) => name.to_owned(),
        },
        suggestions: Vec::new(),
    }
}

impl Inner {
    #[inline]
    fn resolve(&self, frame: FrameName<'_>) -> Result<u32, TreeError> {
        self.find(frame).ok_or_else(|| unknown_frame(frame))
    }

    fn root_of(&self, node: u32) -> FrameId {
        self.nodes[self.root(node) as usize].frame
    }

    /// The lowest common ancestor of two nodes, `None` when they are in different trees.
    /// Climbs from the higher level: levels rise strictly from parent to child, so the
    /// climb never passes the ancestor (see [`super::Node::level`]).
    fn common_ancestor(&self, a: u32, b: u32) -> Option<u32> {
        let (mut a, mut b) = (a, b);
        while a != b {
            let climber = if self.nodes[a as usize].level >= self.nodes[b as usize].level {
                &mut a
            } else {
                &mut b
            };
            let parent = self.nodes[*climber as usize].parent();
            if parent == NONE {
                return None;
            }
            *climber = parent;
        }
        Some(a)
    }

    /// A lookup that failed on an edge's data between two frames that are not connected
    /// at all reports that instead: more data on that edge could never help.
    #[cold]
    fn prefer_no_path(&self, target: u32, source: u32, error: TreeError) -> TreeError {
        if matches!(error, TreeError::NoPath { .. })
            || self.common_ancestor(target, source).is_some()
        {
            error
        } else {
            self.no_path(target, source)
        }
    }

    fn no_path(&self, target: u32, source: u32) -> TreeError {
        TreeError::NoPath {
            target: self.nodes[target as usize].frame,
            source_frame: self.nodes[source as usize].frame,
            target_root: self.root_of(target),
            source_root: self.root_of(source),
        }
    }

    /// The edge above `node` at `eval`: its value, the samples it came from, its parent
    /// and whether it is static. A root here means the walk ran out of tree.
    #[inline(always)]
    fn hop_at(
        &self,
        node: u32,
        eval: Eval,
        target: u32,
        source: u32,
    ) -> Result<(Pose, Bracket, u32, bool), TreeError> {
        let Some(edge) = &self.nodes[node as usize].edge else {
            // The higher-level side reached a root: the frames are in different trees.
            return Err(self.no_path(target, source));
        };
        let sampled = match (edge.is_static, eval) {
            (false, Eval::At(t_ns)) => edge.buffer.sample_at(t_ns),
            _ => edge.buffer.newest(),
        };
        match sampled {
            Ok((pose, bracket)) => Ok((pose, bracket, edge.parent, edge.is_static)),
            Err(miss) => Err(self.miss_error(node, miss, eval)),
        }
    }

    #[cold]
    fn miss_error(&self, node: u32, miss: Miss, eval: Eval) -> TreeError {
        let n = &self.nodes[node as usize];
        let Some(edge) = n.edge.as_ref() else {
            // Only an edge can miss; a root reached here has no data to offer.
            return TreeError::NoData {
                parent: n.frame,
                child: n.frame,
            };
        };
        let parent = self.nodes[edge.parent as usize].frame;
        let child = n.frame;
        let (oldest, newest) = (edge.buffer.oldest_ns(), edge.buffer.newest_ns());
        match (miss, oldest, newest) {
            (Miss::Past | Miss::Future, Some(oldest), Some(newest)) => TreeError::Extrapolation {
                parent,
                child,
                side: if miss == Miss::Past {
                    Side::Past
                } else {
                    Side::Future
                },
                requested: eval.stamp(),
                oldest: Stamp::from_nanos(oldest),
                newest: Stamp::from_nanos(newest),
            },
            _ => TreeError::NoData { parent, child },
        }
    }

    /// tf2's latest common time on the path between two nodes: the earliest newest stamp
    /// of the dynamic edges (a newest stamp of zero counts as none, as in tf2).
    fn common_time(&self, target: u32, source: u32) -> Result<Eval, TreeError> {
        let nodes = &self.nodes;
        let mut earliest = i64::MAX;
        let mut note = |node: u32| -> Result<(), TreeError> {
            let n = &nodes[node as usize];
            let Some(edge) = n.edge.as_ref().filter(|e| !e.is_static) else {
                return Ok(()); // static edges hold at every time
            };
            match edge.buffer.newest_ns() {
                Some(0) => Ok(()),
                Some(newest) => {
                    earliest = earliest.min(newest);
                    Ok(())
                }
                None => Err(TreeError::NoData {
                    parent: nodes[edge.parent as usize].frame,
                    child: n.frame,
                }),
            }
        };
        let (mut s, mut t) = (source, target);
        while s != t {
            let climber = if nodes[s as usize].level >= nodes[t as usize].level {
                &mut s
            } else {
                &mut t
            };
            let parent = nodes[*climber as usize].parent();
            if parent == NONE {
                return Err(self.no_path(target, source));
            }
            note(*climber)?;
            *climber = parent;
        }
        Ok(if earliest == i64::MAX {
            Eval::Newest
        } else {
            Eval::At(earliest)
        })
    }

    /// `target_from_source` at `eval`, through the lowest common ancestor; nothing above
    /// it is composed. `on_hop` sees each edge (source side in order, target side from
    /// the target upwards). Returns the pose and whether every edge was static.
    #[inline]
    fn walk(
        &self,
        target: u32,
        source: u32,
        eval: Eval,
        mut on_hop: impl FnMut(WalkStep),
    ) -> Result<(Pose, bool), TreeError> {
        let nodes = &self.nodes[..];
        let mut all_static = true;
        let mut lca_from_source: Option<Pose> = None;
        let mut lca_from_target: Option<Pose> = None;
        let (mut s, mut t) = (source, target);
        // Climb whichever side is deeper (the source side on ties) until the two meet.
        // The two arms are spelled out so each accumulator stays in registers.
        while s != t {
            if nodes[s as usize].level >= nodes[t as usize].level {
                let (pose, bracket, parent, is_static) = self.hop_at(s, eval, target, source)?;
                all_static &= is_static;
                lca_from_source = Some(match lca_from_source {
                    Some(below) => pose.compose(&below),
                    None => pose,
                });
                on_hop(WalkStep {
                    node: s,
                    direction: HopDirection::Up,
                    pose,
                    bracket,
                });
                s = parent;
            } else {
                let (pose, bracket, parent, is_static) = self.hop_at(t, eval, target, source)?;
                all_static &= is_static;
                lca_from_target = Some(match lca_from_target {
                    Some(below) => pose.compose(&below),
                    None => pose,
                });
                on_hop(WalkStep {
                    node: t,
                    direction: HopDirection::Down,
                    pose,
                    bracket,
                });
                t = parent;
            }
        }
        let pose = match (lca_from_target, lca_from_source) {
            (None, None) => Pose::IDENTITY,
            (None, Some(source_side)) => source_side,
            (Some(target_side), None) => target_side.inverse(),
            (Some(target_side), Some(source_side)) => target_side.inverse().compose(&source_side),
        };
        Ok((pose, all_static))
    }

    /// Resolves the time and walks. A frame against itself is the identity, stamped with
    /// its newest sample for [`LookupTime::Latest`] (as tf2 does). Frames in different
    /// trees give [`TreeError::NoPath`] whatever the edges' data.
    #[inline]
    fn evaluate(
        &self,
        target: u32,
        source: u32,
        at: LookupTime,
        on_hop: impl FnMut(WalkStep),
    ) -> Result<(Pose, Stamp, bool), TreeError> {
        self.evaluate_connected(target, source, at, on_hop)
            .map_err(|e| self.prefer_no_path(target, source, e))
    }

    #[inline]
    fn evaluate_connected(
        &self,
        target: u32,
        source: u32,
        at: LookupTime,
        on_hop: impl FnMut(WalkStep),
    ) -> Result<(Pose, Stamp, bool), TreeError> {
        if target == source {
            let stamp = match at {
                LookupTime::At(stamp) => stamp,
                LookupTime::Latest => self.nodes[target as usize]
                    .edge
                    .as_ref()
                    .filter(|e| !e.is_static)
                    .and_then(|e| e.buffer.newest_ns())
                    .map_or(Stamp::ZERO, Stamp::from_nanos),
            };
            return Ok((Pose::IDENTITY, stamp, true));
        }
        let eval = match at {
            LookupTime::At(stamp) => Eval::At(stamp.nanos()),
            LookupTime::Latest => self.common_time(target, source)?,
        };
        let (pose, all_static) = self.walk(target, source, eval, on_hop)?;
        Ok((pose, eval.stamp(), all_static))
    }

    fn hop(&self, step: &WalkStep, stamp: Stamp) -> Option<Hop> {
        let n = &self.nodes[step.node as usize];
        let edge = n.edge.as_ref()?;
        let stored = edge.buffer.samples();
        let stamp_of = |i: usize| Stamp::from_nanos(stored[i].stamp_ns);
        let samples = match step.bracket {
            _ if edge.is_static => HopSamples::Static { stamp: stamp_of(0) },
            Bracket::Exact(i) => HopSamples::Exact { stamp: stamp_of(i) },
            Bracket::Between(i, j, factor) => HopSamples::Between {
                earlier: stamp_of(i),
                later: stamp_of(j),
                factor,
                earlier_pose: stored[i].pose,
                later_pose: stored[j].pose,
            },
        };
        let hop_stamp = match samples {
            HopSamples::Static { stamp } | HopSamples::Exact { stamp } => stamp,
            HopSamples::Between { .. } => stamp,
        };
        Some(Hop {
            parent: self.nodes[edge.parent as usize].frame,
            child: n.frame,
            direction: step.direction,
            unit: edge.unit,
            authority: edge.authority.clone(),
            is_static: edge.is_static,
            samples,
            parent_from_child: step.pose,
            stamp: hop_stamp,
        })
    }
}

#[inline]
fn result_transform(
    target: FrameId,
    source: FrameId,
    stamp: Stamp,
    pose: &Pose,
    is_static: bool,
) -> Transform {
    let label = EdgeLabel {
        into: target,
        from: source,
        unit: LengthUnit::Meter,
        stamp,
        is_static,
        authority: None,
    };
    Transform::from_rigid_parts(label, pose.rotation_xyzw, pose.translation_m)
}

impl FrameTree {
    /// `target_from_source` at `at`: maps points in `source` into `target`, as tf2's
    /// `lookupTransform(target, source, time)`. Rotations are slerped and translations
    /// interpolated linearly between the two samples around the time; static edges hold
    /// at every time. Allocates nothing. Names given as `&str` are resolved through the
    /// tree's own table and never interned, so looking up names from outside costs no
    /// memory.
    ///
    /// # Errors
    ///
    /// [`TreeError::UnknownFrame`] (with close names), [`TreeError::NoPath`] (frames in
    /// different trees), [`TreeError::Extrapolation`] (a time outside an edge's buffered
    /// range, with the range), [`TreeError::NoData`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// let at = |s| Stamp::from_secs_f64(s);
    /// for (t, x) in [(1.0, 0.0), (2.0, 2.0)] {
    ///     tree.set_transform(
    ///         &Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t)?).build()?,
    ///     )?;
    /// }
    /// let odom_from_base = tree.lookup("odom", "base_link", at(1.5)?)?;
    /// assert_eq!(odom_from_base.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
    /// assert!(matches!(tree.lookup("odom", "base_link", at(3.0)?), Err(TreeError::Extrapolation { .. })));
    /// assert!(matches!(tree.lookup("odom", "base_lnk", at(1.5)?), Err(TreeError::UnknownFrame { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[inline]
    pub fn lookup(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Transform, TreeError> {
        if let Some(observed) = self.observed() {
            return observed.lookup(self, target, source, at);
        }
        // Every argument is converted before the lock is taken: a conversion that touches
        // the tree must not deadlock.
        let at = at.into();
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        self.lookup_names(target, source, at)
            .map_err(|e| self.suggest(e))
    }

    // The generic wrapper only converts its arguments: the walk is compiled here, in this
    // crate (instantiated in each caller's crate it was measurably slower).
    fn lookup_names(
        &self,
        target: FrameName<'_>,
        source: FrameName<'_>,
        at: LookupTime,
    ) -> Result<Transform, TreeError> {
        let inner = self.read();
        let (t, s) = (inner.resolve(target)?, inner.resolve(source)?);
        let (pose, stamp, is_static) = inner.evaluate(t, s, at, |_| {})?;
        let (target, source) = (inner.nodes[t as usize].frame, inner.nodes[s as usize].frame);
        drop(inner);
        Ok(result_transform(target, source, stamp, &pose, is_static))
    }

    /// An unknown-frame error with its "did you mean" suggestions, ranked without the
    /// lock (only a bounded set of names is copied under it).
    #[cold]
    pub(crate) fn suggest(&self, error: TreeError) -> TreeError {
        match error {
            TreeError::UnknownFrame { frame, suggestions } if suggestions.is_empty() => {
                let candidates = self.read().names.candidates(&frame);
                let suggestions = rank_suggestions(&frame, &candidates);
                TreeError::UnknownFrame { frame, suggestions }
            }
            TreeError::Timeout { waited_ns, last } => TreeError::Timeout {
                waited_ns,
                last: Box::new(self.suggest(*last)),
            },
            other => other,
        }
    }

    /// [`FrameTree::lookup`] as a bare pose (rotation and translation in metres) with the
    /// time it was evaluated at: the cheapest form of a lookup.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`].
    pub fn lookup_pose(
        &self,
        target: FrameId,
        source: FrameId,
        at: LookupTime,
    ) -> Result<(Pose, Stamp), TreeError> {
        if let Some(observed) = self.observed() {
            return observed.lookup_pose(self, target, source, at);
        }
        let found = {
            let inner = self.read();
            inner
                .resolve(FrameName::Id(target))
                .and_then(|t| Ok((t, inner.resolve(FrameName::Id(source))?)))
                .and_then(|(t, s)| inner.evaluate(t, s, at, |_| {}))
        };
        match found {
            Ok((pose, stamp, _)) => Ok((pose, stamp)),
            Err(e) => Err(self.suggest(e)),
        }
    }

    /// The same answer as [`FrameTree::lookup`], with every hop: the edge, its unit and
    /// authority, the samples interpolated between, the factor and the stamps.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`].
    pub fn lookup_traced(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<LookupTrace, TreeError> {
        if let Some(observed) = self.observed() {
            return observed.lookup_traced(self, target, source, at);
        }
        let at = at.into();
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        self.lookup_traced_names(target, source, at)
            .map_err(|e| self.suggest(e))
    }

    fn lookup_traced_names(
        &self,
        target: FrameName<'_>,
        source: FrameName<'_>,
        at: LookupTime,
    ) -> Result<LookupTrace, TreeError> {
        let inner = self.read();
        let (t, s) = (inner.resolve(target)?, inner.resolve(source)?);
        let mut up = Vec::new();
        let mut down = Vec::new();
        let (pose, stamp, is_static) = inner.evaluate(t, s, at, |step| match step.direction {
            HopDirection::Up => up.push(step),
            HopDirection::Down => down.push(step),
        })?;
        let hops = up
            .iter()
            .chain(down.iter().rev())
            .filter_map(|step| inner.hop(step, stamp))
            .collect();
        let (target, source) = (inner.nodes[t as usize].frame, inner.nodes[s as usize].frame);
        Ok(LookupTrace {
            transform: result_transform(target, source, stamp, &pose, is_static),
            stamp,
            hops,
        })
    }

    /// Time travel, as tf2's advanced `lookupTransform`: `fixed_from_source` at
    /// `source_time`, then `target_from_fixed` at `target_time`. Use it to compare where
    /// something seen at one time is at another, through a frame that does not move
    /// (`odom`, `map`). The answer is stamped with the target side's time.
    ///
    /// # Errors
    ///
    /// As [`FrameTree::lookup`], for either side.
    pub fn lookup_at_times(
        &self,
        target: impl FrameRef,
        target_time: impl Into<LookupTime>,
        source: impl FrameRef,
        source_time: impl Into<LookupTime>,
        fixed: impl FrameRef,
    ) -> Result<Transform, TreeError> {
        if let Some(observed) = self.observed() {
            let (target_time, source_time) = (target_time.into(), source_time.into());
            return observed.lookup_at_times(
                self,
                (target, target_time),
                (source, source_time),
                fixed,
            );
        }
        let (target_time, source_time) = (target_time.into(), source_time.into());
        let (target, source, fixed) = (
            target.frame_name()?,
            source.frame_name()?,
            fixed.frame_name()?,
        );
        self.lookup_at_times_names(target, target_time, source, source_time, fixed)
            .map_err(|e| self.suggest(e))
    }

    fn lookup_at_times_names(
        &self,
        target: FrameName<'_>,
        target_time: LookupTime,
        source: FrameName<'_>,
        source_time: LookupTime,
        fixed: FrameName<'_>,
    ) -> Result<Transform, TreeError> {
        let inner = self.read();
        let (t, s, f) = (
            inner.resolve(target)?,
            inner.resolve(source)?,
            inner.resolve(fixed)?,
        );
        let (fixed_from_source, _, source_static) = inner.evaluate(f, s, source_time, |_| {})?;
        let (target_from_fixed, stamp, target_static) =
            inner.evaluate(t, f, target_time, |_| {})?;
        let (target, source) = (inner.nodes[t as usize].frame, inner.nodes[s as usize].frame);
        drop(inner);
        Ok(result_transform(
            target,
            source,
            stamp,
            &target_from_fixed.compose(&fixed_from_source),
            source_static && target_static,
        ))
    }

    /// Whether [`FrameTree::lookup`] would succeed now.
    pub fn can_transform(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> bool {
        if let Some(observed) = self.observed() {
            return observed.can_transform(self, target, source, at);
        }
        let at = at.into();
        let (Ok(target), Ok(source)) = (target.frame_name(), source.frame_name()) else {
            return false;
        };
        let inner = self.read();
        let (Ok(t), Ok(s)) = (inner.resolve(target), inner.resolve(source)) else {
            return false;
        };
        inner.evaluate(t, s, at, |_| {}).is_ok()
    }

    /// [`FrameTree::lookup`], waiting up to `timeout` for data another thread is about to
    /// insert (as tf2_ros's `lookupTransform` with a timeout). Errors that more data cannot
    /// fix (extrapolation into the past, say) return at once. Each retry is an ordinary
    /// lookup (suggestions are ranked once, at the end). A lookup waiting on a frame or a
    /// path that does not exist yet is woken only by structural changes (a new edge, a
    /// reparent), so it costs a publisher of samples into existing edges one atomic load
    /// per insert.
    ///
    /// # Errors
    ///
    /// [`TreeError::Timeout`] with how long it waited and the last attempt's error; an
    /// error more data cannot fix at once, as [`FrameTree::lookup`].
    pub fn lookup_wait(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
        timeout: Duration,
    ) -> Result<Transform, TreeError> {
        if let Some(observed) = self.observed() {
            return observed.lookup_wait(self, target, source, at, timeout);
        }
        let at = at.into();
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        let result = self
            .waiters
            .wait(timeout, || self.lookup_names(target, source, at));
        result.map_err(|e| self.suggest(e))
    }

    /// tf2's latest common time between two frames (see [`LookupTime::Latest`]); zero
    /// when every edge on the path is static.
    pub fn latest_common_time(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
    ) -> Result<Stamp, TreeError> {
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        let found = {
            let inner = self.read();
            inner
                .resolve(target)
                .and_then(|t| Ok((t, inner.resolve(source)?)))
                .and_then(|(t, s)| {
                    if t == s {
                        let (_, stamp, _) = inner.evaluate(t, s, LookupTime::Latest, |_| {})?;
                        return Ok(stamp);
                    }
                    Ok(inner.common_time(t, s)?.stamp())
                })
        };
        found.map_err(|e| self.suggest(e))
    }

    /// The frames a lookup passes through, from `source` to `target`.
    pub fn chain(
        &self,
        target: impl FrameRef,
        source: impl FrameRef,
    ) -> Result<Vec<FrameId>, TreeError> {
        let (target, source) = (target.frame_name()?, source.frame_name()?);
        let found = {
            let inner = self.read();
            inner
                .resolve(target)
                .and_then(|t| Ok((t, inner.resolve(source)?)))
                .and_then(|(t, s)| inner.chain_between(t, s))
        };
        found.map_err(|e| self.suggest(e))
    }

    /// Every frame the tree knows, parents that never had an edge of their own included.
    pub fn frames(&self) -> Vec<FrameId> {
        self.read().nodes.iter().map(|n| n.frame).collect()
    }

    /// The parent of `frame`, `None` for a root.
    pub fn parent_of(&self, frame: impl FrameRef) -> Result<Option<FrameId>, TreeError> {
        let frame = frame.frame_name()?;
        let found = {
            let inner = self.read();
            inner.resolve(frame).map(|n| {
                inner.nodes[n as usize]
                    .edge
                    .as_ref()
                    .map(|e| inner.nodes[e.parent as usize].frame)
            })
        };
        found.map_err(|e| self.suggest(e))
    }
}

impl Inner {
    /// The frames from `source` up to the common ancestor and down to `target`, in one
    /// climb (no search of one ancestor list in the other).
    fn chain_between(&self, target: u32, source: u32) -> Result<Vec<FrameId>, TreeError> {
        let mut up = Vec::new();
        let mut down = Vec::new();
        let (mut s, mut t) = (source, target);
        while s != t {
            let (climber, side) = if self.nodes[s as usize].level >= self.nodes[t as usize].level {
                (&mut s, &mut up)
            } else {
                (&mut t, &mut down)
            };
            let parent = self.nodes[*climber as usize].parent();
            if parent == NONE {
                return Err(self.no_path(target, source));
            }
            side.push(*climber);
            *climber = parent;
        }
        up.push(s);
        Ok(up
            .iter()
            .chain(down.iter().rev())
            .map(|&n| self.nodes[n as usize].frame)
            .collect())
    }
}
