//! The observation spine: one [`Observer`] trait that hears every event the library can
//! report, and one registry that says who hears it.
//!
//! What is reported: a tree's inserts, lookups of every form (with the hops the answer
//! used) and clears; [`Transform::compose`] and [`Transform::inverse`]; the free check
//! functions of [`crate::check`]; and the program's own events ([`program_event`]).
//!
//! Who hears it, in the manner of `tracing-core`'s dispatcher:
//! - the observer attached to a tree ([`crate::tree::FrameTree::attach`]) hears that tree;
//! - else the thread's scoped default ([`with_default`], or [`set_default`]'s guard);
//! - else the process default ([`set_global`], set once). Its observer is finished
//!   ([`Observer::finish`]) when the process exits, so a recording switched on this way is
//!   a complete file when `main` returns.
//!
//! When nothing listens anywhere in the process, every report is one relaxed atomic load
//! and a branch.
//!
//! Two rules keep what an observer hears readable:
//! - only the outermost call is reported: a check that composes internally reports one
//!   check result, not its compositions, and a tree's own checks on insert are not
//!   reported (the insert is);
//! - an observer runs with reporting switched off on its thread ([`quiet`]), so the checks
//!   and lookups it runs on what it received never report back to it.
//!
//! ```
//! use std::sync::{Arc, Mutex};
//! use frame_audit::observe::{self, Observer};
//! use frame_audit::{Transform, TransformError};
//!
//! #[derive(Clone, Default)]
//! struct Count(Arc<Mutex<usize>>);
//! impl Observer for Count {
//!     fn composed(&self, _factors: &[&Transform], _result: &Result<Transform, TransformError>) {
//!         *self.0.lock().unwrap() += 1;
//!     }
//! }
//!
//! let count = Count::default();
//! let a_from_b = Transform::builder("a", "b").translation_m([1.0, 0.0, 0.0]).build()?;
//! let b_from_c = Transform::builder("b", "c").build()?;
//! observe::with_default(&count, || a_from_b.compose(&b_from_c))?;
//! a_from_b.compose(&b_from_c)?; // outside the scope: nobody hears it
//! assert_eq!(*count.0.lock().unwrap(), 1);
//! # Ok::<(), TransformError>(())
//! ```
//!
//! Layering: the spine names only the vocabulary it carries (frames, transforms, findings,
//! a tree's traces, times and errors). The operations that report (composition, the
//! checks, the tree's calls) sit above it and call in, as `tracing`'s events do.

mod dispatch;
mod event;
mod observer;
mod report;

#[cfg(doc)]
use crate::transform::Transform;

pub use dispatch::{
    DefaultGuard, GlobalAlreadySet, global, listening, quiet, set_default, set_global, with_default,
};
pub use event::{
    ClearEvent, EventLevel, InsertEvent, InsertForm, LookupEvent, LookupForm, ProgramEvent,
    TimeTravel, TreeId,
};
pub use observer::Observer;
pub use report::program_event;

pub(crate) use dispatch::{
    Quiet, current, current_default, is_quiet, listener_added, listener_gone,
};
// Only the recorder (feature `rerun`) reads its own default back and finishes it early.
#[cfg(feature = "rerun")]
pub(crate) use dispatch::{finish_global, global_as};
pub(crate) use report::{check, composed, inverted};
