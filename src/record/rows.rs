//! Rows waiting to be sent, grouped by entity as columns, and their conversion into
//! Rerun `send_columns` calls. Frame names are `&'static str` (interned), so buffering a
//! row allocates only for the few strings that are built per row.

use std::collections::HashMap;
use std::sync::Arc;

use rerun::components::{Scalar, Text};
use rerun::external::arrow::array::Int64Array;
use rerun::{AsComponents as _, EntityPath, RecordingStream, TimeColumn};

use super::layout::{self, TIMELINE_LOOKUP, TIMELINE_STAMP, TIMELINE_STEP, colours};
use crate::frame::FrameId;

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

    fn is_empty(&self) -> bool {
        self.step.is_empty()
    }

    fn columns(&self, kind: StampKind) -> [TimeColumn; 3] {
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

/// An edge's `Transform3D` rows (from inserts and from lookup hops), and the metadata rows
/// of its inserts (a hop's metadata is in the hop table already).
#[derive(Default)]
pub(crate) struct EdgeRows {
    pub(crate) times: Times,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) translation: Vec<[f32; 3]>,
    pub(crate) columns_major: Vec<[f32; 9]>,
    pub(crate) inserts: Times,
    pub(crate) insert_parent: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) authority: Vec<String>,
    pub(crate) kind: Vec<&'static str>,
    pub(crate) edge_stamp_ns: Vec<i64>,
}

#[derive(Default)]
pub(crate) struct PointRows {
    pub(crate) times: Times,
    pub(crate) frame: Vec<&'static str>,
    pub(crate) position: Vec<[f32; 3]>,
    /// Where each label hangs from: a second, small point of the row.
    pub(crate) label_at: Vec<[f32; 3]>,
    pub(crate) label: Vec<String>,
    pub(crate) color: Vec<[u8; 3]>,
}

/// Line strips in a named frame, a few per row, with a colour and an optional label each.
#[derive(Default)]
pub(crate) struct LineRows {
    pub(crate) times: Times,
    pub(crate) frame: Vec<&'static str>,
    pub(crate) strips: Vec<Vec<[[f32; 3]; 2]>>,
    pub(crate) colors: Vec<Vec<[u8; 3]>>,
    pub(crate) labels: Vec<Vec<String>>,
    /// On-screen radius in UI points.
    pub(crate) radius_ui: f32,
}

/// Markdown documents, one per row.
#[derive(Default)]
pub(crate) struct DocumentRows {
    pub(crate) times: Times,
    pub(crate) text: Vec<String>,
}

/// Scalars, a few per row (one per series); `counts` says how many.
#[derive(Default)]
pub(crate) struct ScalarRows {
    pub(crate) times: Times,
    pub(crate) counts: Vec<usize>,
    pub(crate) values: Vec<f64>,
}

/// The probe at a chain's end, the reference's, and the miss line between them.
#[derive(Default)]
pub(crate) struct ProbeRows {
    pub(crate) times: Times,
    pub(crate) frame: Vec<&'static str>,
    pub(crate) probe: Vec<[f32; 3]>,
    pub(crate) reference: Vec<[f32; 3]>,
    /// The miss line's label.
    pub(crate) label: Vec<String>,
    pub(crate) probe_label: Vec<&'static str>,
    pub(crate) reference_label: Vec<&'static str>,
}

#[derive(Default)]
pub(crate) struct HopTable {
    pub(crate) times: Times,
    pub(crate) lookup: Vec<i64>,
    pub(crate) hop: Vec<i64>,
    pub(crate) order: Vec<String>,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) direction: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) authority: Vec<String>,
    pub(crate) kind: Vec<&'static str>,
    pub(crate) edge_stamp_ns: Vec<i64>,
    pub(crate) factor: Vec<f64>,
    pub(crate) residual_m: Vec<f64>,
    pub(crate) determinant: Vec<f64>,
    pub(crate) orthonormality: Vec<f64>,
    pub(crate) translation_m: Vec<f64>,
    pub(crate) age_s: Vec<f64>,
}

