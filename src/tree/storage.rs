//! What a tree stores: [`Inner`], its nodes (one per frame, levels kept in parent-to-child
//! order) and each node's edge to its parent with the edge's sample buffer.

use super::NONE;
use super::buffer::EdgeBuffer;
use super::names::NameTable;
use crate::frame::{FrameId, FrameName, LengthUnit, Stamp};
use crate::transform::Authority;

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

    /// The node holding the frame `id`: [`Inner::find`] without building a `FrameName`
    /// (which can go through the stack and come back as a wider load than was stored, a
    /// stall on the insert and lookup paths).
    #[inline]
    pub(crate) fn find_id(&self, id: FrameId) -> Option<u32> {
        self.names.get_id(id)
    }

    pub(super) fn add_node(&mut self, frame: FrameId, level: i64) -> u32 {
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
    pub(super) fn attach(&mut self, parent: u32, child: u32) {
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
    pub(super) fn detach(&mut self, child: u32) {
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
