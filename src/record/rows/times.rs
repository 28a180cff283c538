//! A row's place on the three timelines (stamp, lookup, step), and the stamp timeline's
//! kind: wall-clock time or time elapsed.

use rerun::TimeColumn;

use super::super::layout::{TIMELINE_LOOKUP, TIMELINE_STAMP, TIMELINE_STEP};

/// Stamps are timestamps when they look like wall-clock time, durations otherwise
/// (simulation time counts from zero).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StampKind {
    WallClock,
    Elapsed,
}

impl StampKind {
    pub(crate) fn of(stamp_ns: i64) -> StampKind {
        // 1e17 ns is early 1973: later stamps are wall-clock time.
        if stamp_ns >= 100_000_000_000_000_000 {
            StampKind::WallClock
        } else {
            StampKind::Elapsed
        }
    }
}

/// A row's place on the three timelines: (stamp ns, lookup, step).
pub(crate) type TimePoint = (i64, i64, i64);

#[derive(Default)]
pub(crate) struct Times {
    stamp: Vec<i64>,
    lookup: Vec<i64>,
    step: Vec<i64>,
}

impl Times {
    pub(crate) fn push(&mut self, (stamp, lookup, step): TimePoint) {
        self.stamp.push(stamp);
        self.lookup.push(lookup);
        self.step.push(step);
    }

    pub(crate) fn len(&self) -> usize {
        self.step.len()
    }

    pub(super) fn is_empty(&self) -> bool {
        self.step.is_empty()
    }

    pub(super) fn columns(&self, kind: StampKind) -> [TimeColumn; 3] {
        let stamp = match kind {
            StampKind::WallClock => {
                TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE_STAMP, self.stamp.clone())
            }
            StampKind::Elapsed => {
                TimeColumn::new_duration_nanos(TIMELINE_STAMP, self.stamp.clone())
            }
        };
        [
            stamp,
            TimeColumn::new_sequence(TIMELINE_LOOKUP, self.lookup.clone()),
            TimeColumn::new_sequence(TIMELINE_STEP, self.step.clone()),
        ]
    }
}
