//! The writer thread: receives records from a bounded queue, buffers them as columns, and
//! hands them to Rerun with `send_columns` at least every flush interval. Only this
//! thread ever waits on Rerun, so a slow or failed sink never stalls the instrumented code.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rerun::components::{Scalar, Text};
use rerun::external::arrow::array::Int64Array;
use rerun::{AsComponents as _, RecordingStream, TimeColumn};

use super::layout::{self, TIMELINE_LOOKUP, TIMELINE_STAMP, TIMELINE_STEP};
use super::model::{ChainRecord, InsertRecord, Record};
use crate::check::Severity;
use crate::frame::FrameId;
use crate::tree::HopDirection;

/// Buffered rows are sent when this many accumulate, even before the flush interval.
const MAX_BUFFERED_ROWS: usize = 8192;

/// Counters the callers read while the writer runs.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    pub(crate) written_records: AtomicU64,
    pub(crate) dropped_records: AtomicU64,
    pub(crate) dropped_rows: AtomicU64,
    pub(crate) sink_error: Mutex<Option<String>>,
}

impl Shared {
    pub(crate) fn drop_record(&self, rows: u64) {
        self.dropped_records.fetch_add(1, Ordering::Relaxed);
        self.dropped_rows.fetch_add(rows, Ordering::Relaxed);
    }

    /// Records the first failure and says so once on stderr; later failures are silent.
    pub(crate) fn report_failure(&self, message: String) {
        let mut error = self.sink_error.lock().unwrap_or_else(|e| e.into_inner());
        if error.is_none() {
            eprintln!(
                "frame-audit: the recording sink failed ({message}); recording stops, the \
                 program goes on"
            );
            *error = Some(message);
        }
    }

    pub(crate) fn has_failed(&self) -> bool {
        self.sink_error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .is_some()
    }
}

/// What the callers send.
pub(crate) enum Message {
    Record(Record),
    /// Send everything buffered, flush Rerun, and answer.
    Flush(SyncSender<Result<(), String>>),
}

/// Keep the last `before` records in memory and write them, with the next `after`, when
/// one at warning level or above arrives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Trigger {
    /// Records kept from before the problem.
    pub before: usize,
    /// Records written after it (each new problem extends the window).
    pub after: usize,
}

pub(crate) struct WriterOptions {
    pub(crate) flush_interval: Duration,
    pub(crate) health_interval: Duration,
    pub(crate) trigger: Option<Trigger>,
    pub(crate) max_file_bytes: Option<u64>,
    pub(crate) file_path: Option<PathBuf>,
    pub(crate) world_frame: Option<FrameId>,
    pub(crate) application_id: String,
    pub(crate) view_eye: Option<layout::ViewEye>,
}

/// Stamps are timestamps when they look like wall-clock time, durations otherwise
/// (simulation time counts from zero).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum StampKind {
    WallClock,
    Elapsed,
}

#[derive(Default)]
struct Times {
    stamp: Vec<i64>,
    lookup: Vec<i64>,
    step: Vec<i64>,
}

impl Times {
    fn push(&mut self, (stamp, lookup, step): (i64, i64, i64)) {
        self.stamp.push(stamp);
        self.lookup.push(lookup);
        self.step.push(step);
    }

