//! The recorder as an observer: what a tree, a composition, a check function or the
//! program reports becomes a record on the writer's queue.

use super::{Inner, Recorder, model};
use crate::check::Finding;
use crate::frame::Stamp;
use crate::observe::{
    ClearEvent, InsertEvent, LookupEvent, LookupForm, Observer, ProgramEvent, TreeId,
};
use crate::transform::{Transform, TransformError};
use crate::tree::LookupTime;

impl Recorder {
    /// Notes a stamp the program used.
    pub(super) fn saw_stamp(inner: &Inner, stamp: Stamp) {
        inner
            .newest_stamp_ns
            .fetch_max(stamp.nanos(), std::sync::atomic::Ordering::Relaxed);
    }

    /// The time a lookup's stamps are checked against: its own for a lookup at a time; for
    /// a latest-time lookup, the newest stamp the program has used anywhere (an insert, a
    /// lookup, an event), so a publisher that stopped shows as a stale edge. tf-style code
    /// asks for "latest" without saying for which data; this is the best evidence of when
    /// "now" is.
    fn check_time(inner: &Inner, at: LookupTime, evaluated: Stamp) -> Stamp {
        match at {
            LookupTime::At(stamp) => stamp,
            LookupTime::Latest => {
                let newest = inner
                    .newest_stamp_ns
                    .load(std::sync::atomic::Ordering::Relaxed);
                evaluated.max(Stamp::from_nanos(newest))
            }
        }
    }

    /// The writer, unless recording is off or the event comes from the recorder's own
    /// nominal tree (its reference lookups are not the program's).
    fn hears(&self, tree: TreeId) -> Option<&Inner> {
        let inner = self.inner.as_deref()?;
        let own_nominal = inner
            .options
            .nominal
            .as_ref()
            .is_some_and(|nominal| nominal.id() == tree);
        (!own_nominal).then_some(inner)
    }
}

impl Recorder {
    fn record_composition(
        inner: &Inner,
        factors: &[&Transform],
        composed: Result<&Transform, &TransformError>,
    ) {
        let kind = if factors.len() == 2 {
            "compose"
        } else {
            "compose_chain"
        };
        let record = match composed {
            Ok(composed) => {
                let chain: Vec<Transform> = factors.iter().map(|t| (*t).clone()).collect();
                model::chain_record(
                    model::OwnChain {
                        kind,
                        composed,
                        chain: &chain,
                        reference: None,
                        query: None,
                        probe_m: inner.options.probe_m,
                    },
                    Vec::new(),
                    &inner.options.tolerances,
                )
            }
            Err(error) => {
                let (Some(first), Some(last)) = (factors.first(), factors.last()) else {
                    return;
                };
                let stamp = factors.iter().map(|t| t.stamp()).max().unwrap_or_default();
                model::failure_record(
                    kind,
                    first.into_frame(),
                    last.from_frame(),
                    stamp,
                    error.to_string(),
                )
            }
        };
        Recorder::push_chain(inner, record);
    }
}

impl Observer for Recorder {
    fn is_enabled(&self) -> bool {
        Recorder::is_enabled(self)
    }

    fn inserted(&self, insert: &InsertEvent<'_>) {
        if let Some(inner) = self.hears(insert.tree) {
            if insert.outcome.is_ok() && !insert.is_static {
                Recorder::saw_stamp(inner, insert.stamp);
            }
            Recorder::push_insert(inner, model::insert_record(insert));
        }
    }

    fn looked_up(&self, lookup: &LookupEvent<'_>) {
        let Some(inner) = self.hears(lookup.tree) else {
            return;
        };
        // Time travel mixes two times on purpose: its stamps are not checked for age.
        let check_stamps = lookup.form != LookupForm::LookupAtTimes;
        if let LookupTime::At(stamp) = lookup.at {
            Recorder::saw_stamp(inner, stamp);
        }
        let mut record = match lookup.outcome {
            Ok(trace) => model::lookup_record(
                trace,
                lookup.target,
                lookup.source,
                lookup
                    .data_time
                    .unwrap_or_else(|| Recorder::check_time(inner, lookup.at, trace.stamp)),
                &inner.options,
                check_stamps,
            ),
            Err(error) => model::failure_record(
                lookup.form.name(),
                lookup.target,
                lookup.source,
                match (lookup.data_time, lookup.at) {
                    (Some(stamp), _) | (None, LookupTime::At(stamp)) => stamp,
                    (None, LookupTime::Latest) => Stamp::ZERO,
                },
                error.to_string(),
            ),
        };
        record.kind = lookup.form.name();
        record.asked(lookup.at, lookup.time_travel);
        // `can_transform` answering false is control flow, not a problem.
        record.error_is_finding = lookup.form != LookupForm::CanTransform;
        record.waited_ns = lookup
            .waited
            .map(|w| i64::try_from(w.as_nanos()).unwrap_or(i64::MAX));
        Recorder::push_chain(inner, record);
    }

    fn cleared(&self, cleared: &ClearEvent) {
        let Some(inner) = self.hears(cleared.tree) else {
            return;
        };
        let text = format!(
            "clear: dropped {} samples of {} dynamic edges, kept {} static edges",
            cleared.dropped_samples, cleared.dynamic_edges, cleared.static_edges
        );
        Recorder::push_event(inner, rerun::TextLogLevel::INFO, text, None, Some("clear"));
    }

    fn composed(&self, factors: &[&Transform], result: &Result<Transform, TransformError>) {
        if let Some(inner) = &self.inner {
            Recorder::record_composition(inner, factors, result.as_ref());
        }
    }

    fn inverted(&self, transform: &Transform, result: &Result<Transform, TransformError>) {
        let Some(inner) = &self.inner else {
            return;
        };
        let record = match result {
            // The input's checks, recorded under its inverse's frames.
            Ok(inverse) => model::chain_record(
                model::OwnChain {
                    kind: "inverse",
                    composed: inverse,
                    chain: std::slice::from_ref(transform),
                    reference: None,
                    query: None,
                    probe_m: inner.options.probe_m,
                },
                Vec::new(),
                &inner.options.tolerances,
            ),
            Err(error) => model::failure_record(
                "inverse",
                transform.from_frame(),
                transform.into_frame(),
                transform.stamp(),
                error.to_string(),
            ),
        };
        Recorder::push_chain(inner, record);
    }

    fn checked(
        &self,
        check: &'static str,
        subjects: &[Transform],
        findings: Result<&[Finding], &TransformError>,
    ) {
        let Some(inner) = &self.inner else {
            return;
        };
        if let Some(record) =
            model::check_record(check, subjects, findings.map_err(ToString::to_string))
        {
            Recorder::push_chain(inner, record);
        }
    }

    fn program_event(&self, event: &ProgramEvent<'_>) {
        if let Some(inner) = &self.inner {
            Recorder::push_program_event(inner, event);
        }
    }

    fn finish(&self) {
        if let Err(error) = self.close() {
            log::warn!("frame-audit: the recording could not be finished: {error}");
        }
    }
}