#[derive(Default)]
pub(crate) struct FindingRows {
    pub(crate) times: Times,
    pub(crate) text: Vec<String>,
    pub(crate) check: Vec<&'static str>,
    pub(crate) severity: Vec<&'static str>,
    pub(crate) order: Vec<String>,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) stamp_ns: Vec<i64>,
    pub(crate) hop: Vec<i64>,
    pub(crate) measured: Vec<f64>,
    pub(crate) threshold: Vec<f64>,
}

/// One finding row: the text line and the columns that go with it.
pub(crate) struct FindingRow {
    pub(crate) text: String,
    pub(crate) severity: crate::check::Severity,
    pub(crate) check: &'static str,
    pub(crate) order: String,
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) unit: &'static str,
    pub(crate) stamp_ns: i64,
    pub(crate) hop: Option<usize>,
    pub(crate) measured: f64,
    pub(crate) threshold: f64,
}

fn severity_name(severity: crate::check::Severity) -> &'static str {
    match severity {
        crate::check::Severity::Info => "info",
        crate::check::Severity::Warn => "warn",
        crate::check::Severity::Error => "error",
    }
}

pub(crate) fn level(severity: crate::check::Severity) -> &'static str {
    match severity {
        crate::check::Severity::Info => rerun::TextLogLevel::INFO,
        crate::check::Severity::Warn => rerun::TextLogLevel::WARN,
        crate::check::Severity::Error => rerun::TextLogLevel::ERROR,
    }
}

impl FindingRows {
    pub(crate) fn push(&mut self, time: TimePoint, row: FindingRow) {
        self.times.push(time);
        self.text.push(row.text);
        self.check.push(row.check);
        self.severity.push(severity_name(row.severity));
        self.order.push(row.order);
        self.parent.push(row.parent.as_str());
        self.child.push(row.child.as_str());
        self.unit.push(row.unit);
        self.stamp_ns.push(row.stamp_ns);
        self.hop.push(row.hop.map_or(-1, |h| h as i64));
        self.measured.push(row.measured);
        self.threshold.push(row.threshold);
    }
}

/// The worst severity's name, or "none".
pub(crate) fn worst_name(worst: Option<crate::check::Severity>) -> &'static str {
    worst.map_or("none", severity_name)
}

#[derive(Default)]
pub(crate) struct LookupRows {
    pub(crate) times: Times,
    pub(crate) kind: Vec<&'static str>,
    pub(crate) target: Vec<&'static str>,
    pub(crate) source: Vec<&'static str>,
    pub(crate) hops: Vec<i64>,
    pub(crate) final_residual_m: Vec<f64>,
    pub(crate) findings: Vec<i64>,
    pub(crate) worst: Vec<&'static str>,
    pub(crate) error: Vec<String>,
    /// The first hop (application order, from 1) whose residual leaves the tolerance or
    /// whose edge a finding names; 0 when none.
    pub(crate) faulty_hop: Vec<i64>,
    /// That hop's `parent_from_child` name, or empty.
    pub(crate) faulty_edge: Vec<String>,
}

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

/// Text lines of the program's own.
#[derive(Default)]
pub(crate) struct EventRows {
    pub(crate) times: Times,
    pub(crate) text: Vec<String>,
    pub(crate) level: Vec<&'static str>,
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
        send_findings(rec, kind, self.findings)?;
        send_text_log(rec, kind, layout::FINDINGS, self.finding_lines)?;
        send_summary(rec, kind, self.summary)?;
        send_text_log(rec, kind, layout::PROGRAM_EVENTS, self.events)?;
        send_calls(rec, kind, self.calls)?;
        send_lookups(rec, kind, self.lookups)
    }
}

fn send_edge(
    rec: &RecordingStream,
    kind: StampKind,
    child: FrameId,
    rows: EdgeRows,
) -> Result<(), String> {
    let entity = layout::tree_entity(child);
    if !rows.inserts.is_empty() {
        let n = rows.inserts.len();
        let metadata = rerun::AnyValues::default()
            .with_component::<Text>("parent", rows.insert_parent)
            .with_component::<Text>("child", std::iter::repeat_n(child.as_str(), n))
            .with_component::<Text>("unit", rows.unit)
            .with_component::<Text>("authority", rows.authority)
            .with_component::<Text>("kind", rows.kind)
            .with_component_from_data("edge_stamp_ns", i64s(rows.edge_stamp_ns));
        send_any(rec, entity.clone(), rows.inserts.columns(kind), &metadata)?;
    }
    let transforms = rerun::Transform3D::update_fields()
        .with_many_translation(rows.translation)
        .with_many_mat3x3(rows.columns_major.into_iter().map(rerun::datatypes::Mat3x3))
        .with_many_parent_frame(rows.parent)
        .with_many_child_frame(rows.child)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, rows.times.columns(kind), transforms)
        .map_err(failed)
}

