//! The process-wide hook that lets [`Transform::compose`], [`Transform::inverse`] and the
//! free functions of [`crate::check`] report to whoever listens, without a new argument.
//!
//! It sits low in the stack, beside `transform` and `check`: it names their types but calls
//! nothing above them. A listener (the recorder, usually through `record::set_global` or
//! `record::with_default`) implements [`Observer`]. When nothing listens anywhere in the
//! process, every hook is one relaxed atomic load and a branch, as in `tracing`'s
//! dispatcher.
//!
//! Two rules keep a recording readable:
//! - only the outermost call is reported: a check that composes internally reports one
//!   check result, not its compositions, and the tree's own checks on insert are not
//!   reported at all (the insert is);
//! - a listener runs with reporting switched off on its thread, so the checks it runs on
//!   what it received never report back to it.
//!
//! ```
//! use std::sync::{Arc, Mutex};
//! use frame_audit::observe::{self, Observer};
//! use frame_audit::{Transform, TransformError};
//!
//! #[derive(Default)]
//! struct Count(Mutex<usize>);
//! impl Observer for Count {
//!     fn composed(&self, _factors: &[&Transform], _result: &Result<Transform, TransformError>) {
//!         *self.0.lock().unwrap() += 1;
//!     }
//! }
//!
//! let count = Arc::new(Count::default());
//! let a_from_b = Transform::builder("a", "b").translation_m([1.0, 0.0, 0.0]).build()?;
//! let b_from_c = Transform::builder("b", "c").build()?;
//! observe::with_default(count.clone(), || a_from_b.compose(&b_from_c))?;
//! a_from_b.compose(&b_from_c)?; // outside the scope: nobody hears it
//! assert_eq!(*count.0.lock().unwrap(), 1);
//! # Ok::<(), TransformError>(())
//! ```

use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, RwLock};

use crate::check::{AgreementReport, Finding, KnownPointReport};
use crate::transform::{Transform, TransformError};

/// Receives compositions, inversions and check results from anywhere in the process.
/// Every method has an empty default, so a listener implements only what it wants.
pub trait Observer: Send + Sync {
    /// A composition: `factors` in composition order (`factors[0] * factors[1] * ...`),
    /// two for [`Transform::compose`], the whole chain for
    /// [`crate::check::compose_chain`].
    fn composed(&self, factors: &[&Transform], result: &Result<Transform, TransformError>) {
        let _ = (factors, result);
    }

    /// An inversion by [`Transform::inverse`].
    fn inverted(&self, transform: &Transform, result: &Result<Transform, TransformError>) {
        let _ = (transform, result);
    }

    /// A check function's result: its name (`"determinant"`, `"audit_chain"`), the
    /// transforms it was given, and its findings (or why it could not run).
    fn checked(
        &self,
        check: &'static str,
        subjects: &[Transform],
        findings: Result<&[Finding], &TransformError>,
    ) {
        let _ = (check, subjects, findings);
    }
}

/// How many listeners exist anywhere: trees with an observer attached, a global default,
/// and scoped defaults in force. Only a hint for the fast path; the slots hold the truth.
static LISTENERS: AtomicUsize = AtomicUsize::new(0);

static GLOBAL: RwLock<Option<Arc<dyn Observer>>> = RwLock::new(None);

/// How many defaults are in force (global, scoped on any thread), checked before the
/// thread-local and the lock.
static DEFAULTS: AtomicUsize = AtomicUsize::new(0);

/// Whether a composition listener is in force anywhere (a hint, like [`listening`]).
pub(crate) fn has_default() -> bool {
    DEFAULTS.load(Ordering::Acquire) != 0
}

thread_local! {
    static SCOPED: RefCell<Option<Arc<dyn Observer>>> = const { RefCell::new(None) };
    // Above zero while this thread runs a listener or the inside of a reported call.
    static QUIET: Cell<u32> = const { Cell::new(0) };
}

/// Whether anything in the process listens: one relaxed load. Everything else in this
/// module is behind it.
#[inline(always)]
pub fn listening() -> bool {
    LISTENERS.load(Ordering::Relaxed) != 0
}

/// Counts a listener in (a tree's attachment, a default). Pair with [`listener_gone`].
pub(crate) fn listener_added() {
    LISTENERS.fetch_add(1, Ordering::Relaxed);
}

/// Counts a listener out.
pub(crate) fn listener_gone() {
    LISTENERS.fetch_sub(1, Ordering::Relaxed);
}

/// Whether this thread is inside a listener or a reported call, where nothing reports.
#[inline]
pub fn is_quiet() -> bool {
    QUIET.with(Cell::get) > 0
}

/// Runs `f` with reporting switched off on this thread (nested calls stay quiet).
pub fn quiet<R>(f: impl FnOnce() -> R) -> R {
    let _quiet = Quiet::enter();
    f()
}

/// Switches reporting off on this thread until dropped.
pub(crate) struct Quiet(());

impl Quiet {
    pub(crate) fn enter() -> Quiet {
        QUIET.with(|q| q.set(q.get() + 1));
        Quiet(())
    }
}

