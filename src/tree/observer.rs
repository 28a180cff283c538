//! Attach once, hear everything: an observer that a [`FrameTree`] tells about every
//! insert, lookup and clear, with no change at the call sites. The tree knows nothing of
//! Rerun; `record::Recorder` is one observer.
//!
//! A tree reports to the observer attached to it ([`FrameTree::attach`]), else to the
//! default of its thread ([`with_default`]), else to the process-wide one
//! ([`set_global`]). When nothing listens anywhere in the process, each tree call pays one
//! relaxed atomic load and a branch; [`FrameTree::detach`] returns a tree to that.
//!
//! While a call is observed it runs quiet (see [`crate::observe`]): the checks the tree
//! runs on an insert, and the lookups an observer makes while handling an event, report
//! nothing, so an observer never hears itself.
//!
//! ```
//! use std::sync::{Arc, Mutex};
//! use frame_audit::tree::observer::{LookupEvent, TreeObserver};
//! use frame_audit::tree::FrameTree;
//! use frame_audit::{Stamp, Transform};
//!
//! #[derive(Clone, Default)]
//! struct Failures(Arc<Mutex<Vec<String>>>);
//! impl TreeObserver for Failures {
//!     fn looked_up(&self, _tree: &FrameTree, lookup: &LookupEvent<'_>) {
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

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, RwLock};
use std::time::{Duration, Instant};

use super::{
    BatchReport, EdgeHandle, EdgeSample, FrameTree, Inner, LookupTime, LookupTrace, TreeError,
};
use crate::frame::{FrameId, FrameName, FrameRef, LengthUnit, Stamp};
use crate::observe::{self, Quiet};
use crate::transform::{Authority, Transform};

/// Hears a tree's inserts, lookups and clears. Every method has an empty default.
/// Methods run on the calling thread, after the call, with reporting switched off: keep
/// them short (the recorder builds a record and queues it).
pub trait TreeObserver: Send + Sync {
    /// Whether this observer wants events at all. A tree does not attach an observer that
    /// says no (a disabled recorder), so attaching one costs nothing.
    fn is_enabled(&self) -> bool {
        true
    }

    /// An insert, stored or refused.
    fn inserted(&self, tree: &FrameTree, insert: &InsertEvent<'_>) {
        let _ = (tree, insert);
    }

    /// A lookup of any form, answered or failed, with the hops of its chain.
    fn looked_up(&self, tree: &FrameTree, lookup: &LookupEvent<'_>) {
        let _ = (tree, lookup);
    }

    /// [`FrameTree::clear`].
    fn cleared(&self, tree: &FrameTree, cleared: &ClearEvent) {
        let _ = (tree, cleared);
    }
}

/// Which call inserted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum InsertForm {
    /// [`FrameTree::set_transform`].
    SetTransform,
    /// [`FrameTree::set_static_transform`].
    SetStaticTransform,
    /// [`FrameTree::insert`] through an edge handle.
    Insert,
    /// One sample of [`FrameTree::insert_batch`].
    InsertBatch,
    /// [`FrameTree::reparent`].
    Reparent,
}

impl InsertForm {
    /// The method's name, as recordings show it.
    pub fn name(self) -> &'static str {
        match self {
            InsertForm::SetTransform => "set_transform",
            InsertForm::SetStaticTransform => "set_static_transform",
            InsertForm::Insert => "insert",
            InsertForm::InsertBatch => "insert_batch",
            InsertForm::Reparent => "reparent",
        }
    }
}

/// One insert: the edge, the sample as given, and whether it was stored.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct InsertEvent<'a> {
    /// Which call.
    pub form: InsertForm,
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// The sample's stamp.
    pub stamp: Stamp,
    /// The unit the translation is given in.
    pub unit: LengthUnit,
    /// Whether the edge is static.
    pub is_static: bool,
    /// Who published it, when known.
    pub authority: Option<&'a Authority>,
    /// `parent_from_child` as given: the rotation `[x, y, z, w]` (the identity when the
    /// linear part is no rotation, which the outcome then says) ...
    pub rotation_xyzw: [f64; 4],
    /// ... and the translation, in `unit`.
    pub translation: [f64; 3],
    /// The transform, for the forms that take one.
    pub transform: Option<&'a Transform>,
    /// Stored, or refused with the reason.
    pub outcome: Result<(), &'a TreeError>,
}

