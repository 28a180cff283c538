//! [`RecorderOptions`]: how a recorder audits and writes.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

#[cfg(doc)]
use super::Recorder;
use super::{RecordingLayout, Trigger, ViewEye};
use crate::check::Tolerances;
use crate::frame::FrameId;
use crate::tree::FrameTree;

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
    /// How often buffered rows are sent to a viewer or another stream (default 100 ms, and
    /// Rerun's batcher matches).
    pub flush_interval: Duration,
    /// How often buffered rows are sent to a file ([`Recorder::to_file`], default 1 s): each
    /// send costs about 1 kB per table however few rows it holds, so sending a file ten
    /// times less often makes a long recording about a third smaller. A flush
    /// ([`Recorder::flush`], the last clone going) sends at once either way.
    pub file_flush_interval: Duration,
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
    /// The layout the recording opens on (default: lookups).
    pub layout: RecordingLayout,
    /// The Rerun application id.
    pub application_id: String,
    /// Also write the evidence record as one standalone JSON file here, at each flush and
    /// when the last clone goes (every recording holds it as rows either way). The writer
    /// keeps the evidence rows in memory for it (about 0.7 kB per 5-edge lookup), so for a
    /// long run prefer the rows in the recording ([`crate::inspect::read_evidence`]).
    pub evidence_json: Option<PathBuf>,
    /// The random seed the run used, if any, for the evidence record.
    pub seed: Option<u64>,
}

impl Default for RecorderOptions {
    fn default() -> Self {
        RecorderOptions {
            tolerances: Tolerances::default(),
            probe_m: [0.5, 0.4, 1.0],
            nominal: None,
            queue_capacity: 16_384,
            flush_interval: Duration::from_millis(100),
            file_flush_interval: Duration::from_secs(1),
            flush_timeout: Duration::from_secs(30),
            trigger: None,
            max_file_bytes: None,
            world_frame: None,
            view_eye: None,
            layout: RecordingLayout::Lookups,
            application_id: "frame_audit".to_owned(),
            evidence_json: None,
            seed: None,
        }
    }
}
