//! Export: the case of an evidence record handed to other tools, so the same point can be
//! seen to come out of them (the checklist's last step: run the same transform through
//! ROS 2 tf2 or SciPy's `Rotation`, compare one point and one direction vector, then
//! replay the case through tf2 and a visualizer).
//!
//! - [`tf2_script`]: a self-contained Python 3 script that loads the exact recorded edge
//!   samples (bit for bit) into tf2's `BufferCore` and into SciPy `Rotation`
//!   compositions, asks each recorded lookup (time travel too), and prints one point and
//!   one direction vector from tf2, SciPy and frame-audit side by side; it exits 0 when
//!   all three agree to [`AGREEMENT_TOLERANCE`], 1 otherwise, naming the lookup and the
//!   numbers.
//! - `write_mcap` (feature `bag`): the same edges as `/tf` and `/tf_static` messages of a
//!   ROS 2 MCAP bag, for `ros2 bag play` with RViz or Foxglove.
//!
//! Only tree lookups with an answer are exported ([`Case::of`]); the caller's own
//! compositions and checks, and lookups that failed, are listed in
//! [`Case::not_exported`] with the reason.
//!
//! ```
//! use frame_audit::check::Tolerances;
//! use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
//! use frame_audit::export::{Case, tf2_script};
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::Transform;
//!
//! let tree = FrameTree::new();
//! tree.set_static_transform(
//!     &Transform::builder("base_link", "lidar").translation_m([0.2, 0.0, 0.4]).build()?,
//! )?;
//! let trace = tree.lookup_traced("base_link", "lidar", LookupTime::Latest)?;
//! let mut record = EvidenceRecord::new(Tolerances::default(), [1.0, 0.0, 0.0]);
//! record.lookups.push(LookupEvidence::from_trace(&trace, QueryTime::Latest, [1.0, 0.0, 0.0], &[]));
//!
//! let case = Case::of(&record)?;
//! let script = tf2_script(&case, "the lidar mount");
//! assert!(script.contains("\"target\": \"base_link\", \"source\": \"lidar\""));
//! assert!(script.contains("(0.2, 0.0, 0.4,)"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod case;
mod error;
#[cfg(feature = "bag")]
mod mcap_case;
mod python_literal;
mod tf2_script;
#[cfg(feature = "bag")]
mod tf_message;

pub use case::{Case, ExportedLookup, NotExported};
pub use error::ExportError;
#[cfg(feature = "bag")]
pub use mcap_case::{McapSummary, write_mcap};
pub use tf2_script::{AGREEMENT_TOLERANCE, tf2_script, write_tf2_script};