impl<'a> InsertEvent<'a> {
    /// The event of an insert that took a transform.
    pub(crate) fn of_transform(
        form: InsertForm,
        t: &'a Transform,
        is_static: bool,
        outcome: Result<(), &'a TreeError>,
    ) -> InsertEvent<'a> {
        InsertEvent {
            form,
            parent: t.into_frame(),
            child: t.from_frame(),
            stamp: t.stamp(),
            unit: t.unit(),
            is_static,
            authority: t.authority(),
            rotation_xyzw: t.quat_xyzw().unwrap_or([0.0, 0.0, 0.0, 1.0]),
            translation: t.translation_given(),
            transform: Some(t),
            outcome,
        }
    }

    /// The translation in metres.
    pub fn translation_m(&self) -> [f64; 3] {
        self.translation.map(|v| self.unit.to_meters(v))
    }
}

/// Which call looked up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum LookupForm {
    /// [`FrameTree::lookup`].
    Lookup,
    /// [`FrameTree::lookup_pose`].
    LookupPose,
    /// [`FrameTree::lookup_traced`].
    LookupTraced,
    /// [`FrameTree::lookup_at_times`] (time travel).
    LookupAtTimes,
    /// [`FrameTree::lookup_wait`].
    LookupWait,
    /// [`FrameTree::can_transform`].
    CanTransform,
}

impl LookupForm {
    /// The method's name, as recordings show it.
    pub fn name(self) -> &'static str {
        match self {
            LookupForm::Lookup => "lookup",
            LookupForm::LookupPose => "lookup_pose",
            LookupForm::LookupTraced => "lookup_traced",
            LookupForm::LookupAtTimes => "lookup_at_times",
            LookupForm::LookupWait => "lookup_wait",
            LookupForm::CanTransform => "can_transform",
        }
    }
}

/// The second half of a time-travel lookup: `fixed_from_source` evaluated at
/// `source_time`, then `target_from_fixed` at the event's `at`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimeTravel {
    /// When the source side was evaluated.
    pub source_time: LookupTime,
    /// The frame that does not move.
    pub fixed: FrameId,
}

/// One lookup: what was asked, and the chain that answered it or why it failed.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct LookupEvent<'a> {
    /// Which call.
    pub form: LookupForm,
    /// The frame the answer maps into.
    pub target: FrameId,
    /// The frame the answer maps from.
    pub source: FrameId,
    /// When (the target side's time for time travel).
    pub at: LookupTime,
    /// For [`LookupForm::LookupAtTimes`]: the source side's time and the fixed frame.
    pub time_travel: Option<TimeTravel>,
    /// The chain hop by hop (for time travel, the source side's hops then the target
    /// side's), or the error. For [`LookupForm::CanTransform`] an error is the reason the
    /// answer was `false`.
    pub outcome: Result<&'a LookupTrace, &'a TreeError>,
    /// For [`LookupForm::LookupWait`]: how long the call took, waiting included.
    pub waited: Option<Duration>,
}

/// What [`FrameTree::clear`] dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct ClearEvent {
    /// Dynamic edges emptied.
    pub dynamic_edges: usize,
    /// Samples dropped.
    pub dropped_samples: usize,
    /// Static edges kept.
    pub static_edges: usize,
}

/// A tree's attached observer.
#[derive(Default)]
pub(crate) struct ObserverSlot {
    // Checked before the lock, so a tree with nothing attached skips it while other trees
    // in the process listen.
    present: AtomicBool,
    attached: RwLock<Option<Arc<dyn TreeObserver>>>,
}