impl Drop for Quiet {
    fn drop(&mut self) {
        QUIET.with(|q| q.set(q.get().saturating_sub(1)));
    }
}

/// Installs `observer` as the process-wide default, replacing (and returning) the one
/// before. Threads inside [`with_default`] keep their scoped one.
pub fn set_global(observer: Arc<dyn Observer>) -> Option<Arc<dyn Observer>> {
    let mut slot = GLOBAL.write().unwrap_or_else(|e| e.into_inner());
    let previous = slot.replace(observer);
    if previous.is_none() {
        listener_added();
        DEFAULTS.fetch_add(1, Ordering::Release);
    }
    previous
}

/// Removes the process-wide default, returning it.
pub fn clear_global() -> Option<Arc<dyn Observer>> {
    let previous = GLOBAL.write().unwrap_or_else(|e| e.into_inner()).take();
    if previous.is_some() {
        listener_gone();
        DEFAULTS.fetch_sub(1, Ordering::Release);
    }
    previous
}

/// Runs `f` with `observer` as this thread's default (it wins over the global one), and
/// restores the previous default afterwards, even if `f` panics.
pub fn with_default<R>(observer: Arc<dyn Observer>, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<Arc<dyn Observer>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            SCOPED.with(|s| *s.borrow_mut() = previous);
            listener_gone();
            DEFAULTS.fetch_sub(1, Ordering::Release);
        }
    }
    listener_added();
    DEFAULTS.fetch_add(1, Ordering::Release);
    let _restore = Restore(SCOPED.with(|s| s.borrow_mut().replace(observer)));
    f()
}

/// The observer calls on this thread report to: the scoped default, else the global one;
/// `None` inside a listener or a reported call.
pub fn current() -> Option<Arc<dyn Observer>> {
    if !listening() || is_quiet() {
        return None;
    }
    current_slow()
}

#[cold]
fn current_slow() -> Option<Arc<dyn Observer>> {
    if !has_default() {
        return None;
    }
    SCOPED
        .with(|s| s.borrow().clone())
        .or_else(|| GLOBAL.read().unwrap_or_else(|e| e.into_inner()).clone())
}

/// Reports a composition (called by [`Transform::compose`] and
/// [`crate::check::compose_chain`]).
#[inline]
pub(crate) fn composed(factors: &[&Transform], result: &Result<Transform, TransformError>) {
    if listening() {
        composed_slow(factors, result);
    }
}

#[cold]
fn composed_slow(factors: &[&Transform], result: &Result<Transform, TransformError>) {
    if let Some(observer) = current() {
        let _quiet = Quiet::enter();
        observer.composed(factors, result);
    }
}

/// Reports an inversion (called by [`Transform::inverse`]).
#[inline]
pub(crate) fn inverted(transform: &Transform, result: &Result<Transform, TransformError>) {
    if listening() {
        inverted_slow(transform, result);
    }
}

#[cold]
fn inverted_slow(transform: &Transform, result: &Result<Transform, TransformError>) {
    if let Some(observer) = current() {
        let _quiet = Quiet::enter();
        observer.inverted(transform, result);
    }
}

/// What a check function returns, as the findings to report.
pub(crate) trait CheckOutcome {
    fn findings(&self) -> Result<&[Finding], &TransformError>;
}

impl CheckOutcome for Vec<Finding> {
    fn findings(&self) -> Result<&[Finding], &TransformError> {
        Ok(self)
    }
}

impl CheckOutcome for Result<Vec<Finding>, TransformError> {
    fn findings(&self) -> Result<&[Finding], &TransformError> {
        self.as_deref()
    }
}

impl CheckOutcome for Result<KnownPointReport, TransformError> {
    fn findings(&self) -> Result<&[Finding], &TransformError> {
        self.as_ref().map(|r| r.findings.as_slice())
    }
}

impl CheckOutcome for Result<AgreementReport, TransformError> {
    fn findings(&self) -> Result<&[Finding], &TransformError> {
        self.as_ref().map(|r| r.findings.as_slice())
    }
}

/// Runs a check function's body and reports its result, when it is the outermost
/// reported call on this thread; the body runs quiet, so its own compositions and the
/// checks it calls are not reported one by one. `subjects` are the transforms and chains
/// the check was given (slices, so the fast path allocates nothing).
#[inline]
pub(crate) fn check<R: CheckOutcome>(
    name: &'static str,
    subjects: &[&[Transform]],
    body: impl FnOnce() -> R,
) -> R {
    if !listening() {
        return body();
    }
    check_slow(name, subjects, body)
}

#[inline(never)]
fn check_slow<R: CheckOutcome>(
    name: &'static str,
    subjects: &[&[Transform]],
    body: impl FnOnce() -> R,
) -> R {
    let observer = current();
    let outcome = {
        let _quiet = Quiet::enter();
        body()
    };
    if let Some(observer) = observer {
        let _quiet = Quiet::enter();
        let owned: Vec<Transform> = subjects.iter().flat_map(|s| s.iter().cloned()).collect();
        observer.checked(name, &owned, outcome.findings());
    }
    outcome
}
