//! The writer thread: receives records from a bounded queue, buffers them as columns
//! ([`super::rows`]), and hands them to Rerun at least every flush interval. Only this
//! thread ever waits on Rerun, so a slow or failed sink never stalls the instrumented code.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rerun::RecordingStream;

use super::layout::{self, colours};
use super::model::{
    ChainRecord, EventRecord, FindingsRecord, InsertRecord, PointKind, PointRecord, Record,
};
use super::rows::{Batch, CallRow, FindingRow, StampKind, TimePoint, level, worst_name};
use crate::check::Severity;
use crate::frame::FrameId;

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
            log::error!(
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
    /// Finish the recording (what the end of the run writes, the end-of-stream marker
    /// included), answer, and stop: later records are counted as dropped.
    Close(SyncSender<Result<(), String>>),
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
    /// Whether lookups have a reference (a nominal tree): without one the residual plot
    /// would stay empty and the layout shows the edge checks in its place.
    pub(crate) has_reference: bool,
    pub(crate) evidence: super::evidence_rows::EvidenceOptions,
}

mod chain_view;
mod finding_groups;
mod thin;

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// Column-major f32, as Rerun's `Mat3x3` stores it.
fn column_major(rows: &[[f64; 3]; 3]) -> [f32; 9] {
    std::array::from_fn(|i| rows[i % 3][i / 3] as f32)
}

/// A static child this close to its parent shares the parent's label (an optical frame on
/// its camera), so the two names do not print over each other (metres).
const SAME_PLACE_M: f64 = 0.03;
/// How far above a program point its label is anchored (metres, the scene's z). The
/// viewer prints a label under its anchor, where frame names sit under their origins;
/// lifted, a target's or an observation's name no longer lands on a nearby frame's.
const PROGRAM_LABEL_LIFT_M: f32 = 0.25;

/// The last value written on an edge's entity, so a hop that repeats it writes nothing.
type EdgeValue = (FrameId, [f32; 3], [f32; 9]);
/// Whether an edge's value moved by more than the drawing resolution: 1 cm, or about
/// 0.3 degrees in any matrix element, or to another parent.
fn edge_moved(a: &EdgeValue, b: &EdgeValue) -> bool {
    let far = |x: &[f32], y: &[f32], limit: f32| {
        x.iter().zip(y).any(|(p, q)| {
            let d = (p - q).abs();
            d.is_nan() || d > limit
        })
    };
    a.0 != b.0 || far(&a.1, &b.1, 0.01) || far(&a.2, &b.2, 0.005)
}

/// An edge's metadata as last written: parent, unit, authority, kind.
type EdgeMeta = (FrameId, &'static str, String, &'static str);

/// A point of the program's own as last written, kept to draw the miss between target and
/// observed, and to merge their labels where the two coincide.
#[derive(Clone)]
struct ProgramPoint {
    stamp_ns: i64,
    time: TimePoint,
    frame: FrameId,
    position_m: [f64; 3],
    label_at: [f32; 3],
    label: String,
    color: [u8; 3],
}

impl ProgramPoint {
    /// The point's row in the 3D view, with `label`.
    fn row(&self, label: String) -> chain_view::PointRow {
        chain_view::PointRow {
            frame: self.frame.as_str(),
            position: f32s(self.position_m),
            label_at: self.label_at,
            label,
            color: self.color,
        }
    }
}

