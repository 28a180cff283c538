//! # frame-audit
//!
//! Find coordinate-frame bugs in robotics code: transforms typed with their frames, unit,
//! stamp and authority; the checks a careful debugger runs before retraining a model; and
//! (with the `rerun` feature) recordings of every lookup, hop by hop.
//!
//! ## Conventions, used everywhere
//!
//! - `a_from_b` maps coordinates in frame `b` into frame `a`: `p_a = a_from_b * p_b`
//!   (column vectors); `a_from_c = a_from_b * b_from_c`. A tree edge is `parent_from_child`.
//! - Lengths carry a [`LengthUnit`]; internally everything is metres.
//! - Time is [`Stamp`], `i64` nanoseconds; durations say their unit (`max_age_ns`).
//! - Angles are radians; quaternion order is in the name (`quat_xyzw`, `quat_wxyz`).
//! - Roll-pitch-yaw is ROS's: fixed axes X, Y, Z, `R = Rz(yaw) Ry(pitch) Rx(roll)`.
//!
//! ## A guide to the crate, layer by layer
//!
//! Each layer names only the ones above it in this table (`tests/layering.rs` checks it
//! from the sources, so the module graph has no cycle).
//!
//! | layer | where | what it holds |
//! |---|---|---|
//! | vocabulary | the root, [`convention`], and, at their public paths, [`check::Finding`] and a tree's answers ([`tree::LookupTime`], [`tree::LookupTrace`], [`tree::Pose`], [`tree::TreeError`]) | [`FrameId`], [`LengthUnit`], [`Stamp`]; the typed transform `a_from_b` ([`Transform`], built with [`TransformBuilder`]) and its arithmetic; REP 103, FRD, ENU, NED; the words the spine carries |
//! | the spine | [`observe`] | one [`observe::Observer`] trait for every event, one registry: a tree's attachment, the thread's scoped default, the process default |
//! | operations that report | [`Transform::compose`], [`Transform::inverse`], [`check`] | each check a function returning [`check::Finding`]s; [`check::Tolerances`] |
//! | the tree | [`tree`] | the time buffer with tf2's semantics; one traced walk behind every observed lookup form |
//! | perturbation | [`perturb`] | how much each edge's noise and a latency move a point: closed-form sensitivities, a seeded Monte Carlo run, the latency's move (below the evidence record, which keeps its result) |
//! | reasoning and inputs | [`diagnose`], [`evidence`], `spec` (feature `spec`), `bag` (features `bag`, `bag-sqlite`) | which edge and mistake explain a known point; the serde record of a case; tree files and URDF; ROS 2 bags audited offline |
//! | Rerun | `record`, then `inspect`, then `replay` (feature `rerun`) | the recorder and its one recording layout; reading recordings back; re-running a case |
//! | comparing | [`diff`] | what changed between two trees: tree files, URDFs, bags (feature `bag`), recordings (feature `rerun`) |
//! | handing the case on | [`export`] | a recorded case as a tf2/SciPy script and as a ROS 2 MCAP bag (feature `bag`) |
//!
//! A `Transform` keeps the raw 3x3 linear part and the translation exactly as given, so a
//! reflection or a scale stays detectable by the checks: a unit quaternion or an isometry
//! could never have determinant -1.
//!
//! ## Where to start
//!
//! - Audit one transform or a chain: [`check::audit_transform`], [`check::audit_chain`].
//! - Hold a robot's frames: [`tree::FrameTree`] (inserts, lookups, time travel).
//! - Record a program's frames: attach a `record::Recorder` to its tree
//!   (`tree.attach(&recorder)`), or make it the process default ([`observe::set_global`]).
//! - Name the faulty edge from one known point: [`diagnose`]; then how much each edge's
//!   uncertainty and a latency move it: [`perturb`].
//! - The command line, the file formats, the JSON contract and the measurements are in the
//!   repository's `docs/`.
//!
//! ## Features
//!
//! `default-features = false` is the core: the vocabulary, the spine, the checks, the tree,
//! diagnosis and evidence, from about 30 crates and no C compiler. `spec` adds tree files
//! and URDF; `bag` ROS 2 MCAP bags (zstd and lz4 are C libraries); `bag-sqlite` `.db3` bags
//! (bundled SQLite); `rerun` the recorder, `inspect` and `replay`. The default turns them
//! all on, as the command line does.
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
#![warn(clippy::missing_errors_doc)]

#[cfg(feature = "bag")]
pub mod bag;
pub mod check;
mod composition;
pub mod convention;
pub mod diagnose;
pub mod diff;
pub mod evidence;
pub mod export;
mod finding;
mod frame;
#[cfg(feature = "rerun")]
pub mod inspect;
pub mod observe;
pub mod perturb;
#[cfg(feature = "rerun")]
pub mod record;
#[cfg(feature = "rerun")]
pub mod replay;
#[cfg(feature = "spec")]
pub mod spec;
mod transform;
pub mod tree;
mod tree_vocab;

// Every Rust block of the README and of docs/ runs as a doctest, so none of them can rot.
#[cfg(all(doctest, feature = "rerun", feature = "spec", feature = "bag"))]
#[doc = include_str!("../README.md")]
mod readme_doctests {}

#[cfg(all(doctest, feature = "rerun", feature = "spec", feature = "bag"))]
mod docs_doctests {
    #[doc = include_str!("../docs/bag-audit.md")]
    mod bag_audit {}
    #[doc = include_str!("../docs/checks.md")]
    mod checks {}
    #[doc = include_str!("../docs/cli.md")]
    mod cli {}
    #[doc = include_str!("../docs/conventions.md")]
    mod conventions {}
    #[doc = include_str!("../docs/diagnosis.md")]
    mod diagnosis {}
    #[doc = include_str!("../docs/export.md")]
    mod export {}
    #[doc = include_str!("../docs/instrumenting.md")]
    mod instrumenting {}
    #[doc = include_str!("../docs/json.md")]
    mod json {}
    #[doc = include_str!("../docs/layout.md")]
    mod layout {}
    #[doc = include_str!("../docs/performance.md")]
    mod performance {}
    #[doc = include_str!("../docs/performance-tree.md")]
    mod performance_tree {}
    #[doc = include_str!("../docs/perturb.md")]
    mod perturb {}
    #[doc = include_str!("../docs/recordings.md")]
    mod recordings {}
    #[doc = include_str!("../docs/tf2-differences.md")]
    mod tf2_differences {}
    #[doc = include_str!("../docs/tree-file-format.md")]
    mod tree_file_format {}
    #[doc = include_str!("../docs/tree.md")]
    mod tree {}
}

// One public path per item: the vocabulary every module speaks in (frames, units, stamps,
// transforms) lives at the root, from private modules; everything else lives at its
// module's path only (`check::Finding`, `tree::FrameTree`).
pub use frame::{
    FrameError, FrameId, FrameName, FrameRef, LengthUnit, Stamp, StampError, UnknownUnit,
};
pub use transform::{Authority, Direction, EdgeLabel, Transform, TransformBuilder, TransformError};
