//! The registry: the process default, the scoped defaults, the count of listeners that
//! keeps the fast path at one atomic load, and the quiet flag.

use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use super::Observer;

/// How many listeners exist anywhere: trees with an observer attached, the process
/// default, and scoped defaults in force. Only a hint for the fast path; the slots hold
/// the truth.
static LISTENERS: AtomicUsize = AtomicUsize::new(0);

/// How many defaults are in force (the process default, scoped ones on any thread),
/// checked before the thread-local and the global slot.
static DEFAULTS: AtomicUsize = AtomicUsize::new(0);

/// The process default: set once, never replaced, finished at exit.
static GLOBAL: OnceLock<Arc<dyn Observer>> = OnceLock::new();

thread_local! {
    static SCOPED: RefCell<Option<Arc<dyn Observer>>> = const { RefCell::new(None) };
    // Above zero while this thread runs an observer or the inside of a reported call.
    static QUIET: Cell<u32> = const { Cell::new(0) };
}

/// Whether anything in the process listens: one relaxed load. Everything else in the
/// spine is behind it.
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

fn default_added() {
    listener_added();
    DEFAULTS.fetch_add(1, Ordering::Release);
}

fn default_gone() {
    listener_gone();
    DEFAULTS.fetch_sub(1, Ordering::Release);
}

/// Whether this thread is inside an observer or a reported call, where nothing reports.
#[inline]
pub(crate) fn is_quiet() -> bool {
    QUIET.with(Cell::get) > 0
}

/// Runs `f` with reporting switched off on this thread (nested calls stay quiet): what
/// `f` does is not reported to anyone, attached observers included.
///
/// # Examples
///
/// ```
/// use frame_audit::observe;
/// use frame_audit::Transform;
///
/// let a_from_b = Transform::builder("a", "b").build()?;
/// // Part of the program's plumbing, not a composition worth recording.
/// let a_from_a = observe::quiet(|| a_from_b.compose(&a_from_b.inverse()?))?;
/// assert_eq!(a_from_a.apply_point([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]);
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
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

/// [`set_global`] was called before (or [`crate::record::global`] opened the recorder of
/// `FRAME_AUDIT_RRD`): the process default is set once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a process-wide default observer is already set; it is set once, at the start of main")]
pub struct GlobalAlreadySet;

/// Makes `observer` the process default, once, at the start of `main`: from then on every
/// tree with nothing attached, every [`crate::Transform::compose`] and
/// [`crate::Transform::inverse`], every free check function and every [`super::program_event`]
/// reports to it, on every thread that has no scoped default. When the process exits
/// (`main` returns, or [`std::process::exit`]), [`Observer::finish`] is called, so a
/// recorder's file is complete. A disabled observer is not installed (and `Ok` is
/// returned: recording is off).
///
/// # Errors
///
/// [`GlobalAlreadySet`] when a process default is already in place.
///
/// # Examples
///
/// ```
/// use std::sync::{Arc, atomic::{AtomicUsize, Ordering}};
/// use frame_audit::observe::{self, LookupEvent, Observer};
/// use frame_audit::tree::FrameTree;
/// use frame_audit::Transform;
///
/// #[derive(Clone, Default)]
/// struct Lookups(Arc<AtomicUsize>);
/// impl Observer for Lookups {
///     fn looked_up(&self, _lookup: &LookupEvent<'_>) {
///         self.0.fetch_add(1, Ordering::Relaxed);
///     }
/// }
///
/// let lookups = Lookups::default();
/// observe::set_global(&lookups)?;
/// assert!(observe::set_global(&Lookups::default()).is_err()); // set once
/// // A library's tree, on another thread: nothing is passed around.
/// std::thread::spawn(|| {
///     let tree = FrameTree::new();
///     tree.set_static_transform(&Transform::builder("base_link", "laser").build().unwrap()).unwrap();
///     tree.lookup("base_link", "laser", frame_audit::tree::LookupTime::Latest).unwrap();
/// })
/// .join()
/// .unwrap();
/// assert_eq!(lookups.0.load(Ordering::Relaxed), 1);
/// # Ok::<(), observe::GlobalAlreadySet>(())
/// ```
pub fn set_global(observer: &(impl Observer + Clone)) -> Result<(), GlobalAlreadySet> {
    if !observer.is_enabled() {
        return if GLOBAL.get().is_some() {
            Err(GlobalAlreadySet)
        } else {
            Ok(())
        };
    }
    let mut installed = false;
    GLOBAL.get_or_init(|| {
        installed = true;
        Arc::new(observer.clone())
    });
    if !installed {
        return Err(GlobalAlreadySet);
    }
    default_added();
    finish_at_exit();
    Ok(())
}

/// The process default, if one is set.
pub fn global() -> Option<&'static Arc<dyn Observer>> {
    GLOBAL.get()
}

/// The process default as the concrete type it was installed as (the recorder reads its
/// own back this way).
#[cfg(feature = "rerun")]
pub(crate) fn global_as<T: Observer>() -> Option<&'static T> {
    let observer: &'static dyn Observer = GLOBAL.get()?.as_ref();
    (observer as &dyn std::any::Any).downcast_ref::<T>()
}

/// Finishes the process default once: from the exit hook or a guard's drop, whichever
/// comes first.
pub(crate) fn finish_global() {
    static FINISHED: OnceLock<()> = OnceLock::new();
    if let Some(observer) = GLOBAL.get() {
        FINISHED.get_or_init(|| {
            let _quiet = Quiet::enter();
            observer.finish();
        });
    }
}

