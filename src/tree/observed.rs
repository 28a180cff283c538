//! An observed call: the tree's inserts and lookups as an observer hears them.
//!
//! Inserts run the plain method quiet (so the tree's own checks are not reported) and
//! report what was given and whether it was stored. Every lookup form runs its traced walk
//! once, under one read of the tree: the caller's answer and the hops the observer hears
//! come from the same samples, whatever other threads insert meanwhile.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::{
    BatchReport, EdgeHandle, EdgeSample, FrameTree, LookupTime, LookupTrace, Pose, TreeError,
};
use crate::frame::{FrameError, FrameId, FrameName, FrameRef, LengthUnit, Stamp};
use crate::observe::{
    InsertEvent, InsertForm, LookupEvent, LookupForm, Observer, Quiet, TimeTravel,
};
use crate::transform::{Authority, Transform};

/// What the record holds for a frame name nothing has interned.
pub(crate) const UNKNOWN_FRAME: &str = "<unknown frame>";
/// What the record holds for a name the name policy refused.
pub(crate) const EMPTY_FRAME: &str = "<empty frame name>";

/// The frame a call named, for the record. A name no tree has interned is recorded as
/// [`UNKNOWN_FRAME`] instead of being interned: a service that records the lookups of
/// names it was sent must not grow with them (the error keeps the name). A name that did
/// not pass the name policy (an empty one) is recorded as [`EMPTY_FRAME`].
fn recorded_frame(frame: &Result<FrameName<'_>, FrameError>) -> Option<FrameId> {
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

/// An observed call in progress, holding the observer it reports to.
pub(crate) struct Observed {
    observer: Arc<dyn Observer>,
}

/// The names and time a lookup was asked with, as given.
struct Asked<'a> {
    target: Result<FrameName<'a>, FrameError>,
    source: Result<FrameName<'a>, FrameError>,
    at: LookupTime,
}

impl<'a> Asked<'a> {
    fn new(target: &'a impl FrameRef, source: &'a impl FrameRef, at: LookupTime) -> Self {
        Asked {
            target: target.frame_name(),
            source: source.frame_name(),
            at,
        }
    }

    /// The frames for the record; `None` only if even the placeholders are refused.
    fn recorded(&self) -> Option<(FrameId, FrameId)> {
        Some((recorded_frame(&self.target)?, recorded_frame(&self.source)?))
    }
}

impl Observed {
    pub(crate) fn new(observer: Arc<dyn Observer>) -> Observed {
        Observed { observer }
    }

