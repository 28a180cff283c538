//! The walk behind every lookup: names resolved to nodes, the lowest common ancestor,
//! latest common time, and each hop evaluated at its time.

use super::Pose;
use super::buffer::{Bracket, Miss};
use super::storage::Edge;
use super::{Hop, HopDirection, HopSamples, Inner, LookupTime, LookupTrace, NONE, Side, TreeError};
use crate::frame::{FrameId, FrameName, LengthUnit, Stamp};
use crate::transform::{EdgeLabel, Transform};

/// When each edge is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Eval {
    /// Every edge at its newest sample (tf2's time 0 when the path has no dynamic edge
    /// with a stamp).
    Newest,
    /// Every edge at this time.
    At(i64),
}

impl Eval {
    pub(super) fn stamp(self) -> Stamp {
        match self {
            Eval::Newest => Stamp::ZERO,
            Eval::At(t) => Stamp::from_nanos(t),
        }
    }
}

/// Why a walk stopped: it reached a root (the frames are in different trees), or an edge
/// has no sample for the time.
#[derive(Debug, Clone, Copy)]
enum Stop {
    Root,
    Missed(u32, Miss),
}

/// A hop as the walk reports it to a tracer.
pub(super) struct WalkStep {
    node: u32,
    pub(super) direction: HopDirection,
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
    pub(super) fn resolve(&self, frame: FrameName<'_>) -> Result<u32, TreeError> {
        self.find(frame).ok_or_else(|| unknown_frame(frame))
    }

    /// [`Inner::resolve`] for an id. The id goes straight to the id table: built as a
    /// `FrameName` it went through the stack, and the table read it back wider than it was
    /// written (a store the load cannot forward from, a stall on every id lookup).
    #[inline]
    pub(super) fn resolve_id(&self, id: FrameId) -> Result<u32, TreeError> {
        self.find_id(id)
            .ok_or_else(|| unknown_frame(FrameName::Id(id)))
    }

    fn root_of(&self, node: u32) -> FrameId {
        self.nodes[self.root(node) as usize].frame
    }

    /// The lowest common ancestor of two nodes, `None` when they are in different trees.
    /// Climbs from the higher level: levels rise strictly from parent to child, so the
    /// climb never passes the ancestor (see [`super::storage::Node::level`]).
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
    /// and whether it is static. A root here means the walk ran out of tree. The reason
    /// for stopping is small, so the walk's loop carries no error: the error is built
    /// after the loop, by [`Inner::stop_error`].
    #[inline(always)]
    fn hop_at(&self, node: u32, eval: Eval) -> Result<(Pose, Bracket, u32, bool), Stop> {
        let Some(edge) = &self.nodes[node as usize].edge else {
            // The higher-level side reached a root: the frames are in different trees.
            return Err(Stop::Root);
        };
        let sampled = match (edge.is_static, eval) {
            (false, Eval::At(t_ns)) => edge.buffer.sample_at(t_ns),
            _ => edge.buffer.newest(),
        };
        match sampled {
            Ok((pose, bracket)) => Ok((pose, bracket, edge.parent, edge.is_static)),
            Err(miss) => Err(Stop::Missed(node, miss)),
        }
    }