impl ObserverSlot {
    fn get(&self) -> Option<Arc<dyn TreeObserver>> {
        if !self.present.load(Ordering::Acquire) {
            return None;
        }
        self.attached
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    fn replace(&self, observer: Option<Arc<dyn TreeObserver>>) -> Option<Arc<dyn TreeObserver>> {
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

static GLOBAL: RwLock<Option<Arc<dyn TreeObserver>>> = RwLock::new(None);

/// How many defaults are in force (the global one, scoped ones on any thread): checked
/// before the thread-local and the lock.
static DEFAULTS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static SCOPED: RefCell<Option<Arc<dyn TreeObserver>>> = const { RefCell::new(None) };
}

/// Makes `observer` the process-wide default for trees with nothing attached, replacing
/// (and returning) the one before. `record::set_global` calls this.
pub fn set_global(observer: Arc<dyn TreeObserver>) -> Option<Arc<dyn TreeObserver>> {
    let mut slot = GLOBAL.write().unwrap_or_else(|e| e.into_inner());
    let previous = slot.replace(observer);
    if previous.is_none() {
        observe::listener_added();
        DEFAULTS.fetch_add(1, Ordering::Release);
    }
    previous
}

/// Removes the process-wide default, returning it.
pub fn clear_global() -> Option<Arc<dyn TreeObserver>> {
    let previous = GLOBAL.write().unwrap_or_else(|e| e.into_inner()).take();
    if previous.is_some() {
        observe::listener_gone();
        DEFAULTS.fetch_sub(1, Ordering::Release);
    }
    previous
}

/// Runs `f` with `observer` as this thread's default for trees with nothing attached, and
/// restores the previous default afterwards. `record::with_default` calls this.
pub fn with_default<R>(observer: Arc<dyn TreeObserver>, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<Arc<dyn TreeObserver>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            SCOPED.with(|s| *s.borrow_mut() = previous);
            observe::listener_gone();
            DEFAULTS.fetch_sub(1, Ordering::Release);
        }
    }
    observe::listener_added();
    DEFAULTS.fetch_add(1, Ordering::Release);
    let _restore = Restore(SCOPED.with(|s| s.borrow_mut().replace(observer)));
    f()
}

fn default_observer() -> Option<Arc<dyn TreeObserver>> {
    if DEFAULTS.load(Ordering::Acquire) == 0 {
        return None;
    }
    SCOPED
        .with(|s| s.borrow().clone())
        .or_else(|| GLOBAL.read().unwrap_or_else(|e| e.into_inner()).clone())
}

/// The frame a call named, for the record. A name no tree has interned is recorded as
/// [`UNKNOWN_FRAME`] instead of being interned: a service that records the lookups of
/// names it was sent must not grow with them (the error keeps the name). A name that did
/// not pass the name policy (an empty one) is recorded as [`EMPTY_FRAME`].
fn recorded_frame(frame: &Result<FrameName<'_>, crate::frame::FrameError>) -> Option<FrameId> {
    let placeholder = match frame {
        Ok(FrameName::Id(id)) => return Some(*id),
        Ok(FrameName::Name(name)) => match FrameId::find(name) {
            Some(id) => return Some(id),
            None => UNKNOWN_FRAME,
        },
        Err(_) => EMPTY_FRAME,
    };
    FrameId::new(placeholder).ok()
}

/// What the record holds for a frame name nothing has interned.
pub(crate) const UNKNOWN_FRAME: &str = "<unknown frame>";
/// What the record holds for a name the name policy refused.
pub(crate) const EMPTY_FRAME: &str = "<empty frame name>";

type Query = (FrameId, FrameId, LookupTime);

fn query_of(
    target: &Result<FrameName<'_>, crate::frame::FrameError>,
    source: &Result<FrameName<'_>, crate::frame::FrameError>,
    at: LookupTime,
) -> Option<Query> {
    Some((recorded_frame(target)?, recorded_frame(source)?, at))
}

