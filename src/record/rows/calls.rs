//! The call table: a row per observed call, its frames and how it ended.

use rerun::RecordingStream;
use rerun::components::Text;

use super::super::layout;
use super::times::{StampKind, TimePoint, Times};
use super::{i64s, send_any};

/// One row per observed call (tree call, composition, check): what was called, on which
/// frames, and how it ended.
#[derive(Default)]
pub(crate) struct CallRows {
    pub(crate) times: Times,
    pub(crate) seq: Vec<i64>,
    pub(crate) call: Vec<&'static str>,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) outcome: Vec<String>,
    pub(crate) waited_ns: Vec<i64>,
}

/// One call row.
pub(crate) struct CallRow {
    /// The call's place among all recorded calls, from 1.
    pub(crate) seq: i64,
    pub(crate) call: &'static str,
    /// Frame names (interned), empty for a call on the whole tree.
    pub(crate) parent: &'static str,
    pub(crate) child: &'static str,
    pub(crate) unit: &'static str,
    /// `"ok"`, or the error.
    pub(crate) outcome: String,
    /// -1 when the call does not wait.
    pub(crate) waited_ns: i64,
}

impl CallRows {
    pub(crate) fn push(&mut self, time: TimePoint, row: CallRow) {
        self.times.push(time);
        self.seq.push(row.seq);
        self.call.push(row.call);
        self.parent.push(row.parent);
        self.child.push(row.child);
        self.unit.push(row.unit);
        self.outcome.push(row.outcome);
        self.waited_ns.push(row.waited_ns);
    }
}

pub(super) fn send_calls(
    rec: &RecordingStream,
    kind: StampKind,
    c: CallRows,
) -> Result<(), String> {
    if c.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component_from_data("seq", i64s(c.seq))
        .with_component::<Text>("call", c.call)
        .with_component::<Text>("parent", c.parent)
        .with_component::<Text>("child", c.child)
        .with_component::<Text>("unit", c.unit)
        .with_component::<Text>("outcome", c.outcome)
        .with_component_from_data("waited_ns", i64s(c.waited_ns));
    send_any(rec, layout::CALLS, c.times.columns(kind), &values)
}
