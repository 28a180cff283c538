//! The process-wide recorder: the one [`crate::observe::set_global`] installed, or the one
//! [`ENV_RRD`] names, for code that wants to be auditable without passing a recorder
//! around.

use std::sync::OnceLock;

use super::{ENV_RRD, Recorder, RecorderOptions};
use crate::observe;

/// The process-wide recorder: the recorder given to [`crate::observe::set_global`], else
/// one that records to the path in [`ENV_RRD`] (`FRAME_AUDIT_RRD=audit.rrd`), opened on
/// first use and then installed as the process default. It is disabled when the variable
/// is unset or empty, or when Rerun's own `RERUN=off` is set (which wins: no file is
/// created); a path that cannot be opened is logged once and leaves recording off. Either
/// way the file is finished when the process exits (and earlier, when
/// [`flush_on_exit`]'s guard is dropped).
///
/// # Examples
///
/// ```
/// // Without FRAME_AUDIT_RRD and without a process default, recording is off.
/// let recorder = frame_audit::record::global();
/// assert_eq!(recorder.is_enabled(), std::env::var_os("FRAME_AUDIT_RRD").is_some());
/// ```
pub fn global() -> &'static Recorder {
    static FROM_ENV: OnceLock<Recorder> = OnceLock::new();
    if let Some(installed) = observe::global_as::<Recorder>() {
        return installed;
    }
    let opened = FROM_ENV.get_or_init(|| {
        let recorder = match std::env::var(ENV_RRD) {
            Ok(path) if !path.trim().is_empty() => {
                match Recorder::to_file(path.trim(), RecorderOptions::default()) {
                    Ok(recorder) => recorder,
                    Err(error) => {
                        log::error!("frame-audit: {ENV_RRD} is set but recording is off: {error}");
                        Recorder::disabled()
                    }
                }
            }
            _ => Recorder::disabled(),
        };
        if recorder.is_enabled() && observe::set_global(&recorder).is_err() {
            log::warn!(
                "frame-audit: {ENV_RRD} is set but another process default is in place; \
                 {ENV_RRD} records only what is given to it directly"
            );
        }
        recorder
    });
    // The process default may be the one just installed: return the installed clone, so
    // there is one recorder either way.
    observe::global_as::<Recorder>().unwrap_or(opened)
}

/// Finishes the process default when dropped ([`flush_on_exit`]).
#[derive(Debug)]
#[must_use = "hold the guard until the end of main"]
pub struct FlushGuard {
    _private: (),
}

impl Drop for FlushGuard {
    fn drop(&mut self) {
        observe::finish_global();
    }
}

/// Opens the [`global`] recorder from the environment now (unless a process default is
/// set), and returns a guard that finishes the process default's recording when `main`
/// returns. The process exit finishes it as well; the guard makes the moment explicit
/// (before other statics' teardown, and in programs that leave through
/// `std::process::exit` after dropping it).
///
/// # Examples
///
/// ```no_run
/// use frame_audit::observe;
/// use frame_audit::record::{self, Recorder, RecorderOptions};
///
/// fn main() -> Result<(), Box<dyn std::error::Error>> {
///     observe::set_global(&Recorder::to_file("audit.rrd", RecorderOptions::default())?)?;
///     let _finish = record::flush_on_exit();
///     // ... the program, unchanged: its trees, compositions and checks are recorded.
///     Ok(())
/// }
/// ```
pub fn flush_on_exit() -> FlushGuard {
    let _ = global();
    FlushGuard { _private: () }
}
