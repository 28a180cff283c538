//! [`Observer`]: the one trait every listener implements, with a method per event.

use std::any::Any;

use super::{ClearEvent, InsertEvent, LookupEvent, ProgramEvent};
use crate::finding::Finding;
use crate::transform::{Transform, TransformError};

/// Hears what the library reports. Every method has an empty default, so a listener
/// implements only what it wants. Methods run on the calling thread, after the call,
/// with reporting switched off: keep them short (the recorder builds a record and queues
/// it).
pub trait Observer: Any + Send + Sync {
    /// Whether this observer wants events at all. An observer that says no (a disabled
    /// recorder) is never installed or attached, so it costs nothing.
    fn is_enabled(&self) -> bool {
        true
    }

    /// An insert into a tree, stored or refused.
    fn inserted(&self, insert: &InsertEvent<'_>) {
        let _ = insert;
    }

    /// A lookup of any form, answered or failed. Its trace holds exactly the samples the
    /// answer was computed from: both come from one walk under one read of the tree.
    fn looked_up(&self, lookup: &LookupEvent<'_>) {
        let _ = lookup;
    }

    /// [`crate::tree::FrameTree::clear`].
    fn cleared(&self, cleared: &ClearEvent) {
        let _ = cleared;
    }

    /// A composition: `factors` in composition order (`factors[0] * factors[1] * ...`),
    /// two for [`Transform::compose`], the whole chain for [`crate::check::compose_chain`].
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

    /// An event of the program's own ([`super::program_event`]).
    fn program_event(&self, event: &ProgramEvent<'_>) {
        let _ = event;
    }

    /// The process is ending (or the process default's guard was dropped): write what is
    /// left and close the output, so a file is complete. Called at most once, for the
    /// process default.
    fn finish(&self) {}
}
