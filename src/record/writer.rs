//! The writer thread: receives records from a bounded queue, buffers them as columns
//! ([`super::rows`]), and hands them to Rerun at least every flush interval. Only this
//! thread ever waits on Rerun, so a slow or failed sink never stalls the instrumented code.

use std::collections::{HashSet, VecDeque};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rerun::RecordingStream;

use super::layout;
use super::model::{
    ChainRecord, EventRecord, FindingsRecord, InsertRecord, PointKind, PointRecord, Record,
};
use super::rows::{
    Batch, CallRow, EDGE_CHECK_SERIES, FindingRow, StampKind, TimePoint, worst_name,
};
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

    pub(crate) fn failure(&self) -> Option<String> {
        self.sink_error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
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
    pub(crate) evidence: super::evidence_rows::EvidenceOptions,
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

const PROBE_COLOR: [u8; 3] = [255, 200, 40];
const REFERENCE_COLOR: [u8; 3] = [80, 200, 255];
const TARGET_COLOR: [u8; 3] = [60, 220, 90];
const OBSERVED_COLOR: [u8; 3] = [240, 60, 200];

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
    last_time: TimePoint,
    evidence: super::evidence_rows::EvidenceRows,
}

impl Writer {
    pub(crate) fn new(rec: RecordingStream, shared: Arc<Shared>, options: WriterOptions) -> Writer {
        Writer {
            evidence: super::evidence_rows::EvidenceRows::new(&options.evidence),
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
        // Sent from here, not by the caller: a sink that stalls must not stall the code
        // that opened the recorder either.
        if let Err(reason) = layout::send_blueprint(
            &self.rec,
            &self.options.application_id,
            self.options.view_eye,
        ) {
            eprintln!("frame-audit: the recording has no layout ({reason}); the data is complete");
        }
        self.evidence.send_header(&self.rec);
        let _ = self.rec.log_static(
            layout::EDGE_CHECKS,
            &rerun::SeriesLines::new().with_names(EDGE_CHECK_SERIES),
        );
        let mut next_send = Instant::now() + self.options.flush_interval;
        let mut next_health = Instant::now() + self.options.health_interval;
        loop {
            let wait = next_send.saturating_duration_since(Instant::now());
            match messages.recv_timeout(wait) {
                Ok(Message::Record(record)) => self.accept(record),
                Ok(Message::Flush(reply)) => {
                    self.send_batch();
                    let flushed = self.flush_rerun(Duration::from_secs(30));
                    // Before the answer, so the caller finds the file once flush returns.
                    self.evidence.write_json();
                    let _ = reply.send(flushed);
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
        self.evidence.write_json();
    }

    fn flush_rerun(&self, timeout: Duration) -> Result<(), String> {
        if let Some(failure) = self.shared.failure() {
            return Err(failure);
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

    fn note_stamp(&mut self, stamp_ns: i64) {
        self.stamp_kind.get_or_insert(StampKind::of(stamp_ns));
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
            // The 3D view renders in the frame of its origin entity; z is up (REP 103).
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
            Record::Point(point) => self.add_point(*point),
            Record::Event(event) => self.add_event(*event),
            Record::Findings(findings) => self.add_findings(&findings),
        }
    }

    fn add_point(&mut self, point: PointRecord) {
        let stamp_ns = point.stamp.nanos();
        self.note_stamp(stamp_ns);
        self.note_frame(point.frame);
        let time = (stamp_ns, point.lookup_seq, point.step);
        self.last_time = time;
        let (rows, color) = match point.kind {
            PointKind::Target => (&mut self.batch.target, TARGET_COLOR),
            PointKind::Observed => (&mut self.batch.observed, OBSERVED_COLOR),
        };
        rows.times.push(time);
        rows.frame.push(point.frame.as_str());
        rows.position.push(f32s(point.position_m));
        rows.label.push(point.label);
        rows.color.push(color);
        self.batch.rows += 1;
    }

    fn add_event(&mut self, event: EventRecord) {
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
                    stamp_ns,
                    outcome: event.text.clone(),
                    waited_ns: -1,
                },
            );
            self.batch.rows += 1;
        }
        self.batch.events.times.push(time);
        self.batch.events.text.push(event.text);
        self.batch.events.level.push(event.level);
        self.batch.rows += 1;
    }

    fn add_findings(&mut self, record: &FindingsRecord) {
        for finding in &record.findings {
            let stamp_ns = finding.stamp.nanos();
            self.note_stamp(stamp_ns);
            self.batch.findings.push(
                (stamp_ns, record.lookup_seq, record.step),
                FindingRow {
                    text: finding.to_string(),
                    severity: finding.severity,
                    check: finding.check.name(),
                    order: finding.subject.name(),
                    parent: finding.subject.into,
                    child: finding.subject.from,
                    unit: finding.subject.unit.symbol(),
                    stamp_ns,
                    hop: finding.hop,
                    measured: finding.measured,
                    threshold: finding.threshold,
                },
            );
            self.batch.rows += 2;
        }
    }

    /// A `Transform3D` row of the edge `parent -> child`.
    fn add_edge(
        &mut self,
        parent: FrameId,
        child: FrameId,
        time: TimePoint,
        rows: &[[f64; 3]; 3],
        t_m: [f64; 3],
    ) {
        self.note_world(parent);
        self.note_frame(parent);
        self.note_frame(child);
        let edge = self.batch.edges.entry(child).or_default();
        edge.times.push(time);
        edge.parent.push(parent.as_str());
        edge.child.push(child.as_str());
        edge.translation.push(f32s(t_m));
        edge.columns_major.push(column_major(rows));
        self.batch.rows += 1;
    }

    fn add_insert(&mut self, insert: &InsertRecord) {
        let stamp_ns = insert.stamp.nanos();
        self.note_stamp(stamp_ns);
        let time = (stamp_ns, insert.lookup_seq, insert.step);
        self.last_time = time;
        self.batch.calls.push(
            time,
            CallRow {
                seq: insert.call_seq,
                call: insert.call,
                parent: insert.parent.as_str(),
                child: insert.child.as_str(),
                unit: insert.unit.symbol(),
                stamp_ns,
                outcome: insert
                    .refused
                    .as_ref()
                    .map_or_else(|| "ok".to_owned(), |(why, _)| why.clone()),
                waited_ns: -1,
            },
        );
        self.batch.rows += 1;
        let Some((why, finding)) = &insert.refused else {
            let [x, y, z, w] = insert.rotation_xyzw;
            let q = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, x, y, z));
            let m = q.to_rotation_matrix();
            let rows = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
            self.add_edge(
                insert.parent,
                insert.child,
                time,
                &rows,
                insert.translation_m,
            );
            let edge = self.batch.edges.entry(insert.child).or_default();
            edge.inserts.push(time);
            edge.insert_parent.push(insert.parent.as_str());
            edge.unit.push(insert.unit.symbol());
            edge.authority
                .push(insert.authority.as_deref().unwrap_or("").to_owned());
            edge.kind.push(if insert.is_static {
                "static"
            } else {
                "dynamic"
            });
            edge.edge_stamp_ns.push(stamp_ns);
            self.batch.rows += 1;
            return;
        };
        self.batch.findings.push(
            time,
            FindingRow {
                text: format!(
                    "refused {} {} -> {} [{}] at {}: {why}",
                    insert.call, insert.parent, insert.child, insert.unit, insert.stamp
                ),
                severity: finding.as_ref().map_or(Severity::Error, |f| f.severity),
                check: finding.as_ref().map_or("insert", |f| f.check.name()),
                order: format!("{}_from_{}", insert.parent, insert.child),
                parent: insert.parent,
                child: insert.child,
                unit: insert.unit.symbol(),
                stamp_ns,
                hop: None,
                measured: finding.as_ref().map_or(f64::NAN, |f| f.measured),
                threshold: finding.as_ref().map_or(f64::NAN, |f| f.threshold),
            },
        );
        self.batch.rows += 2;
    }

