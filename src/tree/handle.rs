//! Pre-resolved edges: [`EdgeSpec`], [`EdgeHandle`], [`EdgeSample`], [`BatchReport`], and
//! the tree's inserts through a handle (the hot path for a publisher).

use super::insert::Declared;
use super::storage::{Edge, Inner};
use super::validate::validated_pose;
use super::waiters::Change;
use super::{FrameTree, TreeError};
use crate::frame::{FrameId, FrameRef, LengthUnit, Stamp};
use crate::transform::Authority;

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
    pub(super) parent: FrameId,
    pub(super) child: FrameId,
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

impl FrameTree {
    /// Resolves (creating if needed) the edge `parent -> child` and returns a handle that
    /// inserts without name lookups. Fails like an insert would: self-parent, cycle,
    /// another parent, static/dynamic or unit conflict.
    ///
    /// # Errors
    ///
    /// [`TreeError::Frame`] for a refused name, [`TreeError::SelfParent`],
    /// [`TreeError::Cycle`], [`TreeError::Reparent`] (the child has another parent),
    /// [`TreeError::StaticDynamicConflict`] or [`TreeError::UnitConflict`] (the edge exists
    /// with another declaration), [`TreeError::InvalidConfig`] for a tree whose
    /// configuration cannot hold data. A refusal creates nothing.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{EdgeSpec, FrameTree, TreeError};
    /// let tree = FrameTree::new();
    /// let handle = tree.edge_handle("odom", "base_link", EdgeSpec::default())?;
    /// assert_eq!(handle.child().as_str(), "base_link");
    /// let spec = EdgeSpec::default();
    /// assert!(matches!(tree.edge_handle("map", "base_link", spec), Err(TreeError::Reparent { .. })));
    /// # Ok::<(), TreeError>(())
    /// ```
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

    pub(super) fn handle(
        &self,
        node: u32,
        edge: &Edge,
        parent: FrameId,
        child: FrameId,
    ) -> EdgeHandle {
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
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{EdgeSample, EdgeSpec, FrameTree, TreeError};
    /// use frame_audit::Stamp;
    /// let tree = FrameTree::new();
    /// let handle = tree.edge_handle("odom", "base_link", EdgeSpec::default())?;
    /// let stamp = Stamp::from_nanos(1_000);
    /// let sample = EdgeSample { stamp, rotation_xyzw: [0.0, 0.0, 0.0, 1.0], translation: [1.0, 0.0, 0.0] };
    /// tree.insert(&handle, &sample)?;
    /// assert_eq!(tree.lookup("odom", "base_link", stamp)?.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
    /// // The same stamp again: the first sample stays.
    /// assert!(matches!(tree.insert(&handle, &sample), Err(TreeError::RepeatedStamp { .. })));
    /// // A handle is only good for the tree that made it.
    /// assert!(matches!(FrameTree::new().insert(&handle, &sample), Err(TreeError::InvalidHandle { .. })));
    /// # Ok::<(), TreeError>(())
    /// ```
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
    pub(super) fn handle_edge<'a>(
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
}