    fn len(&self) -> usize {
        self.step.len()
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

#[derive(Default)]
struct EdgeRows {
    times: Times,
    parent: Vec<String>,
    child: Vec<String>,
    translation: Vec<[f32; 3]>,
    columns_major: Vec<[f32; 9]>,
    unit: Vec<&'static str>,
    authority: Vec<String>,
    kind: Vec<&'static str>,
    edge_stamp_ns: Vec<i64>,
}

/// The metadata that goes with an edge row.
struct EdgeMeta<'a> {
    parent: FrameId,
    child: FrameId,
    unit: crate::frame::LengthUnit,
    authority: Option<&'a str>,
    is_static: bool,
    stamp_ns: i64,
}

#[derive(Default)]
struct PointRows {
    times: Times,
    frame: Vec<String>,
    position: Vec<[f32; 3]>,
    label: Vec<String>,
    color: Vec<[u8; 3]>,
}

#[derive(Default)]
struct ArrowRows {
    times: Times,
    frame: Vec<String>,
    origins: Vec<[f32; 3]>,
    vectors: Vec<[f32; 3]>,
}

#[derive(Default)]
struct ScalarRows {
    times: Times,
    values: Vec<f64>,
}

#[derive(Default)]
struct BarRows {
    times: Times,
    values: Vec<Vec<f64>>,
}

#[derive(Default)]
struct HopTable {
    times: Times,
    lookup: Vec<i64>,
    hop: Vec<i64>,
    order: Vec<String>,
    parent: Vec<String>,
    child: Vec<String>,
    direction: Vec<&'static str>,
    unit: Vec<&'static str>,
    authority: Vec<String>,
    kind: Vec<&'static str>,
    edge_stamp_ns: Vec<i64>,
    factor: Vec<f64>,
    residual_m: Vec<f64>,
    determinant: Vec<f64>,
    orthonormality: Vec<f64>,
    translation_m: Vec<f64>,
    age_s: Vec<f64>,
}

#[derive(Default)]
struct FindingRows {
    times: Times,
    text: Vec<String>,
    level: Vec<&'static str>,
    check: Vec<&'static str>,
    severity: Vec<&'static str>,
    order: Vec<String>,
    parent: Vec<String>,
    child: Vec<String>,
    unit: Vec<&'static str>,
    stamp_ns: Vec<i64>,
    hop: Vec<i64>,
    measured: Vec<f64>,
    threshold: Vec<f64>,
}

#[derive(Default)]
struct LookupRows {
    times: Times,
    kind: Vec<&'static str>,
    target: Vec<String>,
    source: Vec<String>,
    query_ns: Vec<i64>,
    hops: Vec<i64>,
    final_residual_m: Vec<f64>,
    findings: Vec<i64>,
    worst: Vec<&'static str>,
    error: Vec<String>,
}

/// Rows waiting to be sent, grouped by entity.
#[derive(Default)]
struct Batch {
    edges: HashMap<FrameId, EdgeRows>,
    probe: PointRows,
    reference_probe: PointRows,
    partial: ArrowRows,
    hops: HopTable,
    residual: ScalarRows,
    determinant: ScalarRows,
    orthonormality: ScalarRows,
    translation: ScalarRows,
    age: ScalarRows,
    bars: BarRows,
    findings: FindingRows,
    lookups: LookupRows,
    dropped: ScalarRows,
    rows: usize,
}

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// Column-major f32, as Rerun's `Mat3x3` stores it.
fn column_major(rows: &[[f64; 3]; 3]) -> [f32; 9] {
    std::array::from_fn(|i| rows[i % 3][i / 3] as f32)
}

/// `ideal` when `value` is within float noise of it (1e-12).
fn snap(value: f64, ideal: f64) -> f64 {
    if (value - ideal).abs() < 1e-12 {
        ideal
    } else {
        value
    }
}

fn severity_name(severity: Severity) -> &'static str {
    match severity {
        Severity::Info => "info",
        Severity::Warn => "warn",
        Severity::Error => "error",
    }
}

fn level(severity: Severity) -> &'static str {
    match severity {
        Severity::Info => rerun::TextLogLevel::INFO,
        Severity::Warn => rerun::TextLogLevel::WARN,
        Severity::Error => rerun::TextLogLevel::ERROR,
    }
}

const PROBE_COLOR: [u8; 3] = [255, 200, 40];
const REFERENCE_COLOR: [u8; 3] = [80, 200, 255];

