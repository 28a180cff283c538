//! Recording: every lookup, insert, composition and check result logged to a Rerun
//! recording, hop by hop, with each edge's parent, child, unit, stamp and order.
//!
//! [`Recorder`] is a facade in the spirit of `tracing`: cheap to clone, and
//! [`Recorder::disabled`] costs one branch per call, allocates nothing and runs no checks.
//! Instrument code by attaching a recorder to its tree once ([`FrameTree::attach`]): the
//! tree's own calls are recorded from then on. Code that never sees the recorder records
//! into it through [`set_global`] or [`with_default`] (trees with nothing attached,
//! [`Transform::compose`], [`Transform::inverse`], the free check functions). The explicit
//! wrappers remain: `recorder.lookup(&tree, ..)`, [`Recorder::audit_chain`],
//! [`Recorder::compose`], [`Recorder::check`].
//!
//! ```
//! use frame_audit::record::{Recorder, RecorderOptions};
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::{Stamp, Transform};
//!
//! let path = std::env::temp_dir().join("frame-audit-doc.rrd");
//! let recorder = Recorder::to_file(&path, RecorderOptions::default())?;
//! let tree = FrameTree::new();
//! tree.attach(&recorder); // the one added line
//! let odom_from_base = Transform::builder("odom", "base_link")
//!     .translation_m([1.0, 0.0, 0.0])
//!     .stamp(Stamp::from_secs_f64(1.0)?)
//!     .build()?;
//! tree.set_transform(&odom_from_base)?;
//! let found = tree.lookup("odom", "base_link", LookupTime::Latest)?;
//! assert_eq!(found.apply_point([0.0; 3]), [1.0, 0.0, 0.0]);
//! recorder.flush()?; // also done every 100 ms and when the last clone is dropped
//! assert_eq!(recorder.stats().written_records, 2);
//! assert!(std::fs::metadata(&path)?.len() > 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Rows go through a bounded queue to a writer thread that sends them to Rerun as columns
//! at least every 100 ms; when the sink falls behind, rows are dropped and counted instead
//! of blocking the caller, and a failing sink is reported once and never changes control
//! flow. The environment variable [`ENV_RRD`] turns recording on without touching code
//! (see [`global`]).

mod global;
mod layout;
mod model;
mod observer;
mod program;
mod rows;
mod writer;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use thiserror::Error;

use crate::check::{self, Finding, KnownPointReport, Tolerances};
use crate::frame::{FrameId, FrameRef, Stamp};
use crate::observe::Quiet;
use crate::transform::{Transform, TransformError};
use crate::tree::observer::{InsertEvent, InsertForm};
use crate::tree::{FrameTree, LookupTime, TreeError};
use model::Record;
use writer::{Message, Shared, Writer, WriterOptions};

pub use global::{FlushGuard, flush_on_exit, global, set_global, with_default};
pub use layout::{TIMELINE_LOOKUP, TIMELINE_STAMP, TIMELINE_STEP, ViewEye, blueprint};
pub use program::EventLevel;
pub use writer::Trigger;

/// The environment variable that points the global recorder at an `.rrd` path.
pub const ENV_RRD: &str = "FRAME_AUDIT_RRD";

/// Why a recorder could not be opened or flushed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum RecordError {
    /// Rerun refused to open the sink (an unwritable path, a bad address).
    #[error("cannot open the recording sink {target}: {reason}")]
    Open {
        /// The path or address.
        target: String,
        /// Rerun's reason.
        reason: String,
    },
    /// The sink failed while recording (disk full, viewer gone).
    #[error("the recording sink failed: {reason}")]
    SinkFailed {
        /// What failed.
        reason: String,
    },
    /// The writer thread is gone.
    #[error("the recorder's writer thread has stopped")]
    WriterGone,
    /// The sink did not take the data in time (a stalled viewer, say).
    #[error("the recording sink did not take the data within {waited_ms} ms")]
    Timeout {
        /// How long the flush waited.
        waited_ms: u64,
    },
    /// [`set_global`] was called after the global recorder was installed or first used.
    #[error(
        "the global recorder is already set (by an earlier set_global, or by the first use of \
         record::global() from {ENV_RRD}); set it once, at the start of main"
    )]
    GlobalAlreadySet,
}

