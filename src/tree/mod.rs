//! A time-buffered frame tree with ROS tf2 semantics, where every edge is typed: parent,
//! child, length unit, authority, static or dynamic, and its samples' stamps.
//!
//! ```
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::{LengthUnit, Stamp, Transform};
//!
//! let tree = FrameTree::new();
//! tree.set_static_transform(
//!     &Transform::builder("base_link", "camera_link")
//!         .translation([120.0, 0.0, 300.0], LengthUnit::Millimeter)
//!         .authority("robot.urdf")
//!         .build()?,
//! )?;
//! for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
//!     tree.set_transform(
//!         &Transform::builder("odom", "base_link")
//!             .translation_m([x, 0.0, 0.0])
//!             .stamp(Stamp::from_secs_f64(t_s)?)
//!             .authority("wheel_odometry")
//!             .build()?,
//!     )?;
//! }
//! let odom_from_camera = tree.lookup("odom", "camera_link", Stamp::from_secs_f64(1.5)?)?;
//! let p = odom_from_camera.apply_point([0.0; 3]);
//! assert!((p[0] - 0.62).abs() < 1e-12 && (p[2] - 0.3).abs() < 1e-12);
//! assert_eq!(tree.latest_common_time("odom", "camera_link")?, Stamp::from_secs_f64(2.0)?);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Policies where frame-audit deliberately differs from tf2 are listed in the README and
//! on [`FrameTree`].

mod attach;
mod buffer;
mod clear;
mod config;
pub mod export;
mod frame_tree;
mod handle;
mod insert;
mod lookup;
mod names;
mod observed;
mod storage;
mod summary;
mod validate;
mod waiters;
mod walk;

pub(crate) use storage::Inner;

pub use config::TreeConfig;
// The words the tree answers in live below the observation spine (`crate::tree_vocab`);
// this is their one public path.
pub use crate::tree_vocab::{
    Hop, HopDirection, HopSamples, LookupTime, LookupTrace, Pose, Side, TreeError, slerp,
};
pub use frame_tree::FrameTree;
pub use handle::{BatchReport, EdgeHandle, EdgeSample, EdgeSpec};
pub use summary::{EdgeSummary, TEXT_TREE_DRAWN_LEVELS};
pub use validate::MAX_TRANSLATION_M;

const NONE: u32 = u32::MAX;