fn send_points(
    rec: &RecordingStream,
    kind: StampKind,
    entity: EntityPath,
    rows: PointRows,
) -> Result<(), String> {
    if rows.times.is_empty() {
        return Ok(());
    }
    let n = rows.times.len();
    // Each row: the point, unlabelled, then the small anchor its label hangs from.
    let points = rerun::Points3D::new(
        rows.position
            .iter()
            .zip(&rows.label_at)
            .flat_map(|(p, a)| [*p, *a]),
    )
    .with_labels(rows.label.into_iter().flat_map(|l| [String::new(), l]))
    .with_colors(rows.color.iter().flat_map(|c| [*c, *c]))
    // Sized on screen, so the point stays visible however far a mistake throws it.
    .with_radii((0..n).flat_map(|_| {
        [
            rerun::components::Radius::new_ui_points(6.0),
            // Drawn only for its label.
            rerun::components::Radius::new_ui_points(0.0),
        ]
    }))
    .columns(std::iter::repeat_n(2, n))
    .map_err(failed)?;
    let frames = rerun::CoordinateFrame::update_fields()
        .with_many_frame(rows.frame)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, rows.times.columns(kind), points.chain(frames))
        .map_err(failed)
}

fn send_lines(
    rec: &RecordingStream,
    kind: StampKind,
    entity: EntityPath,
    rows: LineRows,
) -> Result<(), String> {
    if rows.times.is_empty() {
        return Ok(());
    }
    let lengths: Vec<usize> = rows.strips.iter().map(Vec::len).collect();
    // A row's first strip is the line itself; any further one (a label's leader) is thin.
    let radius = rerun::components::Radius::new_ui_points(rows.radius_ui);
    let thin = rerun::components::Radius::new_ui_points(1.0);
    let lines = rerun::LineStrips3D::new(rows.strips.into_iter().flatten())
        .with_colors(rows.colors.into_iter().flatten())
        .with_labels(rows.labels.into_iter().flatten())
        .with_radii(lengths.iter().flat_map(|n| {
            std::iter::once(radius).chain(std::iter::repeat_n(thin, n.saturating_sub(1)))
        }))
        .columns(lengths)
        .map_err(failed)?;
    let frames = rerun::CoordinateFrame::update_fields()
        .with_many_frame(rows.frame)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, rows.times.columns(kind), lines.chain(frames))
        .map_err(failed)
}

fn send_probe(
    rec: &RecordingStream,
    kind: StampKind,
    entity: EntityPath,
    rows: ProbeRows,
) -> Result<(), String> {
    if rows.times.is_empty() {
        return Ok(());
    }
    let n = rows.times.len();
    let points = rerun::Points3D::new(
        rows.probe
            .iter()
            .zip(&rows.reference)
            .flat_map(|(p, r)| [*p, *r]),
    )
    .with_colors((0..n).flat_map(|_| [colours::PROBE, colours::REFERENCE_PROBE]))
    .with_labels(
        rows.probe_label
            .into_iter()
            .zip(rows.reference_label)
            .flat_map(|(p, r)| [p, r]),
    )
    .with_radii(std::iter::repeat_n(
        rerun::components::Radius::new_ui_points(6.0),
        2 * n,
    ))
    .columns(std::iter::repeat_n(2, n))
    .map_err(failed)?;
    let lines = rerun::LineStrips3D::update_fields()
        .with_strips(
            rows.reference
                .iter()
                .zip(&rows.probe)
                .map(|(r, p)| [*r, *p]),
        )
        .with_colors(std::iter::repeat_n(colours::MISS, n))
        .with_radii(std::iter::repeat_n(
            rerun::components::Radius::new_ui_points(1.5),
            n,
        ))
        .with_labels(rows.label)
        .columns_of_unit_batches()
        .map_err(failed)?;
    let frames = rerun::CoordinateFrame::update_fields()
        .with_many_frame(rows.frame)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(
        entity,
        rows.times.columns(kind),
        points.chain(lines).chain(frames),
    )
    .map_err(failed)
}

