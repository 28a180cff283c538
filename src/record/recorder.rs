//! [`Recorder`]: the facade, its constructors, its queue to the writer thread, and flush.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI64, AtomicU8, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

#[cfg(doc)]
use super::TIMELINE_STAMP;
use super::model::{self, Record};
use super::writer::{Message, Shared, Writer, WriterOptions};
use super::{RecordError, RecorderOptions, RecorderStats};
#[cfg(doc)]
use crate::tree::FrameTree;

pub(super) struct Inner {
    queue: Option<SyncSender<Message>>,
    shared: Arc<Shared>,
    pub(super) options: Arc<RecorderOptions>,
    // A handle on the stream the writer sends to, for rows of the caller's own.
    stream: rerun::RecordingStream,
    pub(super) lookups: AtomicI64,
    pub(super) steps: AtomicI64,
    calls: AtomicI64,
    // The newest stamp any recorded call or program event carried: the program's "now",
    // against which a latest-time lookup's stamps are checked.
    pub(super) newest_stamp_ns: AtomicI64,
    // The caller's failure category for what is recorded next (`category.rs`).
    pub(super) category: AtomicU8,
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
            Err(RecvTimeoutError::Timeout) => log::warn!(
                "frame-audit: the recording sink did not finish within {:.1} s; the last \
                 rows may be missing",
                timeout.as_secs_f64()
            ),
        }
    }
}

/// The recording facade. Clones share one writer; the last clone to go flushes it.
///
/// A recorder is an [`crate::observe::Observer`]: attach it to a tree once
/// ([`FrameTree::attach`]), or make it a default ([`crate::observe::set_global`],
/// [`crate::observe::with_default`]), and the tree's calls, compositions and checks are
/// recorded with no change at the call sites.
#[derive(Clone, Default)]
pub struct Recorder {
    pub(super) inner: Option<Arc<Inner>>,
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
    /// [`RecordError::Open`] when the address is not a valid URL. A viewer that is not
    /// there is not an error here (connecting happens in the background).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{RecordError, Recorder, RecorderOptions};
    /// // Not a Rerun address: refused at once, before any network is touched.
    /// let refused = Recorder::connect("ftp://viewer", RecorderOptions::default());
    /// assert!(matches!(refused, Err(RecordError::Open { .. })));
    /// ```
    ///
    /// ```no_run
    /// // no_run: streams to a viewer that must be listening on localhost:9876 (`rerun`).
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// let recorder = Recorder::connect("localhost:9876", RecorderOptions::default())?;
    /// FrameTree::new().attach(&recorder);
    /// # Ok::<(), frame_audit::record::RecordError>(())
    /// ```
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
    /// [`RecordError::Open`] when the viewer cannot be started (no `rerun` on `PATH`).
    ///
    /// # Examples
    ///
    /// ```no_run
    /// // no_run: starts the Rerun viewer, a GUI program that must be installed.
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// let recorder = Recorder::spawn_viewer(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// tree.attach(&recorder);
    /// assert!(recorder.is_enabled());
    /// # Ok::<(), frame_audit::record::RecordError>(())
    /// ```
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
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::Transform;
    ///
    /// let (recorder, storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// tree.attach(&recorder);
    /// tree.set_static_transform(&Transform::builder("base_link", "laser").build()?)?;
    /// recorder.flush()?;
    /// assert_eq!(recorder.stats().written_records, 1);
    /// assert!(storage.num_msgs() > 0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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
                flush_interval: if file_path.is_some() {
                    options.file_flush_interval
                } else {
                    options.flush_interval
                },
                health_interval: Duration::from_secs(1),
                trigger: options.trigger,
                max_file_bytes: options.max_file_bytes,
                file_path,
                world_frame: options.world_frame,
                application_id: options.application_id.clone(),
                view_eye: options.view_eye,
                layout: options.layout,
                has_reference: options.nominal.is_some(),
                evidence: super::evidence_rows::EvidenceOptions::of(&options),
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
                    category: AtomicU8::new(0),
                    writer: Some(handle),
                    writer_done: Mutex::new(writer_done),
                })),
            },
            Err(error) => {
                log::error!(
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
    ///
    /// # Errors
    ///
    /// [`RecordError::SinkFailed`] when the sink reported a failure,
    /// [`RecordError::Timeout`] past the flush timeout, [`RecordError::WriterGone`] when the
    /// writer thread ended.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::Transform;
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// recorder.check(&Transform::builder("base_link", "laser").build()?);
    /// recorder.flush()?; // the check's record has reached the sink
    /// assert_eq!(recorder.stats().written_records, 1);
    /// assert!(Recorder::disabled().flush().is_ok()); // nothing to send
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn flush(&self) -> Result<(), RecordError> {
        self.ask_writer(Message::Flush)
    }

    /// Finishes the recording now: sends everything queued, writes the end of the stream
    /// (a file then reads as complete, whoever still holds a clone), and stops recording;
    /// later records are counted as dropped. What the process default's exit hook and
    /// [`super::flush_on_exit`]'s guard call; closing twice is harmless.
    ///
    /// # Errors
    ///
    /// As [`Recorder::flush`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::tree::FrameTree;
    /// use frame_audit::Transform;
    ///
    /// let path = std::env::temp_dir().join("frame-audit-close.rrd");
    /// let recorder = Recorder::to_file(&path, RecorderOptions::default())?;
    /// let tree = FrameTree::new();
    /// tree.attach(&recorder);
    /// tree.set_static_transform(&Transform::builder("base_link", "laser").build()?)?;
    /// recorder.close()?; // the file is complete, though `recorder` and `tree` live on
    /// tree.set_static_transform(&Transform::builder("base_link", "camera").build()?)?;
    /// recorder.flush()?;
    /// assert_eq!(recorder.stats().written_records, 1);
    /// assert_eq!(recorder.stats().dropped_records, 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn close(&self) -> Result<(), RecordError> {
        self.ask_writer(Message::Close)
    }

    /// Sends the writer a request and waits for its answer, up to the flush timeout.
    fn ask_writer(
        &self,
        request: fn(mpsc::SyncSender<Result<(), String>>) -> Message,
    ) -> Result<(), RecordError> {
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
        let mut message = request(reply);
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

    pub(super) fn push(inner: &Inner, mut record: Record) {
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

    pub(super) fn push_chain(inner: &Inner, chain: model::ChainRecord) {
        let category = super::category::decode(inner.category.load(Ordering::Relaxed));
        Recorder::push_chain_with_category(inner, chain, category);
    }

    pub(super) fn push_chain_with_category(
        inner: &Inner,
        mut chain: model::ChainRecord,
        category: Option<crate::evidence::FailureCategory>,
    ) {
        chain.lookup_seq = inner.lookups.fetch_add(1, Ordering::Relaxed) + 1;
        // The hops of one lookup occupy consecutive steps.
        let steps = chain.hops.len().max(1) as i64;
        chain.first_step = inner.steps.fetch_add(steps, Ordering::Relaxed) + 1;
        chain.category = category;
        Recorder::push(inner, Record::Chain(Box::new(chain)));
    }

    pub(super) fn push_insert(inner: &Inner, mut insert: model::InsertRecord) {
        insert.lookup_seq = inner.lookups.load(Ordering::Relaxed);
        insert.step = inner.steps.load(Ordering::Relaxed);
        if insert.refused.is_some() {
            insert.category = super::category::decode(inner.category.load(Ordering::Relaxed));
        }
        Recorder::push(inner, Record::Insert(Box::new(insert)));
    }
}
