//! The writer thread: receives records from a bounded queue, buffers them as columns
//! ([`super::rows`]), and hands them to Rerun at least every flush interval. Only this
//! thread ever waits on Rerun, so a slow or failed sink never stalls the instrumented code.
//!
//! This file holds the thread's loop and what it sends; one file per kind of record it
//! turns into rows, and one each for the frames' labels, the trigger and the counters.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender};
use std::time::{Duration, Instant};

use rerun::RecordingStream;

use super::layout;
use super::model::Record;
use super::rows::{Batch, StampKind, TimePoint};
use crate::frame::FrameId;

/// Buffered rows are sent when this many accumulate, even before the flush interval.
const MAX_BUFFERED_ROWS: usize = 8192;

/// What the callers send.
pub(crate) enum Message {
    Record(Record),
    /// Send everything buffered, flush Rerun, and answer.
    Flush(SyncSender<Result<(), String>>),
    /// Finish the recording (what the end of the run writes, the end-of-stream marker
    /// included), answer, and stop: later records are counted as dropped.
    Close(SyncSender<Result<(), String>>),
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
    pub(crate) layout: layout::RecordingLayout,
    /// Whether lookups have a reference (a nominal tree): without one the residual plot
    /// would stay empty and the layout shows the edge checks in its place.
    pub(crate) has_reference: bool,
    pub(crate) evidence: super::evidence_rows::EvidenceOptions,
}

mod chain_rows;
mod chain_view;
mod edges;
mod events;
mod finding_groups;
mod findings;
mod frames;
mod inserts;
mod perturbation;
mod program_points;
mod shared;
mod thin;
mod trigger;

use edges::{EdgeMeta, EdgeValue};
use program_points::ProgramPoint;
pub(crate) use shared::Shared;
pub use trigger::Trigger;

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// A static child this close to its parent shares the parent's label (an optical frame on
/// its camera), so the two names do not print over each other (metres).
const SAME_PLACE_M: f64 = 0.03;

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
    /// Whether the program logged a warning or an error line of its own (a file's
    /// finding): then the recording is not clean, whatever the lookups found.
    problem_events: bool,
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
            problem_events: false,
        }
    }

    /// The summary at lookup 0, before the first lookup: the time panel's start would
    /// otherwise show an empty hop panel, and a recording without lookups (a `check`
    /// of single edges) would never fill it. Each lookup's own summary replaces it.
    fn send_summary_before_lookups(&self) {
        self.rec.set_time_sequence(layout::TIMELINE_LOOKUP, 0);
        self.rec.set_time_sequence(layout::TIMELINE_STEP, 0);
        let text = "**Before the first lookup** (lookup #0): the tree as it was inserted. \
                    Each lookup (#1, #2, ...) shows its hops here, from the source frame to \
                    the target, with the edge and the findings of each.";
        let result = self.rec.log(
            layout::SUMMARY,
            &rerun::TextDocument::new(text).with_media_type(rerun::MediaType::markdown()),
        );
        self.rec.reset_time();
        if let Err(e) = result {
            log::warn!("frame-audit: the recording has no summary before its lookups ({e})");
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
            self.options.layout,
        ) {
            log::warn!("frame-audit: the recording has no layout ({reason}); the data is complete");
        }
        self.evidence.send_header(&self.rec);
        self.send_summary_before_lookups();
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

    fn note_stamp(&mut self, stamp_ns: i64) {
        self.stamp_kind.get_or_insert(StampKind::of(stamp_ns));
    }

    fn add(&mut self, record: Record) {
        self.shared.written_records.fetch_add(1, Ordering::Relaxed);
        match record {
            Record::Insert(insert) => self.add_insert(&insert),
            Record::Chain(chain) => self.add_chain(&chain),
            Record::Point(point) => self.add_point(*point),
            Record::Event(event) => self.add_event(*event),
            Record::Findings(findings) => self.add_findings(&findings),
            Record::Perturbation(perturbation) => self.add_perturbation(&perturbation),
        }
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