fn send_summary(rec: &RecordingStream, kind: StampKind, d: DocumentRows) -> Result<(), String> {
    if d.times.is_empty() {
        return Ok(());
    }
    let n = d.text.len();
    let documents = rerun::TextDocument::update_fields()
        .with_many_text(d.text)
        .with_many_media_type(std::iter::repeat_n(rerun::MediaType::markdown(), n))
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(layout::SUMMARY, d.times.columns(kind), documents)
        .map_err(failed)
}

fn send_hops(rec: &RecordingStream, kind: StampKind, h: HopTable) -> Result<(), String> {
    if h.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component_from_data("lookup", i64s(h.lookup))
        .with_component_from_data("hop", i64s(h.hop))
        .with_component::<Text>("order", h.order)
        .with_component::<Text>("parent", h.parent)
        .with_component::<Text>("child", h.child)
        .with_component::<Text>("direction", h.direction)
        .with_component::<Text>("unit", h.unit)
        .with_component::<Text>("authority", h.authority)
        .with_component::<Text>("kind", h.kind)
        .with_component_from_data("edge_stamp_ns", i64s(h.edge_stamp_ns))
        .with_component::<Scalar>("factor", h.factor)
        .with_component::<Scalar>("residual_m", h.residual_m)
        .with_component::<Scalar>("determinant", h.determinant)
        .with_component::<Scalar>("orthonormality", h.orthonormality)
        .with_component::<Scalar>("translation_m", h.translation_m)
        .with_component::<Scalar>("age_s", h.age_s);
    send_any(rec, layout::HOPS, h.times.columns(kind), &values)
}

fn send_findings(rec: &RecordingStream, kind: StampKind, f: FindingRows) -> Result<(), String> {
    if f.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component::<Text>("check", f.check)
        .with_component::<Text>("severity", f.severity)
        .with_component::<Text>("order", f.order)
        .with_component::<Text>("parent", f.parent)
        .with_component::<Text>("child", f.child)
        .with_component::<Text>("unit", f.unit)
        .with_component_from_data("stamp_ns", i64s(f.stamp_ns))
        .with_component_from_data("hop", i64s(f.hop))
        .with_component::<Scalar>("measured", f.measured)
        .with_component::<Scalar>("threshold", f.threshold)
        .with_component::<Text>("message", f.text);
    send_any(rec, layout::FINDING_TABLE, f.times.columns(kind), &values)
}

fn send_lookups(rec: &RecordingStream, kind: StampKind, l: LookupRows) -> Result<(), String> {
    if l.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component::<Text>("kind", l.kind)
        .with_component::<Text>("target", l.target)
        .with_component::<Text>("source", l.source)
        .with_component_from_data("hops", i64s(l.hops))
        .with_component::<Scalar>("final_residual_m", l.final_residual_m)
        .with_component_from_data("findings", i64s(l.findings))
        .with_component::<Text>("worst", l.worst)
        .with_component::<Text>("error", l.error)
        .with_component_from_data("faulty_hop", i64s(l.faulty_hop))
        .with_component::<Text>("faulty_edge", l.faulty_edge);
    send_any(rec, layout::LOOKUPS, l.times.columns(kind), &values)
}

fn send_text_log(
    rec: &RecordingStream,
    kind: StampKind,
    entity: &str,
    e: EventRows,
) -> Result<(), String> {
    if e.times.is_empty() {
        return Ok(());
    }
    let logs = rerun::TextLog::update_fields()
        .with_many_text(e.text)
        .with_many_level(e.level)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, e.times.columns(kind), logs)
        .map_err(failed)
}

fn send_calls(rec: &RecordingStream, kind: StampKind, c: CallRows) -> Result<(), String> {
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