    fn add_chain(&mut self, chain: &ChainRecord) {
        let stamp_ns = chain.query.nanos();
        self.note_stamp(stamp_ns);
        let last_step = chain.first_step + chain.hops.len().saturating_sub(1) as i64;
        let lookup_time = (stamp_ns, chain.lookup_seq, chain.first_step);
        self.last_time = (stamp_ns, chain.lookup_seq, last_step);
        for (k, hop) in chain.hops.iter().enumerate() {
            let time = (stamp_ns, chain.lookup_seq, chain.first_step + k as i64);
            self.add_edge(
                hop.parent,
                hop.child,
                time,
                &hop.parent_from_child_rows,
                hop.parent_from_child_m,
            );
            let b = &mut self.batch;
            let into = hop.into.as_str();
            b.probe.times.push(time);
            b.probe.frame.push(into);
            b.probe.position.push(f32s(hop.point_m));
            b.probe.label.push(format!("hop {}: in {into}", k + 1));
            b.probe.color.push(PROBE_COLOR);
            if let Some(reference) = hop.reference_m {
                b.reference_probe.times.push(time);
                b.reference_probe.frame.push(into);
                b.reference_probe.position.push(f32s(reference));
                b.reference_probe
                    .label
                    .push(format!("reference after hop {}", k + 1));
                b.reference_probe.color.push(REFERENCE_COLOR);
                b.residual.times.push(time);
                b.residual.values.push(hop.residual_m.unwrap_or(f64::NAN));
                // From where the probe should be to where it is: it points at the probe
                // even when a mistake threw it out of view.
                b.miss.times.push(time);
                b.miss.frame.push(into);
                b.miss.strips.push([f32s(reference), f32s(hop.point_m)]);
                b.rows += 3;
            }
            b.partial.times.push(time);
            b.partial.frame.push(into);
            for axis in &hop.partial_axes {
                b.partial.origins.push(f32s(hop.partial_origin_m));
                b.partial.vectors.push(f32s(axis.map(|v| v * 0.15)));
            }
            // The plot snaps float noise to the ideal value, so a correct chain draws flat
            // lines, and draws a static edge's age as 0 (a gap would break the line); the
            // edge table keeps the raw numbers.
            b.edge_checks_times.push(time);
            b.edge_checks.extend([
                snap(hop.determinant, 1.0),
                snap(hop.orthonormality, 0.0),
                hop.translation_length_m,
                hop.age_s.unwrap_or(0.0),
            ]);
            let h = &mut b.hops;
            h.times.push(time);
            h.lookup.push(chain.lookup_seq);
            h.hop.push(k as i64 + 1);
            h.order.push(format!("{into}_from_{}", hop.from));
            h.parent.push(hop.parent.as_str());
            h.child.push(hop.child.as_str());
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
            b.rows += 4;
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
            b.findings.push(
                (stamp_ns, chain.lookup_seq, step),
                FindingRow {
                    text: finding.to_string(),
                    severity: finding.severity,
                    check: finding.check.name(),
                    order: finding.subject.name(),
                    parent: finding.subject.into,
                    child: finding.subject.from,
                    unit: finding.subject.unit.symbol(),
                    stamp_ns: finding.stamp.nanos(),
                    hop: finding.hop,
                    measured: finding.measured,
                    threshold: finding.threshold,
                },
            );
            b.rows += 2;
        }
        b.calls.push(
            lookup_time,
            CallRow {
                seq: chain.call_seq,
                call: chain.kind,
                parent: chain.target.as_str(),
                child: chain.source.as_str(),
                unit: "m",
                stamp_ns,
                outcome: chain.error.clone().unwrap_or_else(|| "ok".to_owned()),
                waited_ns: chain.waited_ns.unwrap_or(-1),
            },
        );
        b.rows += 1;
        if let Some(error) = chain.error.as_ref().filter(|_| chain.error_is_finding) {
            b.findings.push(
                lookup_time,
                FindingRow {
                    text: format!(
                        "{} {} <- {} at {} failed: {error}",
                        chain.kind, chain.target, chain.source, chain.query
                    ),
                    severity: Severity::Error,
                    check: chain.kind,
                    order: format!("{}_from_{}", chain.target, chain.source),
                    parent: chain.target,
                    child: chain.source,
                    unit: "",
                    stamp_ns,
                    hop: None,
                    measured: f64::NAN,
                    threshold: f64::NAN,
                },
            );
            b.rows += 2;
        }
        let l = &mut b.lookups;
        l.times.push(lookup_time);
        l.kind.push(chain.kind);
        l.target.push(chain.target.as_str());
        l.source.push(chain.source.as_str());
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
        l.worst.push(worst_name(chain.worst()));
        l.error.push(chain.error.clone().unwrap_or_default());
        b.rows += 1;
        self.evidence.add_chain(chain, lookup_time);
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
        let kind = self.stamp_kind.unwrap_or(StampKind::Elapsed);
        if let Err(error) = batch
            .send(&self.rec, kind)
            .and_then(|()| self.evidence.send(&self.rec))
        {
            self.shared.report_failure(error);
        }
        self.check_size_cap();
    }
}
