//! [`FrameTree::clear`]: tf2's `BufferCore::clear()`.

use super::{FrameTree, Inner};
use crate::observe::ClearEvent;

impl FrameTree {
    /// tf2's `BufferCore::clear()`: drops every dynamic edge's history and keeps the static
    /// edges, the known frames and the tree's shape (each frame keeps its parent, unit and
    /// authority, and edge handles stay valid). Lookups through a dynamic edge fail with
    /// [`super::TreeError::NoData`] until new samples arrive. Reported to the observer.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{FrameTree, LookupTime, TreeError};
    /// use frame_audit::{Stamp, Transform};
    ///
    /// let tree = FrameTree::new();
    /// tree.set_static_transform(&Transform::builder("base_link", "camera_link").build()?)?;
    /// tree.set_transform(
    ///     &Transform::builder("odom", "base_link").stamp(Stamp::from_secs_f64(1.0)?).build()?,
    /// )?;
    /// tree.clear();
    /// assert!(tree.lookup("base_link", "camera_link", LookupTime::Latest).is_ok());
    /// assert!(matches!(
    ///     tree.lookup("odom", "base_link", LookupTime::Latest),
    ///     Err(TreeError::NoData { .. })
    /// ));
    /// assert_eq!(tree.frames().len(), 3);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn clear(&self) {
        let mut cleared = self.write().clear_dynamic();
        cleared.tree = self.id();
        if let Some(observed) = self.observed() {
            observed.report(|o| o.cleared(&cleared));
        }
    }
}

impl Inner {
    /// Empties every dynamic edge's buffer; returns what was dropped and kept.
    fn clear_dynamic(&mut self) -> ClearEvent {
        let mut cleared = ClearEvent {
            tree: crate::observe::TreeId(0),
            dynamic_edges: 0,
            dropped_samples: 0,
            static_edges: 0,
        };
        for edge in self.nodes.iter_mut().filter_map(|n| n.edge.as_mut()) {
            if edge.is_static {
                cleared.static_edges += 1;
                continue;
            }
            cleared.dynamic_edges += 1;
            cleared.dropped_samples += edge.buffer.len();
            edge.buffer = Default::default();
            edge.first_stamp = None;
        }
        cleared
    }
}
