//! Writing only around problems: the records kept from before one, and those written
//! after it.

use super::super::model::Record;
use super::Writer;

/// Keep the last `before` records in memory and write them, with the next `after`, when
/// one at warning level or above arrives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Trigger {
    /// Records kept from before the problem.
    pub before: usize,
    /// Records written after it (each new problem extends the window).
    pub after: usize,
}

impl Writer {
    pub(super) fn accept(&mut self, record: Record) {
        if self.capped || self.shared.failure().is_some() {
            self.shared.drop_record(record.row_count());
            return;
        }
        let Some(trigger) = self.options.trigger else {
            self.add(record);
            return;
        };
        if self.after_left > 0 {
            self.after_left = if record.is_problem() {
                trigger.after
            } else {
                self.after_left - 1
            };
            self.add(record);
        } else if record.is_problem() {
            while let Some(earlier) = self.ring.pop_front() {
                self.add(earlier);
            }
            self.add(record);
            self.after_left = trigger.after;
        } else if trigger.before > 0 {
            if self.ring.len() == trigger.before {
                self.ring.pop_front();
            }
            self.ring.push_back(record);
        }
    }
}