/// How a recorder audits and writes.
#[derive(Debug, Clone)]
pub struct RecorderOptions {
    /// The checks' tolerances.
    pub tolerances: Tolerances,
    /// The point pushed through every chain, in the chain's source frame, metres
    /// (default `[0.5, 0.4, 1.0]`: off every axis, so no rotation leaves it in place).
    pub probe_m: [f64; 3],
    /// The reference for the residual per hop: the nominal tree (URDF, CAD). Edges it does
    /// not hold count as correct. Without it no residual is recorded.
    pub nominal: Option<Arc<FrameTree>>,
    /// Records the queue holds before new ones are dropped (default 16384).
    pub queue_capacity: usize,
    /// How often buffered rows are sent (default 100 ms, and Rerun's batcher matches).
    pub flush_interval: Duration,
    /// How long [`Recorder::flush`], and the final flush when the last clone goes, wait
    /// for a sink that does not take the data (default 30 s).
    pub flush_timeout: Duration,
    /// Keep only the records around problems (default: write everything).
    pub trigger: Option<Trigger>,
    /// Stop writing (and count what is dropped) once the file reaches this size.
    pub max_file_bytes: Option<u64>,
    /// The frame the 3D view renders in (default: the first parent frame recorded).
    pub world_frame: Option<FrameId>,
    /// Where the 3D view looks from and at, in the world frame (default: the viewer's
    /// choice, which can miss a scene that a mistake stretched far).
    pub view_eye: Option<ViewEye>,
    /// The Rerun application id.
    pub application_id: String,
}

impl Default for RecorderOptions {
    fn default() -> Self {
        RecorderOptions {
            tolerances: Tolerances::default(),
            probe_m: [0.5, 0.4, 1.0],
            nominal: None,
            queue_capacity: 16_384,
            flush_interval: Duration::from_millis(100),
            flush_timeout: Duration::from_secs(30),
            trigger: None,
            max_file_bytes: None,
            world_frame: None,
            view_eye: None,
            application_id: "frame_audit".to_owned(),
        }
    }
}

/// How much the recorder wrote and dropped.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecorderStats {
    /// Records handed to Rerun.
    pub written_records: u64,
    /// Records dropped because the queue was full, the sink failed or the cap was hit.
    pub dropped_records: u64,
    /// Rows those dropped records would have produced.
    pub dropped_rows: u64,
    /// The sink's failure, if it failed.
    pub sink_error: Option<String>,
}

struct Inner {
    queue: Option<SyncSender<Message>>,
    shared: Arc<Shared>,
    options: Arc<RecorderOptions>,
    // A handle on the stream the writer sends to, for rows of the caller's own.
    stream: rerun::RecordingStream,
    lookups: AtomicI64,
    steps: AtomicI64,
    calls: AtomicI64,
    // The newest stamp any recorded call or program event carried: the program's "now",
    // against which a latest-time lookup's stamps are checked.
    newest_stamp_ns: AtomicI64,
    writer: Option<JoinHandle<()>>,
    // Signalled when the writer has sent everything and flushed (in a mutex only so the
    // recorder is `Sync`; drop has it to itself).
    writer_done: Mutex<Receiver<()>>,
}

impl Drop for Inner {
    fn drop(&mut self) {
        // Closing the queue ends the writer, which sends what is left and flushes. A sink
        // that stalls for good must not hang the program on its way out: past the flush
        // timeout the writer is left to finish, or not, on its own.
        drop(self.queue.take());
        let timeout = self.options.flush_timeout;
        let done = self
            .writer_done
            .get_mut()
            .unwrap_or_else(|e| e.into_inner());
        match done.recv_timeout(timeout) {
            Ok(()) | Err(RecvTimeoutError::Disconnected) => {
                if let Some(writer) = self.writer.take() {
                    let _ = writer.join();
                }
            }
            Err(RecvTimeoutError::Timeout) => eprintln!(
                "frame-audit: the recording sink did not finish within {:.1} s; the last \
                 rows may be missing",
                timeout.as_secs_f64()
            ),
        }
    }
}

/// The recording facade. Clones share one writer; the last clone to go flushes it.
///
/// A recorder is a [`crate::tree::observer::TreeObserver`] and an
/// [`crate::observe::Observer`]: attach it to a tree once ([`FrameTree::attach`]), or make
/// it the default ([`set_global`], [`with_default`]), and the tree's calls, compositions
/// and checks are recorded with no change at the call sites.
#[derive(Clone, Default)]
pub struct Recorder {
    inner: Option<Arc<Inner>>,
    // Kept when recording is off (`RERUN=off`, a disabled stream), so the checks a
    // recorder runs answer the same either way; `None` means the defaults.
    options: Option<Arc<RecorderOptions>>,
}

