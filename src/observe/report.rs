//! The entry points the reporting operations call: compositions, inversions, checks and
//! the program's own events. Each is one relaxed load when nothing listens.

use super::{ProgramEvent, Quiet, current};
use crate::check::Finding;
use crate::transform::{Transform, TransformError};

/// Reports a composition (called by [`Transform::compose`] and
/// [`crate::check::compose_chain`]).
#[inline]
pub(crate) fn composed(factors: &[&Transform], result: &Result<Transform, TransformError>) {
    if super::listening() {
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
    if super::listening() {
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

/// Reports an event of the program's own to the thread's default (else the process
/// default): a goal, where the robot ended up, a line of text, findings of its own. With
/// nothing listening it costs one atomic load.
///
/// # Examples
///
/// ```
/// use frame_audit::observe::{self, EventLevel, ProgramEvent};
/// use frame_audit::Stamp;
///
/// // Deep in the program, with no recorder in hand: the process default hears it.
/// observe::program_event(&ProgramEvent::Line {
///     level: EventLevel::Warn,
///     text: "reach missed the cup by 0.2 m",
///     stamp: Stamp::from_secs_f64(2.0)?,
/// });
/// # Ok::<(), frame_audit::StampError>(())
/// ```
pub fn program_event(event: &ProgramEvent<'_>) {
    if super::listening()
        && let Some(observer) = current()
    {
        let _quiet = Quiet::enter();
        observer.program_event(event);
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

impl<T: AsRef<[Finding]>> CheckOutcome for Result<T, TransformError> {
    fn findings(&self) -> Result<&[Finding], &TransformError> {
        self.as_ref().map(AsRef::as_ref)
    }
}

/// Runs a check function's body and reports its result when it is the outermost reported
/// call on this thread. The body runs quiet, so its own compositions and the checks it
/// calls are not reported one by one. `subjects` are the transforms and chains the check
/// was given (slices, so the fast path allocates nothing).
#[inline]
pub(crate) fn check<R: CheckOutcome>(
    name: &'static str,
    subjects: &[&[Transform]],
    body: impl FnOnce() -> R,
) -> R {
    if !super::listening() {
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
