//! Attach once, hear everything: the observer a [`FrameTree`] reports its inserts,
//! lookups and clears to, with no change at the call sites.
//!
//! A tree reports to the observer attached to it, else to the default of its thread, else
//! to the process default (see [`crate::observe`]). When nothing listens anywhere in the
//! process, each tree call pays one relaxed atomic load and a branch;
//! [`FrameTree::detach`] returns a tree to that.
//!
//! ```
//! use std::sync::{Arc, Mutex};
//! use frame_audit::observe::{LookupEvent, Observer};
//! use frame_audit::tree::FrameTree;
//! use frame_audit::{Stamp, Transform};
//!
//! #[derive(Clone, Default)]
//! struct Failures(Arc<Mutex<Vec<String>>>);
//! impl Observer for Failures {
//!     fn looked_up(&self, lookup: &LookupEvent<'_>) {
//!         if let Err(error) = lookup.outcome {
//!             self.0.lock().unwrap().push(error.to_string());
//!         }
//!     }
//! }
//!
//! let tree = FrameTree::new();
//! let failures = Failures::default();
//! tree.attach(&failures); // the one added line; the code below is unchanged
//! tree.set_transform(
//!     &Transform::builder("odom", "base_link").stamp(Stamp::from_secs_f64(1.0)?).build()?,
//! )?;
//! assert!(tree.lookup("odom", "base_link", Stamp::from_secs_f64(5.0)?).is_err());
//! assert!(failures.0.lock().unwrap()[0].contains("extrapolat"));
//! tree.detach();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, RwLock};

use super::FrameTree;
use super::observed::Observed;
use crate::observe::{self, Observer, TreeId};

/// A tree's attached observer.
#[derive(Default)]
pub(crate) struct ObserverSlot {
    // Checked before the lock, so a tree with nothing attached skips it while other trees
    // in the process listen.
    present: AtomicBool,
    attached: RwLock<Option<Arc<dyn Observer>>>,
}

impl ObserverSlot {
    fn get(&self) -> Option<Arc<dyn Observer>> {
        if !self.present.load(Ordering::Acquire) {
            return None;
        }
        self.attached
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    fn replace(&self, observer: Option<Arc<dyn Observer>>) -> Option<Arc<dyn Observer>> {
        let mut slot = self.attached.write().unwrap_or_else(|e| e.into_inner());
        self.present.store(observer.is_some(), Ordering::Release);
        let previous = std::mem::replace(&mut *slot, observer);
        match (previous.is_some(), slot.is_some()) {
            (false, true) => observe::listener_added(),
            (true, false) => observe::listener_gone(),
            _ => {}
        }
        previous
    }
}

impl std::fmt::Debug for ObserverSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.get().is_some() {
            "attached"
        } else {
            "none"
        })
    }
}

impl Drop for ObserverSlot {
    fn drop(&mut self) {
        if self.attached.get_mut().is_ok_and(|o| o.is_some()) {
            observe::listener_gone();
        }
    }
}

impl FrameTree {
    /// This tree's id in the events it reports.
    pub fn id(&self) -> TreeId {
        TreeId(self.id)
    }

    /// Attaches `observer` (a `record::Recorder`, say): from now on every insert, lookup
    /// and clear of this tree is reported to it, whatever the thread's or the process's
    /// default. Replaces an observer attached before. An observer that is not enabled (a
    /// disabled recorder) is not attached, so the tree stays at zero cost.
    ///
    /// # Examples
    ///
    /// ```
    /// use std::sync::{Arc, atomic::{AtomicUsize, Ordering}};
    /// use frame_audit::observe::{InsertEvent, Observer};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::Transform;
    ///
    /// #[derive(Clone, Default)]
    /// struct Inserts(Arc<AtomicUsize>);
    /// impl Observer for Inserts {
    ///     fn inserted(&self, _insert: &InsertEvent<'_>) {
    ///         self.0.fetch_add(1, Ordering::Relaxed);
    ///     }
    /// }
    ///
    /// let (tree, inserts) = (FrameTree::new(), Inserts::default());
    /// tree.attach(&inserts);
    /// tree.set_static_transform(&Transform::builder("base_link", "laser").build()?)?;
    /// assert!(tree.is_attached());
    /// assert_eq!(inserts.0.load(Ordering::Relaxed), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn attach(&self, observer: &(impl Observer + Clone)) {
        let observer: Arc<dyn Observer> = Arc::new(observer.clone());
        self.observer
            .replace(observer.is_enabled().then_some(observer));
    }

    /// Detaches the observer, returning it: the tree reports to the thread's or the
    /// process's default again, and costs one atomic load per call when there is none.
    pub fn detach(&self) -> Option<Arc<dyn Observer>> {
        self.observer.replace(None)
    }

    /// Whether an observer is attached to this tree.
    pub fn is_attached(&self) -> bool {
        self.observer.get().is_some()
    }

    /// The observed path's entry: `None` (one relaxed load) when nothing listens, inside
    /// an observed call or an observer (so the quiet re-entry runs the plain method), and
    /// when neither this tree nor the thread has an observer.
    #[inline(always)]
    pub(crate) fn observed(&self) -> Option<Observed> {
        if !observe::listening() {
            return None;
        }
        self.observed_slow()
    }

    /// The observed path with `observer` given (the recorder's explicit calls), whatever
    /// is attached or in force.
    #[cfg(feature = "rerun")]
    pub(crate) fn observed_by(&self, observer: Arc<dyn Observer>) -> Observed {
        Observed::new(observer)
    }

    #[cold]
    #[inline(never)]
    fn observed_slow(&self) -> Option<Observed> {
        if observe::is_quiet() {
            return None;
        }
        let observer = self.observer.get().or_else(observe::current_default)?;
        Some(Observed::new(observer))
    }
}