impl FrameTree {
    /// Attaches `observer` (a `record::Recorder`, say): from now on every insert, lookup
    /// and clear of this tree is reported to it, with no change at the call sites. Replaces
    /// an observer attached before. An observer that is not enabled (a disabled recorder)
    /// is not attached, so the tree stays at zero cost.
    ///
    /// # Examples
    ///
    /// See [the module](self).
    pub fn attach(&self, observer: &(impl TreeObserver + Clone + 'static)) {
        self.attach_shared(Arc::new(observer.clone()));
    }

    /// [`FrameTree::attach`] for an observer already behind an `Arc`.
    pub fn attach_shared(&self, observer: Arc<dyn TreeObserver>) {
        let observer = observer.is_enabled().then_some(observer);
        self.observer.replace(observer);
    }

    /// Detaches the observer, returning it: the tree reports to the thread's or the
    /// process's default again, and costs one atomic load per call when there is none.
    pub fn detach(&self) -> Option<Arc<dyn TreeObserver>> {
        self.observer.replace(None)
    }

    /// Whether an observer is attached to this tree.
    pub fn is_attached(&self) -> bool {
        self.observer.get().is_some()
    }

    /// tf2's `BufferCore::clear()`: drops every dynamic edge's history and keeps the static
    /// edges, the known frames and the tree's shape (each frame keeps its parent, unit and
    /// authority, and edge handles stay valid). Lookups through a dynamic edge fail with
    /// [`TreeError::NoData`] until new samples arrive. Reported to the observer.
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
        let cleared = self.write().clear_dynamic();
        if let Some(observed) = self.observed() {
            observed.report(|o| o.cleared(self, &cleared));
        }
    }

    /// The observed path's entry: `None` (one relaxed load) when nothing listens, and
    /// `None` inside an observed call or an observer, so the quiet re-entry runs the
    /// plain method. Also `None` when this tree has no observer and there is no default,
    /// except for the calls that run checks ([`FrameTree::observed_checking`]).
    #[inline(always)]
    pub(crate) fn observed(&self) -> Option<Observed> {
        if !observe::listening() {
            return None;
        }
        self.observed_slow(false)
    }

    /// [`FrameTree::observed`] for a call that runs checks internally (an insert): with a
    /// composition listener in force it runs quiet, so the tree's own checks are not
    /// reported as the program's.
    #[inline(always)]
    pub(crate) fn observed_checking(&self) -> Option<Observed> {
        if !observe::listening() {
            return None;
        }
        self.observed_slow(true)
    }

    #[cold]
    #[inline(never)]
    fn observed_slow(&self, runs_checks: bool) -> Option<Observed> {
        if observe::is_quiet() {
            return None;
        }
        let observer = self.observer.get().or_else(default_observer);
        (observer.is_some() || (runs_checks && observe::has_default()))
            .then_some(Observed { observer })
    }

    /// The declared unit, static flag and authority of `child`'s edge (for handle inserts,
    /// whose samples do not carry them).
    fn declaration_of(&self, child: FrameId) -> (LengthUnit, bool, Option<Authority>) {
        self.edges()
            .into_iter()
            .find(|e| e.child == child)
            .map_or((LengthUnit::Meter, false, None), |e| {
                (e.unit, e.is_static, e.authority)
            })
    }
}