fn default_options() -> &'static RecorderOptions {
    static DEFAULT: OnceLock<RecorderOptions> = OnceLock::new();
    DEFAULT.get_or_init(RecorderOptions::default)
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("enabled", &self.is_enabled())
            .finish()
    }
}

fn batcher(options: &RecorderOptions) -> rerun::log::ChunkBatcherConfig {
    rerun::log::ChunkBatcherConfig {
        flush_tick: options.flush_interval,
        ..rerun::log::ChunkBatcherConfig::DEFAULT
    }
}

fn builder(options: &RecorderOptions) -> rerun::RecordingStreamBuilder {
    rerun::RecordingStreamBuilder::new(rerun::ApplicationId::new_or_unknown(
        options.application_id.clone(),
    ))
    .batcher_config(batcher(options))
}

impl Recorder {
    /// A recorder that records nothing: one branch per call, no allocation, no checks.
    /// Its checks ([`Recorder::audit_chain`], [`Recorder::check`]) use the default options.
    pub const fn disabled() -> Recorder {
        Recorder {
            inner: None,
            options: None,
        }
    }

    /// A recorder that records nothing but audits with `options`: what a recorder opened
    /// with `RERUN=off` is, so switching recording off never changes a result.
    pub fn disabled_with(options: RecorderOptions) -> Recorder {
        Recorder {
            inner: None,
            options: Some(Arc::new(options)),
        }
    }

    /// Whether this recorder records.
    #[inline]
    pub fn is_enabled(&self) -> bool {
        self.inner.is_some()
    }

    /// Records to an `.rrd` file. With Rerun's `RERUN=off` set, returns a disabled
    /// recorder that keeps `options`, and creates no file.
    ///
    /// # Errors
    ///
    /// [`RecordError::Open`] when Rerun cannot create the file (a missing directory, no
    /// permission).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    ///
    /// let path = std::env::temp_dir().join("frame-audit-to-file.rrd");
    /// let recorder = Recorder::to_file(&path, RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// tree.attach(&recorder); // every call on `tree` is recorded from here on
    /// assert!(Recorder::to_file("/no/such/dir/x.rrd", RecorderOptions::default()).is_err());
    /// # Ok::<(), frame_audit::record::RecordError>(())
    /// ```
    pub fn to_file(
        path: impl AsRef<Path>,
        options: RecorderOptions,
    ) -> Result<Recorder, RecordError> {
        let path = path.as_ref().to_path_buf();
        let rec = builder(&options)
            .save(&path)
            .map_err(|e| RecordError::Open {
                target: path.display().to_string(),
                reason: e.to_string(),
            })?;
        Ok(Recorder::start(rec, options, Some(path)))
    }

    /// Streams to a Rerun viewer or server over gRPC: `host:port` or a full
    /// `rerun+http://host:port/proxy` URL. Connecting happens in the background; a viewer
    /// that never answers is reported once, as a sink failure.
    ///
    /// # Errors
    ///
    /// [`RecordError::Open`] when the address is not a valid URL.
    pub fn connect(address: &str, options: RecorderOptions) -> Result<Recorder, RecordError> {
        let url = if address.contains("://") {
            address.to_owned()
        } else {
            format!("rerun+http://{address}/proxy")
        };
        let rec = builder(&options)
            .connect_grpc_opts(url.clone())
            .map_err(|e| RecordError::Open {
                target: url,
                reason: e.to_string(),
            })?;
        Ok(Recorder::start(rec, options, None))
    }

    /// Spawns a local Rerun viewer (the `rerun` executable on `PATH`) and streams to it.
    ///
    /// # Errors
    ///
    /// [`RecordError::Open`] when the viewer cannot be started.
    pub fn spawn_viewer(options: RecorderOptions) -> Result<Recorder, RecordError> {
        let rec = builder(&options).spawn().map_err(|e| RecordError::Open {
            target: "a spawned viewer".to_owned(),
            reason: e.to_string(),
        })?;
        Ok(Recorder::start(rec, options, None))
    }

