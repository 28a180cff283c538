//! Rows waiting to be sent, grouped by entity as columns, and their conversion into
//! Rerun `send_columns` calls. Frame names are `&'static str` (interned), so buffering a
//! row allocates only for the few strings that are built per row.
//!
//! One file per kind of row, with the call that sends it; this file holds the batch that
//! gathers them all, and the plots' scalars, which the batch sends itself.

mod calls;
mod edges;
mod findings;
mod hop_table;
mod lines;
mod lookups;
mod points;
mod probes;
mod summary;
mod text_log;
mod times;

use std::collections::HashMap;
use std::sync::Arc;

use rerun::external::arrow::array::Int64Array;
use rerun::{AsComponents as _, EntityPath, RecordingStream, TimeColumn};

use super::layout;
use crate::frame::FrameId;

pub(crate) use calls::CallRow;
use calls::{CallRows, send_calls};
use edges::{EdgeRows, send_edge};
pub(crate) use findings::{FindingRow, level, worst_name};
use findings::{FindingRows, send_findings};
use hop_table::{HopTable, send_hops};
pub(crate) use lines::LineRows;
use lines::send_lines;
use lookups::{LookupRows, send_lookups};
pub(crate) use points::PointRows;
use points::send_points;
use probes::{ProbeRows, send_probe};
use summary::{DocumentRows, send_summary};
use text_log::{EventRows, send_text_log};
use times::Times;
pub(crate) use times::{StampKind, TimePoint};

/// Scalars, a few per row (one per series); `counts` says how many.
#[derive(Default)]
pub(crate) struct ScalarRows {
    pub(crate) times: Times,
    pub(crate) counts: Vec<usize>,
    pub(crate) values: Vec<f64>,
}

/// Rows waiting to be sent, grouped by entity.
#[derive(Default)]
pub(crate) struct Batch {
    pub(crate) edges: HashMap<FrameId, EdgeRows>,
    /// Point entities: the program's target and observed points, each chain's probe.
    pub(crate) points: HashMap<EntityPath, PointRows>,
    /// Line entities: each hop's segment, each chain's miss line, the program's miss.
    pub(crate) lines: HashMap<EntityPath, LineRows>,
    /// Plots: a few series per entity.
    pub(crate) scalars: HashMap<EntityPath, ScalarRows>,
    /// Each chain's probe.
    pub(crate) probes: HashMap<EntityPath, ProbeRows>,
    pub(crate) hops: HopTable,
    pub(crate) findings: FindingRows,
    /// The grouped finding lines of the text log.
    pub(crate) finding_lines: EventRows,
    pub(crate) summary: DocumentRows,
    pub(crate) lookups: LookupRows,
    pub(crate) dropped: ScalarRows,
    pub(crate) calls: CallRows,
    pub(crate) events: EventRows,
    /// Rows buffered, for deciding when to send.
    pub(crate) rows: usize,
}

fn failed(error: impl std::fmt::Display) -> String {
    error.to_string()
}

fn i64s(values: Vec<i64>) -> Arc<Int64Array> {
    Arc::new(Int64Array::from(values))
}

fn send_any(
    rec: &RecordingStream,
    entity: impl Into<rerun::EntityPath>,
    times: [TimeColumn; 3],
    values: &rerun::AnyValues,
) -> Result<(), String> {
    let columns = values
        .as_serialized_batches()
        .into_iter()
        .map(|batch| batch.column_of_unit_batches())
        .collect::<Result<Vec<_>, _>>()
        .map_err(failed)?;
    rec.send_columns(entity, times, columns).map_err(failed)
}

impl Batch {
    /// Sends every buffered row as columns: a few `send_columns` calls per entity, however
    /// many rows there are.
    pub(crate) fn send(self, rec: &RecordingStream, kind: StampKind) -> Result<(), String> {
        // The text first: a viewer shows a file's chunks as it reads them, and a large
        // recording's findings and hop summary, sent last, stayed blank for seconds while
        // thousands of edge and line rows loaded ahead of them.
        send_findings(rec, kind, self.findings)?;
        send_text_log(rec, kind, layout::FINDINGS, self.finding_lines)?;
        send_summary(rec, kind, self.summary)?;
        send_text_log(rec, kind, layout::PROGRAM_EVENTS, self.events)?;
        // Then the tree, before what is drawn in its frames: a chain segment whose frame
        // the viewer has not placed yet shows as an error on the 3D view while it loads.
        for (child, rows) in self.edges {
            send_edge(rec, kind, child, rows)?;
        }
        for (entity, rows) in self.points {
            send_points(rec, kind, entity, rows)?;
        }
        for (entity, rows) in self.lines {
            send_lines(rec, kind, entity, rows)?;
        }
        for (entity, rows) in self.probes {
            send_probe(rec, kind, entity, rows)?;
        }
        let scalars = self
            .scalars
            .into_iter()
            .chain(std::iter::once((layout::RECORDER.into(), self.dropped)));
        for (entity, rows) in scalars {
            if rows.times.is_empty() {
                continue;
            }
            let counts = if rows.counts.is_empty() {
                vec![1; rows.values.len()]
            } else {
                rows.counts
            };
            let scalars = rerun::Scalars::new(rows.values)
                .columns(counts)
                .map_err(failed)?;
            rec.send_columns(entity, rows.times.columns(kind), scalars)
                .map_err(failed)?;
        }
        send_hops(rec, kind, self.hops)?;
        send_calls(rec, kind, self.calls)?;
        send_lookups(rec, kind, self.lookups)
    }
}
