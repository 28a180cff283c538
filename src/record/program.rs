//! The program's own events on the recording's timelines: where it sent something, where
//! it ended up, free-form lines with a level, and findings it computed elsewhere. A
//! recording of a failed reach then shows the target, the result and the chain together.

use super::{Inner, Recorder, model};
use crate::check::Finding;
use crate::frame::{FrameError, FrameRef, Stamp};
use crate::observe::{EventLevel, ProgramEvent};

/// The Rerun text-log level of a program event's level.
fn rerun_level(level: EventLevel) -> &'static str {
    match level {
        EventLevel::Trace => rerun::TextLogLevel::TRACE,
        EventLevel::Debug => rerun::TextLogLevel::DEBUG,
        EventLevel::Info => rerun::TextLogLevel::INFO,
        EventLevel::Warn => rerun::TextLogLevel::WARN,
        EventLevel::Error => rerun::TextLogLevel::ERROR,
    }
}

impl Recorder {
    pub(super) fn push_event(
        inner: &Inner,
        level: &'static str,
        text: String,
        stamp: Option<Stamp>,
        call: Option<&'static str>,
    ) {
        let (lookup_seq, step) = Recorder::now(inner);
        let record = model::EventRecord {
            level,
            text,
            stamp: stamp.unwrap_or_default(),
            call,
            lookup_seq,
            step,
            call_seq: 0,
        };
        Recorder::push(inner, model::Record::Event(Box::new(record)));
    }

    /// Where the recording's lookup and step timelines are now: program events go next to
    /// the last lookup.
    fn now(inner: &Inner) -> (i64, i64) {
        use std::sync::atomic::Ordering;
        (
            inner.lookups.load(Ordering::Relaxed),
            inner.steps.load(Ordering::Relaxed),
        )
    }

    /// Queues a program event as its record (the one road for [`Recorder::log_target`]
    /// and the others, and for [`crate::observe::program_event`]).
    pub(super) fn push_program_event(inner: &Inner, event: &ProgramEvent<'_>) {
        let (lookup_seq, step) = Recorder::now(inner);
        let point = |kind, label: &str, frame, position_m, stamp| {
            model::Record::Point(Box::new(model::PointRecord {
                kind,
                label: label.to_owned(),
                frame,
                position_m,
                stamp,
                lookup_seq,
                step,
            }))
        };
        let record = match *event {
            ProgramEvent::Target {
                label,
                frame,
                position_m,
                stamp,
            } => {
                Recorder::saw_stamp(inner, stamp);
                point(model::PointKind::Target, label, frame, position_m, stamp)
            }
            ProgramEvent::Observed {
                label,
                frame,
                position_m,
                stamp,
            } => {
                Recorder::saw_stamp(inner, stamp);
                point(model::PointKind::Observed, label, frame, position_m, stamp)
            }
            ProgramEvent::Line { level, text, stamp } => {
                Recorder::saw_stamp(inner, stamp);
                return Recorder::push_event(
                    inner,
                    rerun_level(level),
                    text.to_owned(),
                    Some(stamp),
                    None,
                );
            }
            ProgramEvent::Findings(findings) => {
                if findings.is_empty() {
                    return;
                }
                model::Record::Findings(Box::new(model::FindingsRecord {
                    findings: findings.to_vec(),
                    lookup_seq,
                    step,
                    category: super::category::decode(
                        inner.category.load(std::sync::atomic::Ordering::Relaxed),
                    ),
                }))
            }
        };
        Recorder::push(inner, record);
    }

    fn program(&self, event: &ProgramEvent<'_>) {
        if let Some(inner) = &self.inner {
            Recorder::push_program_event(inner, event);
        }
    }

    /// Logs where the program sent something (the gripper's goal), in `frame`, metres, at
    /// `stamp`: a green labelled point in the 3D view (`program/target`).
    ///
    /// # Errors
    ///
    /// [`FrameError::EmptyName`] or [`FrameError::Whitespace`] when the frame name is
    /// refused; nothing is logged then.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::observe::EventLevel;
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::Stamp;
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let now = Stamp::from_secs_f64(2.0)?;
    /// recorder.log_target("cup", "odom", [2.4, 0.6, 0.45], now)?;
    /// recorder.log_observed("gripper", "odom", [2.4, 0.8, 0.45], now)?;
    /// recorder.log_event(EventLevel::Warn, "reach missed the cup by 0.2 m", now);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn log_target(
        &self,
        label: &str,
        frame: impl FrameRef,
        position_m: [f64; 3],
        stamp: Stamp,
    ) -> Result<(), FrameError> {
        let frame = frame.to_frame_id()?;
        self.program(&ProgramEvent::Target {
            label,
            frame,
            position_m,
            stamp,
        });
        Ok(())
    }

    /// Logs where it ended up (the gripper's measured position): a magenta labelled point
    /// (`program/observed`).
    ///
    /// # Errors
    ///
    /// [`FrameError::EmptyName`] or [`FrameError::Whitespace`] when the frame name is
    /// refused; nothing is logged then.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::record::{Recorder, RecorderOptions};
    /// use frame_audit::Stamp;
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// let now = Stamp::from_secs_f64(2.0)?;
    /// recorder.log_observed("gripper", "odom", [2.4, 0.8, 0.45], now)?;
    /// assert!(recorder.log_observed("gripper", "", [2.4, 0.8, 0.45], now).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn log_observed(
        &self,
        label: &str,
        frame: impl FrameRef,
        position_m: [f64; 3],
        stamp: Stamp,
    ) -> Result<(), FrameError> {
        let frame = frame.to_frame_id()?;
        self.program(&ProgramEvent::Observed {
            label,
            frame,
            position_m,
            stamp,
        });
        Ok(())
    }

    /// Logs a line of the program's own, with a level, in the findings log
    /// (`findings/program`); warnings and errors count as problems for
    /// [`super::RecorderOptions::trigger`].
    pub fn log_event(&self, level: EventLevel, text: impl Into<String>, stamp: Stamp) {
        if self.is_enabled() {
            let text = text.into();
            self.program(&ProgramEvent::Line {
                level,
                text: &text,
                stamp,
            });
        }
    }

    /// Logs findings computed elsewhere (a check the program ran itself, a diagnosis) as
    /// rows and lines like the recorder's own, each at its finding's stamp.
    pub fn log_findings(&self, findings: &[Finding]) {
        self.program(&ProgramEvent::Findings(findings));
    }
}