    /// Records into memory (for tests): read it back from the storage after [`Recorder::flush`].
    ///
    /// # Errors
    ///
    /// [`RecordError::Open`] when Rerun refuses the memory sink.
    pub fn in_memory(
        options: RecorderOptions,
    ) -> Result<(Recorder, rerun::sink::MemorySinkStorage), RecordError> {
        let (rec, storage) = builder(&options).memory().map_err(|e| RecordError::Open {
            target: "memory".to_owned(),
            reason: e.to_string(),
        })?;
        Ok((Recorder::start(rec, options, None), storage))
    }

    /// Records into a stream made with Rerun's own builder (any sink it supports). The
    /// blueprint is sent; set the stream's batcher `flush_tick` to 100 ms to match.
    pub fn from_stream(rec: rerun::RecordingStream, options: RecorderOptions) -> Recorder {
        Recorder::start(rec, options, None)
    }

    fn start(
        rec: rerun::RecordingStream,
        options: RecorderOptions,
        file_path: Option<PathBuf>,
    ) -> Recorder {
        if !rec.is_enabled() {
            return Recorder::disabled_with(options);
        }
        let options = Arc::new(options);
        let shared = Arc::new(Shared::default());
        let (queue, messages) = mpsc::sync_channel(options.queue_capacity.max(1));
        let stream = rec.clone();
        let writer = Writer::new(
            rec,
            Arc::clone(&shared),
            WriterOptions {
                flush_interval: options.flush_interval,
                health_interval: Duration::from_secs(1),
                trigger: options.trigger,
                max_file_bytes: options.max_file_bytes,
                file_path,
                world_frame: options.world_frame,
                application_id: options.application_id.clone(),
                view_eye: options.view_eye,
            },
        );
        let (done, writer_done) = mpsc::sync_channel(1);
        let handle = std::thread::Builder::new()
            .name("frame-audit-recorder".to_owned())
            .spawn(move || {
                writer.run(messages);
                let _ = done.send(());
            });
        match handle {
            Ok(handle) => Recorder {
                options: Some(Arc::clone(&options)),
                inner: Some(Arc::new(Inner {
                    queue: Some(queue),
                    shared,
                    options,
                    stream,
                    lookups: AtomicI64::new(0),
                    steps: AtomicI64::new(0),
                    calls: AtomicI64::new(0),
                    newest_stamp_ns: AtomicI64::new(i64::MIN),
                    writer: Some(handle),
                    writer_done: Mutex::new(writer_done),
                })),
            },
            Err(error) => {
                eprintln!(
                    "frame-audit: cannot start the recorder thread ({error}); recording is off"
                );
                Recorder {
                    inner: None,
                    options: Some(options),
                }
            }
        }
    }

    /// The options this recorder audits with, recording or not.
    pub fn options(&self) -> &RecorderOptions {
        match &self.options {
            Some(options) => options,
            None => default_options(),
        }
    }

    /// The Rerun stream this recorder writes to, for logging anything else on the same
    /// recording (`None` when recording is off). Rows logged through it go straight to
    /// Rerun, beside the recorder's own; give them the [`TIMELINE_STAMP`] timeline
    /// (`set_time` with the same nanoseconds) to line them up with the transforms.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// if let Some(stream) = recorder.recording_stream() {
    ///     stream.set_duration_secs(frame_audit::record::TIMELINE_STAMP, 1.5);
    ///     stream
    ///         .log("camera/image_size", &rerun::Scalars::single(640.0))
    ///         .expect("logged");
    /// }
    /// # Ok::<(), frame_audit::record::RecordError>(())
    /// ```
    pub fn recording_stream(&self) -> Option<&rerun::RecordingStream> {
        self.inner.as_ref().map(|i| &i.stream)
    }

    /// Counts of what was written and dropped, and the sink's failure if any.
    pub fn stats(&self) -> RecorderStats {
        let Some(inner) = &self.inner else {
            return RecorderStats::default();
        };
        RecorderStats {
            written_records: inner.shared.written_records.load(Ordering::Relaxed),
            dropped_records: inner.shared.dropped_records.load(Ordering::Relaxed),
            dropped_rows: inner.shared.dropped_rows.load(Ordering::Relaxed),
            sink_error: inner.shared.failure(),
        }
    }