pub(crate) struct Writer {
    rec: RecordingStream,
    shared: Arc<Shared>,
    options: WriterOptions,
    batch: Batch,
    stamp_kind: Option<StampKind>,
    known_frames: HashSet<FrameId>,
    /// Frames whose label another frame's carries, and the labels that carry others.
    label_shared_with: HashMap<FrameId, Vec<FrameId>>,
    label_hidden: HashSet<FrameId>,
    /// The frame the 3D view renders in, once the first edge has named it.
    scene_frame: Option<FrameId>,
    ring: VecDeque<Record>,
    after_left: usize,
    capped: bool,
    dropped_rows_sent: u64,
    last_time: TimePoint,
    edge_values: HashMap<FrameId, EdgeValue>,
    edge_meta: HashMap<FrameId, EdgeMeta>,
    views: chain_view::ChainViews,
    groups: finding_groups::FindingGroups,
    program_target: Option<ProgramPoint>,
    program_observed: Option<ProgramPoint>,
    sends_since_views: u32,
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
            label_shared_with: HashMap::new(),
            label_hidden: HashSet::new(),
            scene_frame: None,
            ring: VecDeque::new(),
            after_left: 0,
            capped: false,
            dropped_rows_sent: 0,
            last_time: (0, 0, 0),
            edge_values: HashMap::new(),
            edge_meta: HashMap::new(),
            views: chain_view::ChainViews::default(),
            groups: finding_groups::FindingGroups::default(),
            program_target: None,
            program_observed: None,
            sends_since_views: 0,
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
            self.options.has_reference,
        ) {
            log::warn!("frame-audit: the recording has no layout ({reason}); the data is complete");
        }
        self.evidence.send_header(&self.rec);
        let mut next_send = Instant::now() + self.options.flush_interval;
        let mut next_health = Instant::now() + self.options.health_interval;
        let mut closing = None;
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
                Ok(Message::Close(reply)) => {
                    closing = Some(reply);
                    break;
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
        self.log_still_present();
        self.flush_views();
        self.send_batch();
        let flushed = self.flush_rerun(Duration::from_secs(30));
        // Other clones of the stream may live on (`Recorder::recording_stream`, a static
        // process default): finishing the file sink now writes the end-of-stream marker
        // without waiting for the last of them to drop.
        self.rec.finalize_deferred_sinks();
        self.evidence.write_json();
        if let Some(reply) = closing {
            let _ = reply.send(flushed);
        }
        // Nothing more is written: what is queued until the queue closes is counted as
        // dropped, and flushes are answered at once.
        drop(self.rec);
        for message in messages {
            match message {
                Message::Record(record) => self.shared.drop_record(record.row_count()),
                Message::Flush(reply) | Message::Close(reply) => {
                    let _ = reply.send(Ok(()));
                }
            }
        }
    }

    /// The findings still present when the recording ends, each with its count.
    fn log_still_present(&mut self) {
        for line in self.groups.still_present() {
            self.push_finding_line(self.last_time, line);
        }
    }

    fn push_finding_line(&mut self, time: TimePoint, line: finding_groups::Line) {
        self.batch.finding_lines.times.push(time);
        self.batch.finding_lines.text.push(line.text);
        self.batch.finding_lines.level.push(level(line.severity));
        self.batch.rows += 1;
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
            self.log_frame(frame);
        }
    }

    /// The frame's axes, and its name as a label (the axes' own name labels cannot be
    /// merged, so frames in one place would print their names over each other).
    fn log_frame(&mut self, frame: FrameId) {
        let mut label = frame.as_str().to_owned();
        if let Some(others) = self.label_shared_with.get(&frame) {
            for other in others {
                label.push_str(&format!(" = {other}"));
            }
        }
        let name = rerun::Points3D::new([[0.0_f32; 3]])
            .with_labels([label])
            .with_colors([colours::LABEL])
            .with_radii([rerun::components::Radius::new_ui_points(2.0)])
            .with_show_labels(!self.label_hidden.contains(&frame));
        let _ = self.rec.log_static(
            layout::frame_entity(frame),
            &[
                &rerun::CoordinateFrame::new(frame.as_str()) as &dyn rerun::AsComponents,
                &rerun::TransformAxes3D::new(0.1_f32).with_show_frame(false),
                &name,
            ],
        );
    }

    /// A static child in its parent's place shares the parent's label.
    fn note_same_place(&mut self, parent: FrameId, child: FrameId, t_m: [f64; 3]) {
        let length = t_m.iter().map(|v| v * v).sum::<f64>().sqrt();
        let same_place = length.is_finite() && length < SAME_PLACE_M;
        if !same_place || self.label_hidden.contains(&child) {
            return;
        }
        // Only one level: a parent that itself shares its label keeps it hidden.
        if self.label_hidden.contains(&parent) {
            return;
        }
        self.label_hidden.insert(child);
        self.label_shared_with
            .entry(parent)
            .or_default()
            .push(child);
        self.log_frame(child);
        self.log_frame(parent);
    }

    fn note_world(&mut self, frame: FrameId) {
        if self.scene_frame.is_none() {
            let world = self.options.world_frame.unwrap_or(frame);
            self.scene_frame = Some(world);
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
        let (entity, other_entity, color) = match point.kind {
            PointKind::Target => (
                layout::PROGRAM_TARGET,
                layout::PROGRAM_OBSERVED,
                colours::PROGRAM_TARGET,
            ),
            PointKind::Observed => (
                layout::PROGRAM_OBSERVED,
                layout::PROGRAM_TARGET,
                colours::PROGRAM_OBSERVED,
            ),
        };
        let position = f32s(point.position_m);
        // Up is known only in the scene's frame (z up); elsewhere the label stays at the point.
        let mut label_at = position;
        if self.scene_frame.or(self.options.world_frame) == Some(point.frame) {
            label_at[2] += PROGRAM_LABEL_LIFT_M;
        }
        let here = ProgramPoint {
            stamp_ns,
            time,
            frame: point.frame,
            position_m: point.position_m,
            label_at,
            label: point.label.clone(),
            color,
        };
        let other = match point.kind {
            PointKind::Target => {
                let other = self.program_observed.clone();
                self.program_target = Some(here.clone());
                other
            }
            PointKind::Observed => {
                let other = self.program_target.clone();
                self.program_observed = Some(here.clone());
                other
            }
        };
        let paired = other.filter(|o| o.stamp_ns == stamp_ns && o.frame == point.frame);
        let apart_m = paired.as_ref().map(|o| {
            o.position_m
                .iter()
                .zip(&here.position_m)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        });
        let mut label = point.label;
        if let (Some(other), Some(apart_m)) = (&paired, apart_m)
            && apart_m < SAME_PLACE_M
        {
            // Where the program's point landed on its target, one label names both (two
            // would print over each other): the earlier point is written again unlabelled.
            label = match point.kind {
                PointKind::Target => format!("{label} = {}", other.label),
                PointKind::Observed => format!("{} = {label}", other.label),
            };
            self.push_points(
                &other_entity.into(),
                vec![(other.time, other.row(String::new()))],
            );
        }
        self.push_points(&entity.into(), vec![(time, here.row(label))]);
        // The miss between where the program sent something and where it ended up.
        if let Some(other) = paired {
            let rows = &mut self.batch.lines;
            let line = rows.entry(layout::PROGRAM_MISS.into()).or_default();
            line.radius_ui = 2.0;
            line.times.push(time);
            line.frame.push(point.frame.as_str());
            line.strips
                .push(vec![[f32s(other.position_m), f32s(here.position_m)]]);
            line.colors.push(vec![colours::MISS]);
            // Unlabelled: the two points carry labels, and a third between them would
            // print over both; the program's own line says by how much.
            line.labels.push(vec![String::new()]);
            self.batch.rows += 1;
        }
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
        let time = (0, record.lookup_seq, record.step);
        let texts: Vec<String> = record.findings.iter().map(ToString::to_string).collect();
        for (finding, text) in record.findings.iter().zip(&texts) {
            let stamp_ns = finding.stamp.nanos();
            self.note_stamp(stamp_ns);
            self.batch.findings.push(
                (stamp_ns, record.lookup_seq, record.step),
                FindingRow {
                    text: text.clone(),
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
            self.batch.rows += 1;
        }
        let seen: Vec<finding_groups::Seen<'_>> = record
            .findings
            .iter()
            .zip(&texts)
            .map(|(f, text)| finding_groups::Seen::of(f, text))
            .collect();
        let stamp_ns = record.findings.first().map_or(time.0, |f| f.stamp.nanos());
        for line in self.groups.observe(None, record.lookup_seq, &seen, false) {
            self.push_finding_line((stamp_ns, record.lookup_seq, record.step), line);
        }
        self.evidence
            .add_findings(record, (stamp_ns, record.lookup_seq, record.step));
    }

    /// A `Transform3D` row of the edge `parent -> child`; a hop that repeats the value last
    /// written writes nothing (unless `always`, for an insert: the data itself).
    fn add_edge(
        &mut self,
        parent: FrameId,
        child: FrameId,
        time: TimePoint,
        rows: &[[f64; 3]; 3],
        t_m: [f64; 3],
        always: bool,
    ) {
        self.note_world(parent);
        self.note_frame(parent);
        self.note_frame(child);
        let value: EdgeValue = (parent, f32s(t_m), column_major(rows));
        // A hop that repeats an edge's value, or moves it less than the drawing resolution
        // (an interpolated hop between samples already drawn), adds nothing to the view;
        // the exact value is in the evidence rows.
        if !always
            && self
                .edge_values
                .get(&child)
                .is_some_and(|last| !edge_moved(last, &value))
        {
            return;
        }
        let edge = self.batch.edges.entry(child).or_default();
        edge.times.push(time);
        edge.parent.push(parent.as_str());
        edge.child.push(child.as_str());
        edge.translation.push(value.1);
        edge.columns_major.push(value.2);
        self.edge_values.insert(child, value);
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
                true,
            );
            if insert.is_static {
                self.note_same_place(insert.parent, insert.child, insert.translation_m);
            }
            // The metadata once per edge, and again when it changes (a re-parenting, a new
            // authority): not with every sample.
            let meta: EdgeMeta = (
                insert.parent,
                insert.unit.symbol(),
                insert.authority.as_deref().unwrap_or("").to_owned(),
                if insert.is_static {
                    "static"
                } else {
                    "dynamic"
                },
            );
            if self.edge_meta.get(&insert.child) != Some(&meta) {
                let edge = self.batch.edges.entry(insert.child).or_default();
                edge.inserts.push(time);
                edge.insert_parent.push(insert.parent.as_str());
                edge.unit.push(meta.1);
                edge.authority.push(meta.2.clone());
                edge.kind.push(meta.3);
                edge.edge_stamp_ns.push(stamp_ns);
                self.edge_meta.insert(insert.child, meta);
                self.batch.rows += 1;
            }
            return;
        };
        let text = format!(
            "refused {} {} -> {} [{}] at {}: {why}",
            insert.call, insert.parent, insert.child, insert.unit, insert.stamp
        );
        let severity = finding.as_ref().map_or(Severity::Error, |f| f.severity);
        let check = finding.as_ref().map_or("insert", |f| f.check.name());
        let measured = finding.as_ref().map_or(f64::NAN, |f| f.measured);
        let seen = [finding_groups::Seen {
            check,
            into: insert.parent,
            from: insert.child,
            severity,
            measured,
            text: &text,
        }];
        let lines = self.groups.observe(None, insert.lookup_seq, &seen, false);
        for line in lines {
            self.push_finding_line(time, line);
        }
        self.evidence.add_refused_insert(insert, time);
        self.batch.findings.push(
            time,
            FindingRow {
                text,
                severity,
                check,
                order: format!("{}_from_{}", insert.parent, insert.child),
                parent: insert.parent,
                child: insert.child,
                unit: insert.unit.symbol(),
                stamp_ns,
                hop: None,
                measured,
                threshold: finding.as_ref().map_or(f64::NAN, |f| f.threshold),
            },
        );
        self.batch.rows += 1;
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
                false,
            );
        }
        let faulty = chain_view::first_faulty_hop(chain);
        self.view_chain(chain, faulty);
        let texts: Vec<String> = chain.findings.iter().map(ToString::to_string).collect();
        for (finding, text) in chain.findings.iter().zip(&texts) {
            // A finding's hop counts in composition order; steps run in application order.
            let step = finding
                .hop
                .map(|hop| last_step - hop.min(chain.hops.len().saturating_sub(1)) as i64)
                .unwrap_or(last_step);
            self.batch.findings.push(
                (stamp_ns, chain.lookup_seq, step),
                FindingRow {
                    text: text.clone(),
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
            self.batch.rows += 1;
        }
        let mut seen: Vec<finding_groups::Seen<'_>> = chain
            .findings
            .iter()
            .zip(&texts)
            .map(|(f, text)| finding_groups::Seen::of(f, text))
            .collect();
        let b = &mut self.batch;
        b.calls.push(
            lookup_time,
            CallRow {
                seq: chain.call_seq,
                call: chain.kind,
                parent: chain.target.as_str(),
                child: chain.source.as_str(),
                unit: "m",
                outcome: chain.error.clone().unwrap_or_else(|| "ok".to_owned()),
                waited_ns: chain.waited_ns.unwrap_or(-1),
            },
        );
        b.rows += 1;
        let error_text = chain
            .error
            .as_ref()
            .filter(|_| chain.error_is_finding)
            .map(|error| {
                format!(
                    "{} {} <- {} at {} failed: {error}",
                    chain.kind, chain.target, chain.source, chain.query
                )
            });
        if let Some(text) = &error_text {
            b.findings.push(
                lookup_time,
                FindingRow {
                    text: text.clone(),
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
            b.rows += 1;
            seen.push(finding_groups::Seen {
                check: chain.kind,
                into: chain.target,
                from: chain.source,
                severity: Severity::Error,
                measured: f64::NAN,
                text,
            });
        }
        let l = &mut b.lookups;
        l.times.push(lookup_time);
        l.kind.push(chain.kind);
        l.target.push(chain.target.as_str());
        l.source.push(chain.source.as_str());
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
        l.faulty_hop.push(faulty.map_or(0, |k| k as i64 + 1));
        l.faulty_edge.push(
            faulty
                .and_then(|k| chain.hops.get(k))
                .map(|h| format!("{}_from_{}", h.parent, h.child))
                .unwrap_or_default(),
        );
        b.rows += 1;
        let scope = Some((chain.target, chain.source));
        let lines = self
            .groups
            .observe(scope, chain.lookup_seq, &seen, !chain.hops.is_empty());
        for line in lines {
            self.push_finding_line(self.last_time, line);
        }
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
        // The plots' held samples every ten sends (a second at the default interval): each
        // costs a chunk per plot, and a chunk's schema outweighs a few rows.
        self.sends_since_views += 1;
        if self.sends_since_views >= 10 {
            self.sends_since_views = 0;
            self.flush_views();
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