    /// Runs `f` on the observer, quiet.
    pub(crate) fn report(&self, f: impl FnOnce(&dyn Observer)) {
        let _quiet = Quiet::enter();
        f(self.observer.as_ref());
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
            o.inserted(&InsertEvent::of_transform(
                tree.id(),
                form,
                t,
                is_static,
                result.as_ref().map(|_| ()),
            ))
        });
        result
    }

    pub(crate) fn reparent(self, tree: &FrameTree, t: &Transform) -> Result<(), TreeError> {
        let result = {
            let _quiet = Quiet::enter();
            tree.reparent(t)
        };
        self.report(|o| {
            o.inserted(&InsertEvent::of_transform(
                tree.id(),
                InsertForm::Reparent,
                t,
                t.is_static(),
                result.as_ref().map(|_| ()),
            ))
        });
        result
    }

    fn sample_event<'a>(
        tree: &FrameTree,
        form: InsertForm,
        handle: &EdgeHandle,
        sample: &EdgeSample,
        declaration: &'a (LengthUnit, bool, Option<Authority>),
        outcome: Result<(), &'a TreeError>,
    ) -> InsertEvent<'a> {
        InsertEvent {
            tree: tree.id(),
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
        let declaration = tree.declaration_of(handle.child());
        self.report(|o| {
            o.inserted(&Observed::sample_event(
                tree,
                InsertForm::Insert,
                handle,
                sample,
                &declaration,
                result.as_ref().map(|_| ()),
            ))
        });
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
        let declaration = tree.declaration_of(handle.child());
        let mut report = BatchReport::default();
        for sample in samples {
            let result = {
                let _quiet = Quiet::enter();
                tree.insert(handle, sample)
            };
            self.report(|o| {
                o.inserted(&Observed::sample_event(
                    tree,
                    InsertForm::InsertBatch,
                    handle,
                    sample,
                    &declaration,
                    result.as_ref().map(|_| ()),
                ))
            });
            match result {
                Ok(()) => report.inserted += 1,
                Err(error) => report.refused.push(error),
            }
        }
        report
    }

    /// Reports a lookup's outcome under the names it was asked with.
    fn report_lookup(
        &self,
        tree: &FrameTree,
        form: LookupForm,
        asked: &Asked<'_>,
        outcome: Result<&LookupTrace, &TreeError>,
        extra: Extra,
    ) {
        let Some((target, source)) = asked.recorded() else {
            return;
        };
        self.report(|o| {
            o.looked_up(&LookupEvent {
                tree: tree.id(),
                form,
                target,
                source,
                at: asked.at,
                time_travel: extra.time_travel,
                outcome,
                waited: extra.waited,
                data_time: extra.data_time,
            })
        });
    }

    /// The one traced walk of an observed lookup, with the names as given.
    fn traced(tree: &FrameTree, asked: &Asked<'_>) -> Result<(Pose, LookupTrace), TreeError> {
        let (target, source) = (asked.target.clone()?, asked.source.clone()?);
        tree.traced_names(target, source, asked.at)
            .map_err(|e| tree.suggest(e))
    }

    pub(crate) fn lookup(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: LookupTime,
        data_time: Option<Stamp>,
    ) -> Result<Transform, TreeError> {
        let asked = Asked::new(&target, &source, at);
        let traced = Observed::traced(tree, &asked);
        let outcome = traced.as_ref().map(|(_, trace)| trace);
        let extra = Extra {
            data_time,
            ..Extra::default()
        };
        self.report_lookup(tree, LookupForm::Lookup, &asked, outcome, extra);
        traced.map(|(_, trace)| trace.transform)
    }

    pub(crate) fn lookup_pose(
        self,
        tree: &FrameTree,
        target: FrameId,
        source: FrameId,
        at: LookupTime,
    ) -> Result<(Pose, Stamp), TreeError> {
        let asked = Asked::new(&target, &source, at);
        let traced = Observed::traced(tree, &asked);
        let outcome = traced.as_ref().map(|(_, trace)| trace);
        self.report_lookup(
            tree,
            LookupForm::LookupPose,
            &asked,
            outcome,
            Extra::default(),
        );
        traced.map(|(pose, trace)| (pose, trace.stamp))
    }

    pub(crate) fn lookup_traced(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: LookupTime,
    ) -> Result<LookupTrace, TreeError> {
        let asked = Asked::new(&target, &source, at);
        let traced = Observed::traced(tree, &asked);
        let outcome = traced.as_ref().map(|(_, trace)| trace);
        self.report_lookup(
            tree,
            LookupForm::LookupTraced,
            &asked,
            outcome,
            Extra::default(),
        );
        traced.map(|(_, trace)| trace)
    }

    pub(crate) fn lookup_at_times(
        self,
        tree: &FrameTree,
        (target, target_time): (impl FrameRef, LookupTime),
        (source, source_time): (impl FrameRef, LookupTime),
        fixed: impl FrameRef,
    ) -> Result<LookupTrace, TreeError> {
        let asked = Asked::new(&target, &source, target_time);
        let fixed = fixed.frame_name();
        let traced = (|| {
            let (t, s, f) = (asked.target.clone()?, asked.source.clone()?, fixed.clone()?);
            tree.at_times_traced_names(t, target_time, s, source_time, f)
        })()
        .map_err(|e| tree.suggest(e));
        if let Some(fixed) = recorded_frame(&fixed) {
            let extra = Extra {
                time_travel: Some(TimeTravel { source_time, fixed }),
                ..Extra::default()
            };
            self.report_lookup(
                tree,
                LookupForm::LookupAtTimes,
                &asked,
                traced.as_ref(),
                extra,
            );
        }
        traced
    }

    pub(crate) fn can_transform(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: LookupTime,
    ) -> bool {
        let asked = Asked::new(&target, &source, at);
        let traced = Observed::traced(tree, &asked);
        // The trace says why: the hops when it can, the error (with the names asked for)
        // when it cannot.
        if asked.target.is_ok() && asked.source.is_ok() {
            let outcome = traced.as_ref().map(|(_, trace)| trace);
            self.report_lookup(
                tree,
                LookupForm::CanTransform,
                &asked,
                outcome,
                Extra::default(),
            );
        }
        traced.is_ok()
    }

    pub(crate) fn lookup_wait(
        self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: LookupTime,
        timeout: Duration,
    ) -> Result<Transform, TreeError> {
        let asked = Asked::new(&target, &source, at);
        let started = Instant::now();
        let traced = (|| {
            let (t, s) = (asked.target.clone()?, asked.source.clone()?);
            tree.waiters.wait(timeout, || {
                tree.traced_names(t, s, at).map(|(_, trace)| trace)
            })
        })()
        .map_err(|e| tree.suggest(e));
        let extra = Extra {
            waited: Some(started.elapsed()),
            ..Extra::default()
        };
        self.report_lookup(tree, LookupForm::LookupWait, &asked, traced.as_ref(), extra);
        traced.map(|trace| trace.transform)
    }
}

/// What some lookup forms add to the event.
#[derive(Default)]
struct Extra {
    time_travel: Option<TimeTravel>,
    waited: Option<Duration>,
    data_time: Option<Stamp>,
}

impl FrameTree {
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