    /// Sends everything queued to Rerun and waits until the sink has it, or until the
    /// flush timeout (default 30 s). Done automatically at least every 100 ms and when the
    /// last clone is dropped.
    pub fn flush(&self) -> Result<(), RecordError> {
        let Some(inner) = &self.inner else {
            return Ok(());
        };
        let Some(queue) = &inner.queue else {
            return Err(RecordError::WriterGone);
        };
        let timeout = inner.options.flush_timeout;
        let timed_out = || RecordError::Timeout {
            waited_ms: u64::try_from(timeout.as_millis()).unwrap_or(u64::MAX),
        };
        let started = Instant::now();
        let (reply, answer) = mpsc::sync_channel(1);
        let mut message = Message::Flush(reply);
        // The queue may be full of records a stalled sink cannot take: wait, but not
        // forever.
        loop {
            match queue.try_send(message) {
                Ok(()) => break,
                Err(TrySendError::Disconnected(_)) => return Err(RecordError::WriterGone),
                Err(TrySendError::Full(_)) if started.elapsed() >= timeout => {
                    return Err(timed_out());
                }
                Err(TrySendError::Full(back)) => {
                    message = back;
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        }
        match answer.recv_timeout(timeout.saturating_sub(started.elapsed())) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(reason)) => Err(RecordError::SinkFailed { reason }),
            Err(RecvTimeoutError::Timeout) => Err(timed_out()),
            Err(RecvTimeoutError::Disconnected) => Err(RecordError::WriterGone),
        }
    }

    fn push(inner: &Inner, mut record: Record) {
        record.set_call_seq(&inner.calls);
        let rows = record.row_count();
        let sent = inner
            .queue
            .as_ref()
            .is_some_and(|queue| queue.try_send(Message::Record(record)).is_ok());
        if !sent {
            inner.shared.drop_record(rows);
        }
    }

    fn push_chain(inner: &Inner, mut chain: model::ChainRecord) {
        chain.lookup_seq = inner.lookups.fetch_add(1, Ordering::Relaxed) + 1;
        // The hops of one lookup occupy consecutive steps.
        let steps = chain.hops.len().max(1) as i64;
        chain.first_step = inner.steps.fetch_add(steps, Ordering::Relaxed) + 1;
        Recorder::push(inner, Record::Chain(Box::new(chain)));
    }

    fn push_insert(inner: &Inner, mut insert: model::InsertRecord) {
        insert.lookup_seq = inner.lookups.load(Ordering::Relaxed);
        insert.step = inner.steps.load(Ordering::Relaxed);
        Recorder::push(inner, Record::Insert(Box::new(insert)));
    }

    /// [`FrameTree::lookup`], audited: the chain hop by hop, the probe point after each
    /// hop, the residual per hop against the nominal tree, every check, and the findings.
    /// The answer is the tree's, recorded or not. (With the recorder attached to the tree,
    /// a plain `tree.lookup(..)` records the same.)
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged: an unknown frame, no path, extrapolation.
    pub fn lookup(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        at: impl Into<LookupTime>,
    ) -> Result<Transform, TreeError> {
        let _quiet = Quiet::enter();
        let Some(inner) = &self.inner else {
            return tree.lookup(target, source, at);
        };
        let (target, source, at) = (target.to_frame_id()?, source.to_frame_id()?, at.into());
        Recorder::audited_lookup(inner, tree, target, source, at, None)
    }

    /// A lookup at [`LookupTime::Latest`] used for data stamped `data_time` (an image, a
    /// scan): the answer is the tree's latest, and the stamps are checked against
    /// `data_time`, so a publisher that stopped shows as a stale edge instead of passing
    /// silently.
    ///
    /// # Errors
    ///
    /// The tree's [`TreeError`], unchanged.
    pub fn lookup_latest_for(
        &self,
        tree: &FrameTree,
        target: impl FrameRef,
        source: impl FrameRef,
        data_time: Stamp,
    ) -> Result<Transform, TreeError> {
        let _quiet = Quiet::enter();
        let Some(inner) = &self.inner else {
            return tree.lookup(target, source, LookupTime::Latest);
        };
        let (target, source) = (target.to_frame_id()?, source.to_frame_id()?);
        Recorder::audited_lookup(
            inner,
            tree,
            target,
            source,
            LookupTime::Latest,
            Some(data_time),
        )
    }

