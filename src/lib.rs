//! # frame-audit
//!
//! Find coordinate-frame bugs in robotics code: transforms typed with their frames, unit,
//! stamp and authority; the checks a careful debugger runs before retraining a model; and
//! (with the `rerun` feature) recordings of every lookup, hop by hop.
//!
//! Conventions, used everywhere:
//! - `a_from_b` maps coordinates in frame `b` into frame `a`: `p_a = a_from_b * p_b`
//!   (column vectors); `a_from_c = a_from_b * b_from_c`. A tree edge is `parent_from_child`.
//! - Lengths carry a [`LengthUnit`]; internally everything is metres.
//! - Time is [`Stamp`], `i64` nanoseconds; durations say their unit (`max_age_ns`).
//! - Angles are radians; quaternion order is in the name (`quat_xyzw`, `quat_wxyz`).
//! - Roll-pitch-yaw is ROS's: fixed axes X, Y, Z, `R = Rz(yaw) Ry(pitch) Rx(roll)`.
//!
//! When a check says a point lands in the wrong place, [`diagnose`] names the edge and
//! the mistake (inverted, a unit mix-up, optical read as body, a stale sample, ...) from
//! one known point; its module docs are the guide.
//!
//! ```
//! use frame_audit::{check, LengthUnit, Transform};
//!
//! // A camera mount whose translation was typed in millimetres but declared as metres.
//! let base_from_camera = Transform::builder("base_link", "camera_link")
//!     .translation([120.75, 0.0, 310.0], LengthUnit::Meter)
//!     .build()?;
//! let findings = check::audit_transform(&base_from_camera, &check::Tolerances::default());
//! assert_eq!(findings[0].check, check::CheckKind::UnitPlausibility);
//! println!("{}", findings[0]);
//! # Ok::<(), frame_audit::TransformError>(())
//! ```
#![deny(missing_docs)]

pub mod bag;
pub mod check;
pub mod convention;
#[cfg(feature = "rerun")]
pub mod demo;
pub mod diagnose;
pub mod evidence;
pub mod frame;
#[cfg(feature = "rerun")]
pub mod inspect;
pub mod observe;
#[cfg(feature = "rerun")]
pub mod record;
#[cfg(feature = "rerun")]
pub mod replay;
pub mod spec;
pub mod transform;
pub mod tree;

// Every Rust block of the README runs as a doctest, so the README cannot rot.
#[cfg(all(doctest, feature = "rerun"))]
#[doc = include_str!("../README.md")]
mod readme_doctests {}

pub use check::{CheckKind, Finding, Severity, Tolerances};
pub use frame::{FrameError, FrameId, FrameRef, LengthUnit, Stamp};
pub use transform::{Authority, Direction, EdgeLabel, Transform, TransformBuilder, TransformError};
