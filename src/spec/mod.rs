//! The tree file format (version 1, YAML or JSON) and URDF input: a robot's frames
//! described in a file, read with errors that name the file, line and column, and
//! turned into a [`FrameTree`](crate::tree::FrameTree).
//!
//! ```yaml
//! schema_version: 1
//! frames:
//!   - {name: camera_optical_frame, convention: optical}
//! edges:
//!   - parent: base_link
//!     child: camera_link
//!     static: true
//!     unit: mm
//!     rpy: [0.0, 0.35, 0.05]
//!     translation: [120.75, 0.0, 310.0]
//!   - parent: odom
//!     child: base_link
//!     samples:
//!       - {stamp_ns: 1000000000, quat_xyzw: [0, 0, 0, 1], translation: [0.5, 0, 0]}
//!       - {stamp: 1.1, rpy_deg: [0, 0, 5], translation: [0.55, 0, 0]}
//! ```
//!
//! Every edge keeps the rotation in the form it was written ([`Rotation`]) and its
//! `composed_from` provenance, so a diagnosis can ask how the numbers were written (a
//! quaternion in which order, angles in which unit), not only what they are.

mod angles;
mod conventions;
mod error;
mod format;
mod joints;
mod load;
mod raw;
mod read;
pub mod urdf;
mod write;

pub use angles::degrees_as_radians_findings;
pub use conventions::{FileFinding, declared_convention_findings};
pub use error::{Position, SpecError};
pub use format::{
    Convention, EdgeEntry, FrameEntry, PoseEntry, Rotation, SCHEMA_VERSION, SampleEntry, StampForm,
    TreeFile, Uncertainty,
};
pub use joints::{JointValues, read_joint_values};
pub use load::{config_for, from_tree, to_tree, to_tree_lenient};
pub use read::{FileFormat, read_path, read_path_as, read_str};
pub use write::to_string;