    fn audited_lookup(
        inner: &Inner,
        tree: &FrameTree,
        target: FrameId,
        source: FrameId,
        at: LookupTime,
        data_time: Option<Stamp>,
    ) -> Result<Transform, TreeError> {
        let answer = tree.lookup_traced(target, source, at);
        Recorder::record_trace(
            inner,
            "lookup",
            (target, source, at),
            answer.as_ref(),
            data_time,
            true,
        );
        answer.map(|trace| trace.transform)
    }

    /// Records a traced lookup or its failure; stamps are checked against `data_time`
    /// (default: the lookup's own time) when `check_stamps`.
    fn record_trace(
        inner: &Inner,
        kind: &'static str,
        (target, source, at): (FrameId, FrameId, LookupTime),
        outcome: Result<&crate::tree::LookupTrace, &TreeError>,
        data_time: Option<Stamp>,
        check_stamps: bool,
    ) -> i64 {
        let mut record = match outcome {
            Ok(trace) => model::lookup_record(
                trace,
                target,
                source,
                data_time.unwrap_or(trace.stamp),
                &inner.options,
                check_stamps,
            ),
            Err(error) => {
                let query = match (data_time, at) {
                    (Some(stamp), _) | (None, LookupTime::At(stamp)) => stamp,
                    (None, LookupTime::Latest) => Stamp::ZERO,
                };
                model::failure_record(kind, target, source, query, error.to_string())
            }
        };
        record.kind = kind;
        Recorder::push_chain_returning(inner, record)
    }

    fn push_chain_returning(inner: &Inner, chain: model::ChainRecord) -> i64 {
        let seq = inner.lookups.load(Ordering::Relaxed) + 1;
        Recorder::push_chain(inner, chain);
        seq
    }

    /// [`FrameTree::set_transform`], recorded: the edge as a `Transform3D` with its
    /// parent and child frames, or the refusal with its reason and finding. (With the
    /// recorder attached to the tree, a plain `tree.set_transform(..)` records the same.)
    ///
    /// # Errors
    ///
    /// The tree's refusal, unchanged.
    pub fn set_transform(
        &self,
        tree: &FrameTree,
        parent_from_child: &Transform,
    ) -> Result<(), TreeError> {
        self.insert(tree, parent_from_child, false)
    }

    /// [`FrameTree::set_static_transform`], recorded.
    ///
    /// # Errors
    ///
    /// The tree's refusal, unchanged.
    pub fn set_static_transform(
        &self,
        tree: &FrameTree,
        parent_from_child: &Transform,
    ) -> Result<(), TreeError> {
        self.insert(tree, parent_from_child, true)
    }

    fn insert(&self, tree: &FrameTree, t: &Transform, is_static: bool) -> Result<(), TreeError> {
        let _quiet = Quiet::enter();
        let result = if is_static {
            tree.set_static_transform(t)
        } else {
            tree.set_transform(t)
        };
        if let Some(inner) = &self.inner {
            let form = if is_static {
                InsertForm::SetStaticTransform
            } else {
                InsertForm::SetTransform
            };
            let event = InsertEvent::of_transform(form, t, is_static, result.as_ref().map(|_| ()));
            Recorder::push_insert(inner, model::insert_record(&event));
        }
        result
    }

    /// Audits a chain of your own transforms (composition order: `chain[0] * chain[1] *
    /// ...`) exactly as a lookup is audited: every check, the timestamps at `query`, the
    /// probe point after each hop and, with a `reference` chain of the same frames, the
    /// residual per hop. Returns the findings, the same with recording on or off.
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when the chain does not compose or the reference
    /// names other frames; [`TransformError::EmptyChain`] for an empty chain.
    pub fn audit_chain(
        &self,
        chain: &[Transform],
        query: Option<Stamp>,
        reference: Option<&[Transform]>,
    ) -> Result<Vec<Finding>, TransformError> {
        let _quiet = Quiet::enter();
        let composed = check::compose_chain(chain)?;
        if let Some(reference) = reference {
            same_frames(chain, reference)?;
        }
        let Some(inner) = &self.inner else {
            return Ok(model::chain_findings(
                chain,
                reference,
                query,
                &self.options().tolerances,
            ));
        };
        let record = model::chain_record(
            model::OwnChain {
                kind: "chain",
                composed: &composed,
                chain,
                reference,
                query,
                probe_m: inner.options.probe_m,
            },
            Vec::new(),
            &inner.options.tolerances,
        );
        let findings = record.findings.clone();
        Recorder::push_chain(inner, record);
        Ok(findings)
    }