    /// The error for a walk that stopped.
    #[cold]
    #[inline(never)]
    fn stop_error(&self, stop: Stop, target: u32, source: u32, eval: Eval) -> TreeError {
        match stop {
            Stop::Root => self.no_path(target, source),
            Stop::Missed(node, miss) => self.miss_error(node, miss, eval),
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
    pub(super) fn common_time(&self, target: u32, source: u32) -> Result<Eval, TreeError> {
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
    ///
    /// Climbs whichever side is deeper (the source side on ties) until the two meet. Each
    /// side climbs in its own inner loop, which updates one accumulator: a single loop
    /// updating either side's pose kept both in registers and ran out of them.
    #[inline]
    fn walk(
        &self,
        target: u32,
        source: u32,
        eval: Eval,
        mut on_hop: impl FnMut(WalkStep),
    ) -> Result<(Pose, bool), Stop> {
        let nodes = &self.nodes[..];
        let mut all_static = true;
        let mut lca_from_source: Option<Pose> = None;
        let mut lca_from_target: Option<Pose> = None;
        let (mut s, mut t) = (source, target);
        // Each side's level, loaded once per node: only the side that climbs changes.
        let (mut s_level, mut t_level) = (nodes[s as usize].level, nodes[t as usize].level);
        while s != t {
            while s != t && s_level >= t_level {
                s = self.step(
                    s,
                    eval,
                    &mut lca_from_source,
                    &mut all_static,
                    |pose, bracket| {
                        on_hop(WalkStep {
                            node: s,
                            direction: HopDirection::Up,
                            pose,
                            bracket,
                        })
                    },
                )?;
                s_level = nodes[s as usize].level;
            }
            while s != t && s_level < t_level {
                t = self.step(
                    t,
                    eval,
                    &mut lca_from_target,
                    &mut all_static,
                    |pose, bracket| {
                        on_hop(WalkStep {
                            node: t,
                            direction: HopDirection::Down,
                            pose,
                            bracket,
                        })
                    },
                )?;
                t_level = nodes[t as usize].level;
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

    /// [`Inner::walk`] for a lookup that reports no hops: the same climb and the same
    /// arithmetic, carrying only poses, `None` where a hop fails (the caller then walks
    /// again with [`Inner::walk`] for the error).
    #[inline(never)]
    fn walk_pose(&self, target: u32, source: u32, eval: Eval) -> Option<(Pose, bool)> {
        // One loop per kind of time, so the loop does not ask which on every edge.
        match eval {
            Eval::At(t_ns) => self.walk_pose_with(target, source, |edge| {
                if edge.is_static {
                    edge.buffer.newest_pose()
                } else {
                    edge.buffer.pose_at(t_ns)
                }
            }),
            Eval::Newest => self.walk_pose_with(target, source, |edge| edge.buffer.newest_pose()),
        }
    }

    /// [`Inner::walk_pose`] with each edge's pose from `pose_of`.
    #[inline(always)]
    fn walk_pose_with(
        &self,
        target: u32,
        source: u32,
        pose_of: impl Fn(&Edge) -> Option<Pose>,
    ) -> Option<(Pose, bool)> {
        let nodes = &self.nodes[..];
        let mut all_static = true;
        let mut lca_from_source: Option<Pose> = None;
        let mut lca_from_target: Option<Pose> = None;
        let (mut s, mut t) = (source, target);
        let (mut s_level, mut t_level) = (nodes[s as usize].level, nodes[t as usize].level);
        while s != t {
            while s != t && s_level >= t_level {
                s = self.step_pose(s, &pose_of, &mut lca_from_source, &mut all_static)?;
                s_level = nodes[s as usize].level;
            }
            while s != t && s_level < t_level {
                t = self.step_pose(t, &pose_of, &mut lca_from_target, &mut all_static)?;
                t_level = nodes[t as usize].level;
            }
        }
        let pose = match (lca_from_target, lca_from_source) {
            (None, None) => Pose::IDENTITY,
            (None, Some(source_side)) => source_side,
            (Some(target_side), None) => target_side.inverse(),
            (Some(target_side), Some(source_side)) => target_side.inverse().compose(&source_side),
        };
        Some((pose, all_static))
    }

    /// [`Inner::step`] for [`Inner::walk_pose`].
    #[inline(always)]
    fn step_pose(
        &self,
        node: u32,
        pose_of: &impl Fn(&Edge) -> Option<Pose>,
        acc: &mut Option<Pose>,
        all_static: &mut bool,
    ) -> Option<u32> {
        let edge = self.nodes[node as usize].edge.as_ref()?;
        let pose = pose_of(edge)?;
        *all_static &= edge.is_static;
        *acc = Some(match *acc {
            Some(below) => pose.compose(&below),
            None => pose,
        });
        Some(edge.parent)
    }

    /// One hop of the walk: the edge above `node` composed onto `acc` (`parent_from_node`
    /// after `node_from_start`), reported to `on_hop`; returns the parent.
    #[inline(always)]
    fn step(
        &self,
        node: u32,
        eval: Eval,
        acc: &mut Option<Pose>,
        all_static: &mut bool,
        on_hop: impl FnOnce(Pose, Bracket),
    ) -> Result<u32, Stop> {
        let (pose, bracket, parent, is_static) = self.hop_at(node, eval)?;
        *all_static &= is_static;
        *acc = Some(match *acc {
            Some(below) => pose.compose(&below),
            None => pose,
        });
        on_hop(pose, bracket);
        Ok(parent)
    }

    /// Resolves the time and walks. A frame against itself is the identity, stamped with
    /// its newest sample for [`LookupTime::Latest`] (as tf2 does). Frames in different
    /// trees give [`TreeError::NoPath`] whatever the edges' data.
    ///
    /// This is the form for lookups that report no hops: it walks with
    /// [`Inner::walk_pose`], which carries nothing but poses, and only where that walk
    /// fails walks again with [`Inner::evaluate_with`] for the error.
    #[inline(always)]
    pub(super) fn evaluate(
        &self,
        target: u32,
        source: u32,
        at: LookupTime,
    ) -> Result<(Pose, Stamp, bool), TreeError> {
        if target != source {
            let eval = match at {
                LookupTime::At(stamp) => Some(Eval::At(stamp.nanos())),
                LookupTime::Latest => self.common_time(target, source).ok(),
            };
            if let Some(eval) = eval
                && let Some((pose, all_static)) = self.walk_pose(target, source, eval)
            {
                return Ok((pose, eval.stamp(), all_static));
            }
        }
        self.evaluate_quietly(target, source, at)
    }

    /// [`Inner::evaluate`] where the pose-only walk does not answer: the same frame on both
    /// sides, or a lookup that fails.
    #[cold]
    #[inline(never)]
    fn evaluate_quietly(
        &self,
        target: u32,
        source: u32,
        at: LookupTime,
    ) -> Result<(Pose, Stamp, bool), TreeError> {
        self.evaluate_with(target, source, at, |_| {})
    }

    /// [`Inner::evaluate`], reporting each hop to `on_hop`.
    #[inline]
    pub(super) fn evaluate_with(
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
        let (pose, all_static) = self
            .walk(target, source, eval, on_hop)
            .map_err(|stop| self.stop_error(stop, target, source, eval))?;
        Ok((pose, eval.stamp(), all_static))
    }

    /// [`Inner::evaluate`] with every hop, in the order they are applied (source side up,
    /// then target side down), and the answer built from the same pose.
    pub(super) fn traced(
        &self,
        target: u32,
        source: u32,
        at: LookupTime,
    ) -> Result<(Pose, LookupTrace), TreeError> {
        let mut up = Vec::new();
        let mut down = Vec::new();
        let (pose, stamp, is_static) =
            self.evaluate_with(target, source, at, |step| match step.direction {
                HopDirection::Up => up.push(step),
                HopDirection::Down => down.push(step),
            })?;
        let hops = up
            .iter()
            .chain(down.iter().rev())
            .filter_map(|step| self.hop(step, stamp))
            .collect();
        let (target, source) = (
            self.nodes[target as usize].frame,
            self.nodes[source as usize].frame,
        );
        let trace = LookupTrace {
            transform: result_transform(target, source, stamp, &pose, is_static),
            stamp,
            hops,
        };
        Ok((pose, trace))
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
pub(super) fn result_transform(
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

impl Inner {
    /// The frames from `source` up to the common ancestor and down to `target`, in one
    /// climb (no search of one ancestor list in the other).
    pub(super) fn chain_between(
        &self,
        target: u32,
        source: u32,
    ) -> Result<Vec<FrameId>, TreeError> {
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
