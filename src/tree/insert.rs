//! Inserting into a tree: [`FrameTree::set_transform`], static edges, reparenting; every
//! sample validated before the tree is touched, every edge checked for cycles, second
//! parents and conflicting declarations.

use super::Pose;
use super::buffer::{EdgeBuffer, Refusal};
use super::storage::{Edge, Inner};
use super::validate::{rigid_sample, validated_pose};
use super::waiters::Change;
use super::{EdgeHandle, FrameTree, NONE, TreeError};
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::{Authority, Transform};

impl FrameTree {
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
        if let Some(observed) = self.observed() {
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
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::{Stamp, Transform};
    /// let tree = FrameTree::new();
    /// let mount = Transform::builder("base_link", "camera_link").translation_m([0.1, 0.0, 0.3]).build()?;
    /// tree.set_static_transform(&mount)?;
    /// // A static edge holds at every time.
    /// let far_future = Stamp::from_secs_f64(1e6)?;
    /// assert_eq!(tree.lookup("base_link", "camera_link", far_future)?.apply_point([0.0; 3]), [0.1, 0.0, 0.3]);
    /// assert!(matches!(tree.set_transform(&mount), Err(TreeError::StaticDynamicConflict { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_static_transform(&self, parent_from_child: &Transform) -> Result<(), TreeError> {
        if let Some(observed) = self.observed() {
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
        let (Some(p), Some(c)) = (inner.find_id(parent), inner.find_id(child)) else {
            return;
        };
        if let Some(edge) = inner.nodes[c as usize].edge.as_mut()
            && edge.parent == p
        {
            edge.refused += 1;
        }
    }

    /// Finds the edge `parent -> child` as declared, or creates it; refuses a self-parent,
    /// a cycle, a second parent and a conflicting declaration. A refusal creates nothing:
    /// nodes are added only once the edge is sure to be.
    pub(super) fn resolve_edge_locked(
        &self,
        inner: &mut Inner,
        parent: FrameId,
        child: FrameId,
        declared: &Declared<'_>,
    ) -> Result<EdgeHandle, TreeError> {
        if parent == child {
            return Err(TreeError::SelfParent { frame: parent });
        }
        let p = inner.find_id(parent);
        let c = inner.find_id(child);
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

    /// Stores a validated pose on the handle's edge.
    pub(super) fn store_locked(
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
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, TreeError};
    /// use frame_audit::Transform;
    /// let tree = FrameTree::new();
    /// tree.set_static_transform(&Transform::builder("table", "cup").build()?)?;
    /// // The gripper picks the cup up: it now hangs from the gripper.
    /// tree.reparent(&Transform::builder("gripper", "cup").translation_m([0.0, 0.0, 0.1]).static_edge().build()?)?;
    /// assert_eq!(tree.parent_of("cup")?.map(|f| f.as_str()), Some("gripper"));
    /// // Under its own child: a cycle, refused.
    /// let cycle = Transform::builder("cup", "gripper").build()?;
    /// assert!(matches!(tree.reparent(&cycle), Err(TreeError::Cycle { .. })));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn reparent(&self, new_parent_from_child: &Transform) -> Result<(), TreeError> {
        if let Some(observed) = self.observed() {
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
            let p = inner.find_id(parent);
            let c = inner.find_id(child);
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

/// How an insert declares its edge.
pub(super) struct Declared<'a> {
    pub(super) unit: LengthUnit,
    pub(super) is_static: bool,
    pub(super) authority: Option<&'a Authority>,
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
