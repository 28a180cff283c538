//! The process-wide recorder and the scoped default: how code deep in the stack records
//! into the application's recording without being handed a recorder.

use std::sync::{Arc, OnceLock};

use super::{ENV_RRD, RecordError, Recorder, RecorderOptions};
use crate::{observe, tree};

static GLOBAL: OnceLock<Recorder> = OnceLock::new();

/// Makes `recorder` the default for every tree with nothing attached, and for
/// compositions and check functions anywhere in the process.
fn install(recorder: &Recorder) {
    if recorder.is_enabled() {
        observe::set_global(Arc::new(recorder.clone()));
        tree::observer::set_global(Arc::new(recorder.clone()));
    }
}

/// Installs `recorder` as the process-wide recorder, once, at the start of `main`: from
/// then on every [`crate::tree::FrameTree`] with nothing attached, every
/// [`crate::Transform::compose`] and [`crate::Transform::inverse`], and every free check
/// function records into it, and [`global`] returns it. Threads inside [`with_default`]
/// record to their scoped recorder instead.
///
/// # Errors
///
/// [`RecordError::GlobalAlreadySet`] when a global recorder is already in place (an earlier
/// call, or a first use of [`global`], which opens the one of [`ENV_RRD`]).
///
/// # Examples
///
/// ```no_run
/// use frame_audit::record::{self, Recorder, RecorderOptions};
///
/// fn main() -> Result<(), Box<dyn std::error::Error>> {
///     record::set_global(Recorder::to_file("audit.rrd", RecorderOptions::default())?)?;
///     let _flush = record::flush_on_exit();
///     // ... the program, unchanged: its trees, compositions and checks are recorded.
///     Ok(())
/// }
/// ```
pub fn set_global(recorder: Recorder) -> Result<(), RecordError> {
    let mut installed = false;
    GLOBAL.get_or_init(|| {
        installed = true;
        recorder.clone()
    });
    if !installed {
        return Err(RecordError::GlobalAlreadySet);
    }
    install(&recorder);
    Ok(())
}

/// Runs `f` with `recorder` as this thread's default (it wins over [`set_global`]'s):
/// trees with nothing attached, compositions and checks called inside `f` record into it.
/// The previous default is back afterwards, even if `f` panics.
///
/// # Examples
///
/// ```
/// use frame_audit::record::{self, Recorder, RecorderOptions};
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::Transform;
///
/// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
/// let tree = FrameTree::new(); // made by a library that knows nothing of the recorder
/// record::with_default(&recorder, || -> Result<(), Box<dyn std::error::Error>> {
///     tree.set_static_transform(&Transform::builder("base_link", "laser").build()?)?;
///     tree.lookup("base_link", "laser", LookupTime::Latest)?;
///     Ok(())
/// })?;
/// recorder.flush()?;
/// assert_eq!(recorder.stats().written_records, 2); // the insert and the lookup
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn with_default<R>(recorder: &Recorder, f: impl FnOnce() -> R) -> R {
    if !recorder.is_enabled() {
        return f();
    }
    let as_observer = Arc::new(recorder.clone());
    let as_tree_observer = Arc::new(recorder.clone());
    observe::with_default(as_observer, || {
        tree::observer::with_default(as_tree_observer, f)
    })
}

/// The process-wide recorder, for code that wants to be auditable without passing a
/// recorder around: the one given to [`set_global`], else one that records to the path in
/// [`ENV_RRD`] (`FRAME_AUDIT_RRD=audit.rrd`), opened on first use and then installed as
/// the default like [`set_global`]'s. It is disabled when the variable is unset or empty,
/// or when Rerun's own `RERUN=off` is set (which wins: no file is created); a path that
/// cannot be opened is reported once on stderr and leaves recording off. Hold
/// [`flush_on_exit`]'s guard in `main` so the end of the run is written; without it the
/// recording is still flushed every 100 ms.
pub fn global() -> &'static Recorder {
    GLOBAL.get_or_init(|| {
        let recorder = match std::env::var(ENV_RRD) {
            Ok(path) if !path.trim().is_empty() => {
                match Recorder::to_file(path.trim(), RecorderOptions::default()) {
                    Ok(recorder) => recorder,
                    Err(error) => {
                        eprintln!("frame-audit: {ENV_RRD} is set but recording is off: {error}");
                        Recorder::disabled()
                    }
                }
            }
            _ => Recorder::disabled(),
        };
        install(&recorder);
        recorder
    })
}

/// Flushes the [`global`] recorder when dropped.
#[derive(Debug)]
#[must_use = "hold the guard until the end of main"]
pub struct FlushGuard {
    _private: (),
}

impl Drop for FlushGuard {
    fn drop(&mut self) {
        if let Err(error) = global().flush() {
            eprintln!("frame-audit: final flush of the recording failed: {error}");
        }
    }
}

/// Opens the [`global`] recorder from the environment now (unless [`set_global`] set
/// one), and returns a guard that flushes it when `main` returns.
pub fn flush_on_exit() -> FlushGuard {
    let _ = global();
    FlushGuard { _private: () }
}
