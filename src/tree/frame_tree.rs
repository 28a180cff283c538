//! [`FrameTree`]: the tree itself, its construction and configuration, its lock, and
//! where it deliberately differs from tf2.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{RwLock, RwLockReadGuard, RwLockWriteGuard};

#[cfg(doc)]
use super::LookupTime;
use super::attach::ObserverSlot;
use super::storage::Inner;
use super::waiters::{Change, Waiters};
use super::{TreeConfig, TreeError};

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
    pub(super) id: u64,
    pub(super) config: TreeConfig,
    // Why `config` cannot hold data, if it cannot: every insert returns it.
    config_error: Option<TreeError>,
    inner: RwLock<Inner>,
    pub(super) waiters: Waiters,
    pub(super) observer: ObserverSlot,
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
            observer: ObserverSlot::default(),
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

    pub(super) fn write(&self) -> RwLockWriteGuard<'_, Inner> {
        self.inner.write().unwrap_or_else(|e| e.into_inner())
    }

    /// Wakes the waiting lookups that `change` can help; `structure_before` is the tree's
    /// structure version when the writer took the lock.
    pub(super) fn notify_waiters(&self, structure_before: u64, structure_after: u64) {
        let change = if structure_after == structure_before {
            Change::Samples
        } else {
            Change::Structure
        };
        self.waiters.notify(change);
    }

    pub(super) fn refuse_if_misconfigured(&self) -> Result<(), TreeError> {
        match &self.config_error {
            Some(error) => Err(error.clone()),
            None => Ok(()),
        }
    }
}