impl Inner {
    /// Empties every dynamic edge's buffer; returns what was dropped and kept.
    fn clear_dynamic(&mut self) -> ClearEvent {
        let mut cleared = ClearEvent {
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

/// An observed call in progress: runs the plain method quiet, then reports. With no
/// observer (only a composition listener exists), it only keeps the tree's own checks
/// from reporting.
pub(crate) struct Observed {
    observer: Option<Arc<dyn TreeObserver>>,
}

impl Observed {
    fn report(&self, f: impl FnOnce(&dyn TreeObserver)) {
        if let Some(observer) = &self.observer {
            let _quiet = Quiet::enter();
            f(observer.as_ref());
        }
    }

    pub(crate) fn set_transform(
        self,
        tree: &FrameTree,
        t: &Transform,
        is_static: bool,
    ) -> Result<(), TreeError> {
        let result = {
            let _quiet = Quiet::enter();
            if is_static {
                tree.set_static_transform(t)
            } else {
                tree.set_transform(t)
            }
        };
        let form = if is_static {
            InsertForm::SetStaticTransform
        } else {
            InsertForm::SetTransform
        };
        self.report(|o| {
            o.inserted(
                tree,
                &InsertEvent::of_transform(form, t, is_static, result.as_ref().map(|_| ())),
            )
        });
        result
    }

    pub(crate) fn reparent(self, tree: &FrameTree, t: &Transform) -> Result<(), TreeError> {
        let result = {
            let _quiet = Quiet::enter();
            tree.reparent(t)
        };
        self.report(|o| {
            o.inserted(
                tree,
                &InsertEvent::of_transform(
                    InsertForm::Reparent,
                    t,
                    t.is_static(),
                    result.as_ref().map(|_| ()),
                ),
            )
        });
        result
    }

    fn sample_event<'a>(
        form: InsertForm,
        handle: &EdgeHandle,
        sample: &EdgeSample,
        declaration: &'a (LengthUnit, bool, Option<Authority>),
        outcome: Result<(), &'a TreeError>,
    ) -> InsertEvent<'a> {
        InsertEvent {
            form,
            parent: handle.parent(),
            child: handle.child(),
            stamp: sample.stamp,
            unit: declaration.0,
            is_static: declaration.1,
            authority: declaration.2.as_ref(),
            rotation_xyzw: sample.rotation_xyzw,
            translation: sample.translation,
            transform: None,
            outcome,
        }
    }

    pub(crate) fn insert(
        self,
        tree: &FrameTree,
        handle: &EdgeHandle,
        sample: &EdgeSample,
    ) -> Result<(), TreeError> {
        let result = {
            let _quiet = Quiet::enter();
            tree.insert(handle, sample)
        };
        if self.observer.is_some() {
            let declaration = tree.declaration_of(handle.child());
            self.report(|o| {
                o.inserted(
                    tree,
                    &Observed::sample_event(
                        InsertForm::Insert,
                        handle,
                        sample,
                        &declaration,
                        result.as_ref().map(|_| ()),
                    ),
                )
            });
        }
        result
    }

    /// Observed, a batch goes in sample by sample, so each sample's outcome is known; the
    /// report is the same.
    pub(crate) fn insert_batch(
        self,
        tree: &FrameTree,
        handle: &EdgeHandle,
        samples: &[EdgeSample],
    ) -> BatchReport {
        let Some(observer) = &self.observer else {
            let _quiet = Quiet::enter();
            return tree.insert_batch(handle, samples);
        };
        let declaration = tree.declaration_of(handle.child());
        let mut report = BatchReport::default();
        for sample in samples {
            let result = {
                let _quiet = Quiet::enter();
                tree.insert(handle, sample)
            };
            {
                let _quiet = Quiet::enter();
                observer.inserted(
                    tree,
                    &Observed::sample_event(
                        InsertForm::InsertBatch,
                        handle,
                        sample,
                        &declaration,
                        result.as_ref().map(|_| ()),
                    ),
                );
            }
            match result {
                Ok(()) => report.inserted += 1,
                Err(error) => report.refused.push(error),
            }
        }
        report
    }

    /// The hops behind an answer the plain method gave: traced again, quiet. The answer
    /// itself always comes from the plain method, so observing never changes it.
    fn trace(
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: LookupTime,
    ) -> Result<LookupTrace, TreeError> {
        let _quiet = Quiet::enter();
        tree.lookup_traced(target, source, at)
    }

    fn report_lookup(
        &self,
        tree: &FrameTree,
        form: LookupForm,
        query: Option<Query>,
        outcome: Result<&LookupTrace, &TreeError>,
        waited: Option<Duration>,
    ) {
        let Some((target, source, at)) = query else {
            return;
        };
        self.report(|o| {
            o.looked_up(
                tree,
                &LookupEvent {
                    form,
                    target,
                    source,
                    at,
                    time_travel: None,
                    outcome,
                    waited,
                },
            )
        });
    }

    /// Reports a plain lookup's outcome: its error, or the hops traced again.
    fn report_answer<T>(
        &self,
        tree: &FrameTree,
        form: LookupForm,
        query: Option<Query>,
        answer: &Result<T, TreeError>,
        waited: Option<Duration>,
    ) {
        let (Some(_), Some((target, source, at))) = (&self.observer, query) else {
            return;
        };
        match answer {
            Err(error) => self.report_lookup(tree, form, query, Err(error), waited),
            Ok(_) => {
                // A concurrent insert may change the data between the answer and its
                // trace; the trace is what the recording then shows.
                let trace = Observed::trace(tree, target, source, at);
                self.report_lookup(tree, form, query, trace.as_ref(), waited);
            }
        }
    }

    pub(crate) fn lookup(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Transform, TreeError> {
        let (target, source, at) = (target.frame_name(), source.frame_name(), at.into());
        let query = query_of(&target, &source, at);
        let answer = {
            let _quiet = Quiet::enter();
            target
                .map_err(TreeError::from)
                .and_then(|t| tree.lookup(t, source?, at))
        };
        self.report_answer(tree, LookupForm::Lookup, query, &answer, None);
        answer
    }

    pub(crate) fn lookup_pose(
        self,
        tree: &FrameTree,
        target: FrameId,
        source: FrameId,
        at: LookupTime,
    ) -> Result<(super::Pose, Stamp), TreeError> {
        let answer = {
            let _quiet = Quiet::enter();
            tree.lookup_pose(target, source, at)
        };
        self.report_answer(
            tree,
            LookupForm::LookupPose,
            Some((target, source, at)),
            &answer,
            None,
        );
        answer
    }

    pub(crate) fn lookup_traced(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<LookupTrace, TreeError> {
        let (target, source, at) = (target.frame_name(), source.frame_name(), at.into());
        let query = query_of(&target, &source, at);
        let answer = {
            let _quiet = Quiet::enter();
            target
                .map_err(TreeError::from)
                .and_then(|t| tree.lookup_traced(t, source?, at))
        };
        self.report_lookup(tree, LookupForm::LookupTraced, query, answer.as_ref(), None);
        answer
    }

    pub(crate) fn lookup_at_times(
        self,
        tree: &FrameTree,
        (target, target_time): (impl FrameRef, LookupTime),
        (source, source_time): (impl FrameRef, LookupTime),
        fixed: impl FrameRef,
    ) -> Result<Transform, TreeError> {
        let (target, source, fixed) =
            (target.frame_name(), source.frame_name(), fixed.frame_name());
        let ids = (
            recorded_frame(&target),
            recorded_frame(&source),
            recorded_frame(&fixed),
        );
        let answer = {
            let _quiet = Quiet::enter();
            (|| tree.lookup_at_times(target?, target_time, source?, source_time, fixed?))()
        };
        let (Some(observer), (Some(target_id), Some(source_id), Some(fixed_id))) =
            (&self.observer, ids)
        else {
            return answer;
        };
        // The chain as it was walked: the source side at its time, then the target side.
        let trace = answer.as_ref().map_err(Clone::clone).and_then(|found| {
            let source_side = Observed::trace(tree, fixed_id, source_id, source_time)?;
            let target_side = Observed::trace(tree, target_id, fixed_id, target_time)?;
            Ok(LookupTrace {
                transform: found.clone(),
                stamp: target_side.stamp,
                hops: source_side
                    .hops
                    .into_iter()
                    .chain(target_side.hops)
                    .collect(),
            })
        });
        let _quiet = Quiet::enter();
        observer.looked_up(
            tree,
            &LookupEvent {
                form: LookupForm::LookupAtTimes,
                target: target_id,
                source: source_id,
                at: target_time,
                time_travel: Some(TimeTravel {
                    source_time,
                    fixed: fixed_id,
                }),
                outcome: trace.as_ref(),
                waited: None,
            },
        );
        answer
    }

    pub(crate) fn can_transform(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> bool {
        let (target, source, at) = (target.frame_name(), source.frame_name(), at.into());
        let query = query_of(&target, &source, at);
        let answer = {
            let _quiet = Quiet::enter();
            match (&target, &source) {
                (Ok(t), Ok(s)) => tree.can_transform(*t, *s, at),
                _ => false,
            }
        };
        if let (Some(_), Some(_), Ok(t), Ok(s)) = (&self.observer, query, target, source) {
            // The trace says why: the hops when it can, the error (with the names asked
            // for) when it cannot.
            let trace = Observed::trace(tree, t, s, at);
            self.report_lookup(tree, LookupForm::CanTransform, query, trace.as_ref(), None);
        }
        answer
    }

    pub(crate) fn lookup_wait(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
        timeout: Duration,
    ) -> Result<Transform, TreeError> {
        let (target, source, at) = (target.frame_name(), source.frame_name(), at.into());
        let query = query_of(&target, &source, at);
        let started = Instant::now();
        let answer = {
            let _quiet = Quiet::enter();
            target
                .map_err(TreeError::from)
                .and_then(|t| tree.lookup_wait(t, source?, at, timeout))
        };
        let waited = started.elapsed();
        self.report_answer(tree, LookupForm::LookupWait, query, &answer, Some(waited));
        answer
    }
}
