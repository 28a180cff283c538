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
//! The root holds the vocabulary every module speaks in: frame names ([`FrameId`]), length
//! units ([`LengthUnit`]), stamps ([`Stamp`]) and the stamped, typed transform `a_from_b`
//! ([`Transform`], built with [`TransformBuilder`]). A `Transform` keeps the raw 3x3 linear
//! part and the translation exactly as given, so a reflection or a scale stays detectable by
//! the checks: a unit quaternion or an isometry could never have determinant -1. Everything
//! else has one path, in its module: [`check`], [`tree`], [`spec`], [`diagnose`], ...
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
mod frame;
#[cfg(feature = "rerun")]
pub mod inspect;
pub mod observe;
#[cfg(feature = "rerun")]
pub mod record;
#[cfg(feature = "rerun")]
pub mod replay;
pub mod spec;
mod transform;
pub mod tree;

// Every Rust block of the README runs as a doctest, so the README cannot rot.
#[cfg(all(doctest, feature = "rerun"))]
#[doc = include_str!("../README.md")]
mod readme_doctests {}

// One public path per item: the vocabulary every module speaks in (frames, units, stamps,
// transforms) lives at the root, from private modules; everything else lives at its
// module's path only (`check::Finding`, `tree::FrameTree`).
pub use frame::{
    FrameError, FrameId, FrameName, FrameRef, LengthUnit, Stamp, StampError, UnknownUnit,
};
pub use transform::{Authority, Direction, EdgeLabel, Transform, TransformBuilder, TransformError};