    /// `a_from_b.compose(b_from_c)`, recorded as a two-hop chain with its checks. (With
    /// the recorder as the default, a plain `compose` records the same.)
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when `a_from_b`'s from-frame is not `b_from_c`'s
    /// into-frame.
    pub fn compose(
        &self,
        a_from_b: &Transform,
        b_from_c: &Transform,
    ) -> Result<Transform, TransformError> {
        let _quiet = Quiet::enter();
        let composed = a_from_b.compose(b_from_c);
        if let Some(inner) = &self.inner {
            Recorder::record_composition(inner, &[a_from_b, b_from_c], composed.as_ref());
        }
        composed
    }

    fn record_composition(
        inner: &Inner,
        factors: &[&Transform],
        composed: Result<&Transform, &TransformError>,
    ) {
        let kind = if factors.len() == 2 {
            "compose"
        } else {
            "compose_chain"
        };
        let record = match composed {
            Ok(composed) => {
                let chain: Vec<Transform> = factors.iter().map(|t| (*t).clone()).collect();
                model::chain_record(
                    model::OwnChain {
                        kind,
                        composed,
                        chain: &chain,
                        reference: None,
                        query: None,
                        probe_m: inner.options.probe_m,
                    },
                    Vec::new(),
                    &inner.options.tolerances,
                )
            }
            Err(error) => {
                let (Some(first), Some(last)) = (factors.first(), factors.last()) else {
                    return;
                };
                let stamp = factors.iter().map(|t| t.stamp()).max().unwrap_or_default();
                model::failure_record(
                    kind,
                    first.into_frame(),
                    last.from_frame(),
                    stamp,
                    error.to_string(),
                )
            }
        };
        Recorder::push_chain(inner, record);
    }

    /// Every single-transform check on one transform, recorded as a one-hop chain. The
    /// findings are the same with recording on or off.
    pub fn check(&self, transform: &Transform) -> Vec<Finding> {
        let _quiet = Quiet::enter();
        let Some(inner) = &self.inner else {
            return check::audit_transform(transform, &self.options().tolerances);
        };
        let record = model::chain_record(
            model::OwnChain {
                kind: "check",
                composed: transform,
                chain: std::slice::from_ref(transform),
                reference: None,
                query: None,
                probe_m: inner.options.probe_m,
            },
            Vec::new(),
            &inner.options.tolerances,
        );
        let findings = record.findings.clone();
        Recorder::push_chain(inner, record);
        findings
    }

    /// [`check::known_point`], recorded: the known point is the probe, so the recording
    /// shows it after each hop, and the finding names the edge where it departs from the
    /// reference.
    ///
    /// # Errors
    ///
    /// [`TransformError::FrameMismatch`] when the chain does not compose or the reference
    /// names other frames.
    pub fn known_point(
        &self,
        chain: &[Transform],
        point_in_source_m: [f64; 3],
        expected_in_target_m: [f64; 3],
        reference: Option<&[Transform]>,
    ) -> Result<KnownPointReport, TransformError> {
        let _quiet = Quiet::enter();
        let report = check::known_point(
            chain,
            point_in_source_m,
            expected_in_target_m,
            reference,
            &self.options().tolerances,
        )?;
        if let Some(inner) = &self.inner {
            let composed = check::compose_chain(chain)?;
            let record = model::chain_record(
                model::OwnChain {
                    kind: "known_point",
                    composed: &composed,
                    chain,
                    reference,
                    query: None,
                    probe_m: point_in_source_m,
                },
                report.findings.clone(),
                &inner.options.tolerances,
            );
            Recorder::push_chain(inner, record);
        }
        Ok(report)
    }
}

fn same_frames(chain: &[Transform], reference: &[Transform]) -> Result<(), TransformError> {
    let same = chain.len() == reference.len()
        && chain
            .iter()
            .zip(reference)
            .all(|(c, r)| c.into_frame() == r.into_frame() && c.from_frame() == r.from_frame());
    if same {
        return Ok(());
    }
    let (c, r) = (
        check::compose_chain(chain)?,
        check::compose_chain(reference)?,
    );
    Err(TransformError::FrameMismatch {
        left_into: c.into_frame(),
        left_from: c.from_frame(),
        right_into: r.into_frame(),
        right_from: r.from_frame(),
    })
}