pub(crate) struct Writer {
    rec: RecordingStream,
    shared: Arc<Shared>,
    options: WriterOptions,
    batch: Batch,
    stamp_kind: Option<StampKind>,
    known_frames: HashSet<FrameId>,
    world_sent: bool,
    ring: VecDeque<Record>,
    after_left: usize,
    capped: bool,
    dropped_rows_sent: u64,
    last_time: (i64, i64, i64),
}

impl Writer {
    pub(crate) fn new(rec: RecordingStream, shared: Arc<Shared>, options: WriterOptions) -> Writer {
        Writer {
            rec,
            shared,
            options,
            batch: Batch::default(),
            stamp_kind: None,
            known_frames: HashSet::new(),
            world_sent: false,
            ring: VecDeque::new(),
            after_left: 0,
            capped: false,
            dropped_rows_sent: 0,
            last_time: (0, 0, 0),
        }
    }

    /// Runs until every sender is gone, then sends what is left and flushes.
    pub(crate) fn run(mut self, messages: Receiver<Message>) {
        // Sent from here, not by the caller: a sink that stalls must not stall the
        // code that opened the recorder either.
        if let Err(reason) = layout::send_blueprint(
            &self.rec,
            &self.options.application_id,
            self.options.view_eye,
        ) {
            eprintln!("frame-audit: the recording has no layout ({reason}); the data is complete");
        }
        let mut next_send = Instant::now() + self.options.flush_interval;
        let mut next_health = Instant::now() + self.options.health_interval;
        loop {
            let wait = next_send.saturating_duration_since(Instant::now());
            match messages.recv_timeout(wait) {
                Ok(Message::Record(record)) => self.accept(record),
                Ok(Message::Flush(reply)) => {
                    self.send_batch();
                    let result = self.flush_rerun(Duration::from_secs(30));
                    let _ = reply.send(result);
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => break,
            }
            let now = Instant::now();
            if now >= next_send || self.batch.rows >= MAX_BUFFERED_ROWS {
                self.send_batch();
                next_send = now + self.options.flush_interval;
            }
            if now >= next_health {
                // The only way to learn that a file writer or a connection died.
                let _ = self.flush_rerun(Duration::from_secs(10));
                next_health = Instant::now() + self.options.health_interval;
            }
        }
        self.send_batch();
        let _ = self.flush_rerun(Duration::from_secs(30));
    }

    fn flush_rerun(&self, timeout: Duration) -> Result<(), String> {
        if self.shared.has_failed() {
            return Err(self
                .shared
                .sink_error
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .clone()
                .unwrap_or_default());
        }
        match self.rec.flush_with_timeout(timeout) {
            Ok(()) => Ok(()),
            // A slow sink is not a failed one; rows queue up and, past the queue, drop.
            Err(rerun::sink::SinkFlushError::Timeout) => Ok(()),
            Err(error) => {
                let message = error.to_string();
                self.shared.report_failure(message.clone());
                Err(message)
            }
        }
    }

    fn check_size_cap(&mut self) {
        let (Some(cap), Some(path)) = (self.options.max_file_bytes, &self.options.file_path) else {
            return;
        };
        if self.capped {
            return;
        }
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        if size >= cap {
            self.capped = true;
            let _ = self.rec.log(
                layout::FINDINGS,
                &rerun::TextLog::new(format!(
                    "frame-audit: the recording reached its size cap ({size} of {cap} bytes); \
                     later rows are dropped and counted"
                ))
                .with_level(rerun::TextLogLevel::WARN),
            );
        }
    }

    fn accept(&mut self, record: Record) {
        if self.capped || self.shared.has_failed() {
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
        } else {
            if trigger.before == 0 {
                return;
            }
            if self.ring.len() == trigger.before {
                self.ring.pop_front();
            }
            self.ring.push_back(record);
        }
    }

    fn stamp_kind(&mut self, stamp_ns: i64) -> StampKind {
        // 1e17 ns is early 1973: later stamps are wall-clock time.
        *self
            .stamp_kind
            .get_or_insert(if stamp_ns >= 100_000_000_000_000_000 {
                StampKind::WallClock
            } else {
                StampKind::Elapsed
            })
    }

    fn note_frame(&mut self, frame: FrameId) {
        if self.known_frames.insert(frame) {
            let _ = self.rec.log_static(
                layout::frame_entity(frame),
                &[
                    &rerun::CoordinateFrame::new(frame.as_str()) as &dyn rerun::AsComponents,
                    &rerun::TransformAxes3D::new(0.1_f32).with_show_frame(true),
                ],
            );
        }
    }

    fn note_world(&mut self, frame: FrameId) {
        if !self.world_sent {
            self.world_sent = true;
            let world = self.options.world_frame.unwrap_or(frame);
            // The 3D view at "/" renders in the frame of its origin entity; z is up (REP 103).
            let _ = self.rec.log_static(
                layout::SCENE,
                &[
                    &rerun::CoordinateFrame::new(world.as_str()) as &dyn rerun::AsComponents,
                    &rerun::ViewCoordinates::RIGHT_HAND_Z_UP(),
                ],
            );
        }
    }

    fn add(&mut self, record: Record) {
        self.shared.written_records.fetch_add(1, Ordering::Relaxed);
        match record {
            Record::Insert(insert) => self.add_insert(&insert),
            Record::Chain(chain) => self.add_chain(&chain),
        }
    }

    fn add_edge(
        &mut self,
        meta: EdgeMeta<'_>,
        time: (i64, i64, i64),
        rows: &[[f64; 3]; 3],
        t_m: [f64; 3],
    ) {
        self.note_world(meta.parent);
        self.note_frame(meta.parent);
        self.note_frame(meta.child);
        let edge = self.batch.edges.entry(meta.child).or_default();
        edge.times.push(time);
        edge.parent.push(meta.parent.as_str().to_owned());
        edge.child.push(meta.child.as_str().to_owned());
        edge.translation.push(f32s(t_m));
        edge.columns_major.push(column_major(rows));
        edge.unit.push(meta.unit.symbol());
        edge.authority.push(meta.authority.unwrap_or("").to_owned());
        edge.kind
            .push(if meta.is_static { "static" } else { "dynamic" });
        edge.edge_stamp_ns.push(meta.stamp_ns);
        self.batch.rows += 2;
    }

    fn add_insert(&mut self, insert: &InsertRecord) {
        let stamp_ns = insert.stamp.nanos();
        self.stamp_kind(stamp_ns);
        let time = (stamp_ns, insert.lookup_seq, insert.step);
        self.last_time = time;
        match &insert.refused {
            None => {
                let [x, y, z, w] = insert.rotation_xyzw;
                let q =
                    nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z));
                let m = q.to_rotation_matrix();
                let rows = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
                let meta = EdgeMeta {
                    parent: insert.parent,
                    child: insert.child,
                    unit: insert.unit,
                    authority: insert.authority.as_deref(),
                    is_static: insert.is_static,
                    stamp_ns,
                };
                self.add_edge(meta, time, &rows, insert.translation_m);
            }
            Some((why, finding)) => {
                let f = &mut self.batch.findings;
                f.times.push(time);
                let severity = finding.as_ref().map_or(Severity::Error, |f| f.severity);
                f.text.push(format!(
                    "refused insert {} -> {} [{}] at {}: {why}",
                    insert.parent, insert.child, insert.unit, insert.stamp
                ));
                f.level.push(level(severity));
                f.check
                    .push(finding.as_ref().map_or("insert", |f| f.check.name()));
                f.severity.push(severity_name(severity));
                f.order
                    .push(format!("{}_from_{}", insert.parent, insert.child));
                f.parent.push(insert.parent.as_str().to_owned());
                f.child.push(insert.child.as_str().to_owned());
                f.unit.push(insert.unit.symbol());
                f.stamp_ns.push(stamp_ns);
                f.hop.push(-1);
                f.measured
                    .push(finding.as_ref().map_or(f64::NAN, |f| f.measured));
                f.threshold
                    .push(finding.as_ref().map_or(f64::NAN, |f| f.threshold));
                self.batch.rows += 2;
            }
        }
    }

    fn add_chain(&mut self, chain: &ChainRecord) {
        let stamp_ns = chain.query.nanos();
        self.stamp_kind(stamp_ns);
        let last_step = chain.first_step + chain.hops.len().saturating_sub(1) as i64;
        let lookup_time = (stamp_ns, chain.lookup_seq, chain.first_step);
        self.last_time = (stamp_ns, chain.lookup_seq, last_step);
        for (k, hop) in chain.hops.iter().enumerate() {
            let time = (stamp_ns, chain.lookup_seq, chain.first_step + k as i64);
            let meta = EdgeMeta {
                parent: hop.parent,
                child: hop.child,
                unit: hop.unit,
                authority: hop.authority.as_deref(),
                is_static: hop.is_static,
                stamp_ns: hop.edge_stamp.nanos(),
            };
            self.add_edge(
                meta,
                time,
                &hop.parent_from_child_rows,
                hop.parent_from_child_m,
            );
            let b = &mut self.batch;
            let into = hop.into.as_str().to_owned();
            b.probe.times.push(time);
            b.probe.frame.push(into.clone());
            b.probe.position.push(f32s(hop.point_m));
            b.probe
                .label
                .push(format!("hop {}: in {}", k + 1, hop.into));
            b.probe.color.push(PROBE_COLOR);
            if let Some(reference) = hop.reference_m {
                b.reference_probe.times.push(time);
                b.reference_probe.frame.push(into.clone());
                b.reference_probe.position.push(f32s(reference));
                b.reference_probe
                    .label
                    .push(format!("reference after hop {}", k + 1));
                b.reference_probe.color.push(REFERENCE_COLOR);
                b.residual.times.push(time);
                b.residual.values.push(hop.residual_m.unwrap_or(f64::NAN));
                b.rows += 2;
            }
            b.partial.times.push(time);
            b.partial.frame.push(into);
            for axis in &hop.partial_axes {
                b.partial.origins.push(f32s(hop.partial_origin_m));
                b.partial.vectors.push(f32s(axis.map(|v| v * 0.15)));
            }
            // The plots snap float noise to the ideal value, so a correct chain draws flat
            // lines; the edge table keeps the raw numbers.
            for (rows, value) in [
                (&mut b.determinant, snap(hop.determinant, 1.0)),
                (&mut b.orthonormality, snap(hop.orthonormality, 0.0)),
                (&mut b.translation, hop.translation_length_m),
            ] {
                rows.times.push(time);
                rows.values.push(value);
            }
            if let Some(age_s) = hop.age_s {
                b.age.times.push(time);
                b.age.values.push(age_s);
                b.rows += 1;
            }
            let h = &mut b.hops;
            h.times.push(time);
            h.lookup.push(chain.lookup_seq);
            h.hop.push(k as i64 + 1);
            h.order.push(format!("{}_from_{}", hop.into, hop.from));
            h.parent.push(hop.parent.as_str().to_owned());
            h.child.push(hop.child.as_str().to_owned());
            h.direction.push(match hop.direction {
                HopDirection::Up => "up (parent_from_child)",
                HopDirection::Down => "down (child_from_parent)",
            });
            h.unit.push(hop.unit.symbol());
            h.authority
                .push(hop.authority.as_deref().unwrap_or("").to_owned());
            h.kind
                .push(if hop.is_static { "static" } else { "dynamic" });
            h.edge_stamp_ns.push(hop.edge_stamp.nanos());
            h.factor.push(hop.factor.unwrap_or(f64::NAN));
            h.residual_m.push(hop.residual_m.unwrap_or(f64::NAN));
            h.determinant.push(hop.determinant);
            h.orthonormality.push(hop.orthonormality);
            h.translation_m.push(hop.translation_length_m);
            h.age_s.push(hop.age_s.unwrap_or(f64::NAN));
            b.rows += 6;
        }
        let b = &mut self.batch;
        if chain.hops.iter().any(|h| h.residual_m.is_some()) {
            b.bars.times.push(lookup_time);
            b.bars.values.push(
                chain
                    .hops
                    .iter()
                    .map(|h| h.residual_m.unwrap_or(0.0))
                    .collect(),
            );
            b.rows += 1;
        }
        for finding in &chain.findings {
            // A finding's hop counts in composition order; steps run in application order.
            let step = finding
                .hop
                .map(|hop| last_step - hop.min(chain.hops.len().saturating_sub(1)) as i64)
                .unwrap_or(last_step);
            let f = &mut b.findings;
            f.times.push((stamp_ns, chain.lookup_seq, step));
            f.text.push(finding.to_string());
            f.level.push(level(finding.severity));
            f.check.push(finding.check.name());
            f.severity.push(severity_name(finding.severity));
            f.order.push(finding.subject.name());
            f.parent.push(finding.subject.into.as_str().to_owned());
            f.child.push(finding.subject.from.as_str().to_owned());
            f.unit.push(finding.subject.unit.symbol());
            f.stamp_ns.push(finding.stamp.nanos());
            f.hop.push(finding.hop.map_or(-1, |h| h as i64));
            f.measured.push(finding.measured);
            f.threshold.push(finding.threshold);
            b.rows += 2;
        }
        if let Some(error) = &chain.error {
            let f = &mut b.findings;
            f.times.push(lookup_time);
            f.text.push(format!(
                "{} {} <- {} at {} failed: {error}",
                chain.kind, chain.target, chain.source, chain.query
            ));
            f.level.push(rerun::TextLogLevel::ERROR);
            f.check.push(chain.kind);
            f.severity.push("error");
            f.order
                .push(format!("{}_from_{}", chain.target, chain.source));
            f.parent.push(chain.target.as_str().to_owned());
            f.child.push(chain.source.as_str().to_owned());
            f.unit.push("");
            f.stamp_ns.push(stamp_ns);
            f.hop.push(-1);
            f.measured.push(f64::NAN);
            f.threshold.push(f64::NAN);
            b.rows += 2;
        }
        let l = &mut b.lookups;
        l.times.push(lookup_time);
        l.kind.push(chain.kind);
        l.target.push(chain.target.as_str().to_owned());
        l.source.push(chain.source.as_str().to_owned());
        l.query_ns.push(stamp_ns);
        l.hops.push(chain.hops.len() as i64);
        l.final_residual_m.push(
            chain
                .hops
                .last()
                .and_then(|h| h.residual_m)
                .unwrap_or(f64::NAN),
        );
        l.findings.push(chain.findings.len() as i64);
        l.worst.push(chain.worst().map_or("none", severity_name));
        l.error.push(chain.error.clone().unwrap_or_default());
        b.rows += 1;
    }

    fn send_batch(&mut self) {
        let dropped = self.shared.dropped_rows.load(Ordering::Relaxed);
        if dropped != self.dropped_rows_sent {
            self.dropped_rows_sent = dropped;
            self.batch.dropped.times.push(self.last_time);
            self.batch.dropped.values.push(dropped as f64);
            self.batch.rows += 1;
        }
        if self.batch.rows == 0 {
            return;
        }
        let batch = std::mem::take(&mut self.batch);
        if let Err(error) = self.send(batch) {
            self.shared.report_failure(error);
        }
        self.check_size_cap();
    }

    fn send(&self, batch: Batch) -> Result<(), String> {
        let kind = self.stamp_kind.unwrap_or(StampKind::Elapsed);
        let e = |err: &dyn std::fmt::Display| err.to_string();
        for (child, rows) in batch.edges {
            let entity = layout::tree_entity(child);
            let metadata = rerun::AnyValues::default()
                .with_component::<Text>("parent", rows.parent.clone())
                .with_component::<Text>("child", rows.child.clone())
                .with_component::<Text>("unit", rows.unit)
                .with_component::<Text>("authority", rows.authority)
                .with_component::<Text>("kind", rows.kind)
                .with_component_from_data(
                    "edge_stamp_ns",
                    Arc::new(Int64Array::from(rows.edge_stamp_ns)),
                );
            let transforms = rerun::Transform3D::update_fields()
                .with_many_translation(rows.translation)
                .with_many_mat3x3(rows.columns_major.into_iter().map(rerun::datatypes::Mat3x3))
                .with_many_parent_frame(rows.parent)
                .with_many_child_frame(rows.child)
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            self.rec
                .send_columns(entity.clone(), rows.times.columns(kind), transforms)
                .map_err(|x| e(&x))?;
            self.send_any(entity, rows.times.columns(kind), &metadata)?;
        }
        for (entity, rows) in [
            (layout::PROBE, batch.probe),
            (layout::REFERENCE_PROBE, batch.reference_probe),
        ] {
            if rows.times.len() == 0 {
                continue;
            }
            let points = rerun::Points3D::new(rows.position)
                .with_labels(rows.label)
                .with_colors(rows.color)
                // Sized on screen, so the point stays visible however far a mistake throws it.
                .with_radii(std::iter::repeat_n(
                    rerun::components::Radius::new_ui_points(6.0),
                    rows.times.len(),
                ))
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            let frames = rerun::CoordinateFrame::update_fields()
                .with_many_frame(rows.frame)
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            self.rec
                .send_columns(entity, rows.times.columns(kind), points.chain(frames))
                .map_err(|x| e(&x))?;
        }
        if batch.partial.times.len() > 0 {
            let n = batch.partial.times.len();
            let colors: Vec<[u8; 3]> = (0..n)
                .flat_map(|_| [[230, 60, 60], [60, 200, 60], [60, 110, 240]])
                .collect();
            let arrows = rerun::Arrows3D::from_vectors(batch.partial.vectors)
                .with_origins(batch.partial.origins)
                .with_colors(colors)
                .columns(std::iter::repeat_n(3, n))
                .map_err(|x| e(&x))?;
            let frames = rerun::CoordinateFrame::update_fields()
                .with_many_frame(batch.partial.frame)
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            self.rec
                .send_columns(
                    layout::PARTIAL,
                    batch.partial.times.columns(kind),
                    arrows.chain(frames),
                )
                .map_err(|x| e(&x))?;
        }
        for (entity, rows) in [
            (layout::RESIDUAL, batch.residual),
            (layout::DETERMINANT, batch.determinant),
            (layout::ORTHONORMALITY, batch.orthonormality),
            (layout::TRANSLATION, batch.translation),
            (layout::AGE, batch.age),
            (layout::RECORDER, batch.dropped),
        ] {
            if rows.times.len() == 0 {
                continue;
            }
            let scalars = rerun::Scalars::new(rows.values)
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            self.rec
                .send_columns(entity, rows.times.columns(kind), scalars)
                .map_err(|x| e(&x))?;
        }
        if batch.bars.times.len() > 0 {
            // Bars are labelled with hop numbers, 1 at the source end.
            let hop_numbers: Vec<rerun::components::TensorData> = batch
                .bars
                .values
                .iter()
                .map(|v| (1..=v.len() as u32).collect::<Vec<u32>>().into())
                .collect();
            let bars = rerun::BarChart::update_fields()
                .with_many_abscissa(hop_numbers)
                .with_many_values(batch.bars.values)
                .with_many_color(std::iter::repeat_n(
                    rerun::Color::from_rgb(230, 120, 40),
                    batch.bars.times.len(),
                ))
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            self.rec
                .send_columns(layout::RESIDUAL_BARS, batch.bars.times.columns(kind), bars)
                .map_err(|x| e(&x))?;
        }
        if batch.hops.times.len() > 0 {
            let h = batch.hops;
            let values = rerun::AnyValues::default()
                .with_component_from_data("lookup", Arc::new(Int64Array::from(h.lookup)))
                .with_component_from_data("hop", Arc::new(Int64Array::from(h.hop)))
                .with_component::<Text>("order", h.order)
                .with_component::<Text>("parent", h.parent)
                .with_component::<Text>("child", h.child)
                .with_component::<Text>("direction", h.direction)
                .with_component::<Text>("unit", h.unit)
                .with_component::<Text>("authority", h.authority)
                .with_component::<Text>("kind", h.kind)
                .with_component_from_data(
                    "edge_stamp_ns",
                    Arc::new(Int64Array::from(h.edge_stamp_ns)),
                )
                .with_component::<Scalar>("factor", h.factor)
                .with_component::<Scalar>("residual_m", h.residual_m)
                .with_component::<Scalar>("determinant", h.determinant)
                .with_component::<Scalar>("orthonormality", h.orthonormality)
                .with_component::<Scalar>("translation_m", h.translation_m)
                .with_component::<Scalar>("age_s", h.age_s);
            self.send_any(layout::HOPS, h.times.columns(kind), &values)?;
        }
        if batch.findings.times.len() > 0 {
            let f = batch.findings;
            let logs = rerun::TextLog::update_fields()
                .with_many_text(f.text.clone())
                .with_many_level(f.level)
                .columns_of_unit_batches()
                .map_err(|x| e(&x))?;
            self.rec
                .send_columns(layout::FINDINGS, f.times.columns(kind), logs)
                .map_err(|x| e(&x))?;
            let values = rerun::AnyValues::default()
                .with_component::<Text>("check", f.check)
                .with_component::<Text>("severity", f.severity)
                .with_component::<Text>("order", f.order)
                .with_component::<Text>("parent", f.parent)
                .with_component::<Text>("child", f.child)
                .with_component::<Text>("unit", f.unit)
                .with_component_from_data("stamp_ns", Arc::new(Int64Array::from(f.stamp_ns)))
                .with_component_from_data("hop", Arc::new(Int64Array::from(f.hop)))
                .with_component::<Scalar>("measured", f.measured)
                .with_component::<Scalar>("threshold", f.threshold)
                .with_component::<Text>("message", f.text);
            self.send_any(layout::FINDING_TABLE, f.times.columns(kind), &values)?;
        }
        if batch.lookups.times.len() > 0 {
            let l = batch.lookups;
            let values = rerun::AnyValues::default()
                .with_component::<Text>("kind", l.kind)
                .with_component::<Text>("target", l.target)
                .with_component::<Text>("source", l.source)
                .with_component_from_data("query_ns", Arc::new(Int64Array::from(l.query_ns)))
                .with_component_from_data("hops", Arc::new(Int64Array::from(l.hops)))
                .with_component::<Scalar>("final_residual_m", l.final_residual_m)
                .with_component_from_data("findings", Arc::new(Int64Array::from(l.findings)))
                .with_component::<Text>("worst", l.worst)
                .with_component::<Text>("error", l.error);
            self.send_any(layout::LOOKUPS, l.times.columns(kind), &values)?;
        }
        Ok(())
    }

    fn send_any(
        &self,
        entity: impl Into<rerun::EntityPath>,
        times: [TimeColumn; 3],
        values: &rerun::AnyValues,
    ) -> Result<(), String> {
        let columns = values
            .as_serialized_batches()
            .into_iter()
            .map(|batch| batch.column_of_unit_batches())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|x| x.to_string())?;
        self.rec
            .send_columns(entity, times, columns)
            .map_err(|x| x.to_string())
    }
}
