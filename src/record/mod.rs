//! Recording: every lookup, insert, composition and check result logged to a Rerun
//! recording, hop by hop, with each edge's parent, child, unit, stamp and order.
//!
//! [`Recorder`] is a facade in the spirit of `tracing`: cheap to clone, and
//! [`Recorder::disabled`] costs one branch per call, allocates nothing and runs no checks.
//! A recorder is an [`crate::observe::Observer`]. Instrument code by attaching it to its
//! tree once ([`FrameTree::attach`]): the tree's own calls are recorded from then on. Code
//! that never sees the recorder records into it through the spine's defaults,
//! [`crate::observe::set_global`] or [`crate::observe::with_default`] (trees with nothing
//! attached, [`Transform::compose`], [`Transform::inverse`], the free check functions). The
//! explicit calls remain: `recorder.lookup(&tree, ..)` (the same observed lookup),
//! [`Recorder::audit_chain`], [`Recorder::compose`], [`Recorder::check`].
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

#[cfg(feature = "bag")]
mod bag;
mod category;
mod diagnosis;
mod error;
mod evidence_rows;
mod global;
pub(crate) mod layout;
mod model;
mod observer;
mod options;
mod perturbation;
mod program;
mod recorder;
pub(crate) mod replayed;
mod rows;
mod stats;
mod wrappers;
mod writer;

#[cfg(doc)]
use crate::{transform::Transform, tree::FrameTree};
use recorder::Inner;

#[cfg(feature = "bag")]
pub use bag::{BagRecordingError, record_bag};
pub use diagnosis::{diagnosis_blueprint, log_diagnosis, log_diagnosis_rows};
pub use error::RecordError;
pub use global::{FlushGuard, flush_on_exit, global};
pub use layout::{
    RecordingLayout, TIMELINE_BAG_LOG_TIME, TIMELINE_LOOKUP, TIMELINE_STAMP, TIMELINE_STEP,
    ViewEye, blueprint,
};
pub use options::RecorderOptions;
pub use recorder::Recorder;
pub use stats::RecorderStats;
pub use writer::Trigger;

/// The environment variable that points the global recorder at an `.rrd` path.
pub const ENV_RRD: &str = "FRAME_AUDIT_RRD";