/// Registers [`finish_global`] to run when the process exits: statics are never dropped,
/// so without it the process default's file would end without its end-of-stream marker.
/// C's `atexit` runs when `main` returns and on [`std::process::exit`], while the other
/// threads (a recorder's writer) still run.
fn finish_at_exit() {
    #[cfg(any(unix, windows))]
    {
        unsafe extern "C" {
            fn atexit(callback: extern "C" fn()) -> std::ffi::c_int;
        }
        extern "C" fn at_exit() {
            // A panic must not cross into C.
            let _ = std::panic::catch_unwind(finish_global);
        }
        static REGISTERED: OnceLock<()> = OnceLock::new();
        REGISTERED.get_or_init(|| {
            // SAFETY: `atexit` is C's (libc, or the CRT on Windows), and `at_exit` is an
            // `extern "C"` function that never unwinds.
            if unsafe { atexit(at_exit) } != 0 {
                log::warn!("frame-audit: could not register the exit hook; finish the process default with a guard");
            }
        });
    }
}

/// Runs `f` with `observer` as this thread's default (it wins over the process default,
/// not over an observer attached to a tree), and restores the previous default
/// afterwards, even if `f` panics. A disabled observer changes nothing.
///
/// # Examples
///
/// ```
/// use std::sync::{Arc, atomic::{AtomicUsize, Ordering}};
/// use frame_audit::observe::{self, Observer};
/// use frame_audit::{Transform, TransformError};
///
/// #[derive(Clone, Default)]
/// struct Compositions(Arc<AtomicUsize>);
/// impl Observer for Compositions {
///     fn composed(&self, _f: &[&Transform], _r: &Result<Transform, TransformError>) {
///         self.0.fetch_add(1, Ordering::Relaxed);
///     }
/// }
///
/// let heard = Compositions::default();
/// let a_from_b = Transform::builder("a", "b").build()?;
/// let b_from_c = Transform::builder("b", "c").build()?;
/// let a_from_c = observe::with_default(&heard, || a_from_b.compose(&b_from_c))?;
/// a_from_b.compose(&b_from_c)?; // outside: not heard
/// assert_eq!((a_from_c.from_frame().as_str(), heard.0.load(Ordering::Relaxed)), ("c", 1));
/// # Ok::<(), TransformError>(())
/// ```
pub fn with_default<R>(observer: &(impl Observer + Clone), f: impl FnOnce() -> R) -> R {
    let _guard = set_default(observer);
    f()
}

/// Makes `observer` this thread's default until the guard is dropped (then the previous
/// default is back). A disabled observer changes nothing.
///
/// # Examples
///
/// ```
/// use std::sync::{Arc, atomic::{AtomicUsize, Ordering}};
/// use frame_audit::observe::{self, Observer};
/// use frame_audit::{Transform, TransformError};
///
/// #[derive(Clone, Default)]
/// struct Inverses(Arc<AtomicUsize>);
/// impl Observer for Inverses {
///     fn inverted(&self, _t: &Transform, _r: &Result<Transform, TransformError>) {
///         self.0.fetch_add(1, Ordering::Relaxed);
///     }
/// }
///
/// let inverses = Inverses::default();
/// let a_from_b = Transform::builder("a", "b").build()?;
/// {
///     let _guard = observe::set_default(&inverses);
///     a_from_b.inverse()?;
/// }
/// a_from_b.inverse()?; // the guard is gone
/// assert_eq!(inverses.0.load(Ordering::Relaxed), 1);
/// # Ok::<(), TransformError>(())
/// ```
pub fn set_default(observer: &(impl Observer + Clone)) -> DefaultGuard {
    if !observer.is_enabled() {
        return DefaultGuard {
            previous: None,
            active: false,
        };
    }
    default_added();
    let observer: Arc<dyn Observer> = Arc::new(observer.clone());
    let previous = SCOPED.with(|s| s.borrow_mut().replace(observer));
    DefaultGuard {
        previous,
        active: true,
    }
}

/// Restores the thread's previous default when dropped ([`set_default`]).
#[must_use = "the default is in force only while the guard lives"]
pub struct DefaultGuard {
    previous: Option<Arc<dyn Observer>>,
    active: bool,
}

impl std::fmt::Debug for DefaultGuard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DefaultGuard")
            .field("active", &self.active)
            .finish()
    }
}

impl Drop for DefaultGuard {
    fn drop(&mut self) {
        if self.active {
            let previous = self.previous.take();
            SCOPED.with(|s| *s.borrow_mut() = previous);
            default_gone();
        }
    }
}

/// The default calls on this thread report to: the scoped default, else the process one;
/// `None` inside an observer or a reported call.
#[inline]
pub(crate) fn current() -> Option<Arc<dyn Observer>> {
    if !listening() || is_quiet() {
        return None;
    }
    current_default()
}

/// The thread's default regardless of the fast-path hint (a tree with an attachment asks
/// for its own first).
#[cold]
pub(crate) fn current_default() -> Option<Arc<dyn Observer>> {
    if DEFAULTS.load(Ordering::Acquire) == 0 {
        return None;
    }
    SCOPED
        .with(|s| s.borrow().clone())
        .or_else(|| GLOBAL.get().cloned())
}
