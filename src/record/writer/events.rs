//! Text lines of the program's own, and the recorder's notes (a clear, with its call row).

use super::super::model::EventRecord;
use super::super::rows::CallRow;
use super::Writer;

impl Writer {
    pub(super) fn add_event(&mut self, event: EventRecord) {
        let stamp_ns = event.stamp.nanos();
        self.note_stamp(stamp_ns);
        let time = (stamp_ns, event.lookup_seq, event.step);
        self.last_time = time;
        if let Some(call) = event.call {
            self.batch.calls.push(
                time,
                CallRow {
                    seq: event.call_seq,
                    call,
                    parent: "",
                    child: "",
                    unit: "",
                    outcome: event.text.clone(),
                    waited_ns: -1,
                },
            );
            self.batch.rows += 1;
        }
        self.problem_events |=
            event.level == rerun::TextLogLevel::WARN || event.level == rerun::TextLogLevel::ERROR;
        self.batch.events.times.push(time);
        self.batch.events.text.push(event.text);
        self.batch.events.level.push(event.level);
        self.batch.rows += 1;
    }
}
