//! Why the tree refused an insert or could not answer a lookup. Every variant names the
//! frames, the edge and the numbers, and says what to do.

use thiserror::Error;

use super::Pose;
use crate::finding::Finding;
use crate::frame::{FrameError, FrameId, LengthUnit, Stamp};

/// Which side of the buffered range a lookup fell on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Before the oldest sample.
    Past,
    /// After the newest sample.
    Future,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Side::Past => "into the past",
            Side::Future => "into the future",
        })
    }
}

fn suggestion_text(suggestions: &[String]) -> String {
    if suggestions.is_empty() {
        String::new()
    } else {
        format!(" Did you mean {}?", suggestions.join(", "))
    }
}

/// A refused insert or a failed lookup.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TreeError {
    /// A frame name was refused (empty).
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// A lookup names a frame the tree has never seen.
    #[error("frame \"{frame}\" does not exist in the tree.{}", suggestion_text(.suggestions))]
    UnknownFrame {
        /// The name that was asked for.
        frame: String,
        /// Known frames with similar names, closest first.
        suggestions: Vec<String>,
    },
    /// The two frames are in different trees.
    #[error(
        "no path from \"{source_frame}\" to \"{target}\": \"{source_frame}\" belongs to the tree rooted at \
         \"{source_root}\" and \"{target}\" to the tree rooted at \"{target_root}\". Publish an \
         edge that connects the two trees"
    )]
    NoPath {
        /// The lookup's target frame.
        target: FrameId,
        /// The lookup's source frame.
        source_frame: FrameId,
        /// Root of the target's tree.
        target_root: FrameId,
        /// Root of the source's tree.
        source_root: FrameId,
    },
    /// The time asked for is outside the samples an edge holds.
    #[error(
        "lookup at {requested} would extrapolate {side} on edge {parent} -> {child}: it holds \
         samples from {oldest} to {newest}{}",
        match side { Side::Past => ". Ask for a later time, or keep a longer cache window", Side::Future => ". Ask for an earlier time, or wait for the edge's publisher" }
    )]
    Extrapolation {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// Past or future.
        side: Side,
        /// The time asked for.
        requested: Stamp,
        /// Oldest sample held.
        oldest: Stamp,
        /// Newest sample held.
        newest: Stamp,
    },
    /// An edge exists (for example, from an edge handle) but holds no sample yet.
    #[error("edge {parent} -> {child} has no data yet")]
    NoData {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
    },
    /// A waiting lookup ran out of time.
    #[error("gave up after {waited_ns} ns: {last}")]
    Timeout {
        /// How long it waited.
        waited_ns: i64,
        /// The error of the last attempt.
        last: Box<TreeError>,
    },
    /// An edge from a frame to itself.
    #[error("edge {frame} -> {frame} maps a frame to itself; a frame cannot be its own parent")]
    SelfParent {
        /// The frame named twice.
        frame: FrameId,
    },
    /// NaN or infinity in a sample.
    #[error("sample for edge {parent} -> {child} at {stamp} has a non-finite {field}: {values:?}")]
    NonFinite {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The sample's stamp.
        stamp: Stamp,
        /// `"rotation"` or `"translation"`.
        field: &'static str,
        /// The values given.
        values: Vec<f64>,
    },
    /// A quaternion whose squared norm is off by more than tf2's tolerance (0.01).
    #[error(
        "sample for edge {parent} -> {child} at {stamp} has a quaternion of norm {norm:.6} \
         (|norm^2 - 1| = {:.4} > 0.01); tf2 refuses it too. Normalise at the source, and check \
         the component order",
        (norm * norm - 1.0).abs()
    )]
    DenormalizedQuaternion {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The sample's stamp.
        stamp: Stamp,
        /// The quaternion's norm.
        norm: f64,
    },
    /// The linear part is not a rotation (tree edges are rigid).
    #[error("edge {parent} -> {child} is not rigid: {finding}")]
    NotRigid {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The check's finding (determinant or orthonormality).
        finding: Box<Finding>,
    },
    /// The edge would close a cycle.
    #[error(
        "edge {parent} -> {child} would close a cycle: {} is already an ancestor of {parent}",
        cycle_text(.path)
    )]
    Cycle {
        /// Parent of the refused edge.
        parent: FrameId,
        /// Child of the refused edge.
        child: FrameId,
        /// The existing path from `child` down to `parent`.
        path: Vec<FrameId>,
    },
    /// A second sample at a stamp the edge already holds (the first stays, as in tf2).
    #[error(
        "edge {parent} -> {child} already holds a sample at {stamp}; kept {kept:?}, refused {refused:?}. \
         Two publishers for one edge, or a publisher that repeats its stamp?"
    )]
    RepeatedStamp {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The repeated stamp.
        stamp: Stamp,
        /// The value that stays.
        kept: Box<Pose>,
        /// The value that was refused.
        refused: Box<Pose>,
    },
    /// Older than the edge's newest sample minus the cache window (tf2's TF_OLD_DATA).
    #[error(
        "sample for edge {parent} -> {child} at {stamp} is older than the cache window allows \
         (newest {newest}, window {window_ns} ns)"
    )]
    OutsideWindow {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The refused stamp.
        stamp: Stamp,
        /// The edge's newest stamp.
        newest: Stamp,
        /// The window, in nanoseconds.
        window_ns: i64,
    },
    /// The child already has another parent.
    #[error(
        "frame {child} already has parent {current_parent}; refusing {new_parent} -> {child}. \
         Two publishers disagree about the tree, or call reparent() to move {child} on purpose"
    )]
    Reparent {
        /// The child frame.
        child: FrameId,
        /// Its parent now.
        current_parent: FrameId,
        /// The parent the insert asked for.
        new_parent: FrameId,
    },
    /// A static edge given a dynamic sample or the reverse.
    #[error(
        "edge {parent} -> {child} is {}; refusing a {} sample. An edge is either static or dynamic",
        if *.edge_is_static { "static" } else { "dynamic" },
        if *.edge_is_static { "dynamic" } else { "static" }
    )]
    StaticDynamicConflict {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// Whether the existing edge is static.
        edge_is_static: bool,
    },
    /// A sample declared in another unit than its edge.
    #[error(
        "edge {parent} -> {child} is declared in {edge_unit}; refusing a sample in {given_unit}. \
         A unit belongs to the edge"
    )]
    UnitConflict {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The edge's unit.
        edge_unit: LengthUnit,
        /// The unit given.
        given_unit: LengthUnit,
    },
    /// A translation beyond [`crate::tree::MAX_TRANSLATION_M`] (0.1 light-year): refused
    /// so that no lookup through stored edges can overflow to infinity.
    #[error(
        "sample for edge {parent} -> {child} at {stamp} has translation {translation_m:?} m, \
         beyond the {limit_m:e} m a tree edge may hold (a unit mix-up or an uninitialised \
         value?)"
    )]
    TranslationTooLarge {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The sample's stamp.
        stamp: Stamp,
        /// The translation, in metres.
        translation_m: [f64; 3],
        /// The largest component allowed, in metres.
        limit_m: f64,
    },
    /// The tree's configuration cannot hold data ([`crate::tree::TreeConfig::validate`]).
    #[error("tree configuration {field} = {value} is invalid: {reason}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// Why it cannot work.
        reason: &'static str,
    },
    /// An edge handle from another tree, or for an edge that was since reparented.
    #[error("edge handle for {parent} -> {child} is not valid for this tree (stale or foreign)")]
    InvalidHandle {
        /// Parent named by the handle.
        parent: FrameId,
        /// Child named by the handle.
        child: FrameId,
    },
}

fn cycle_text(path: &[FrameId]) -> String {
    path.iter()
        .map(|f| f.as_str())
        .collect::<Vec<_>>()
        .join(" -> ")
}

impl TreeError {
    /// Whether waiting for more data could make the same lookup succeed.
    pub fn may_resolve_with_more_data(&self) -> bool {
        matches!(
            self,
            TreeError::UnknownFrame { .. }
                | TreeError::NoPath { .. }
                | TreeError::NoData { .. }
                | TreeError::Extrapolation {
                    side: Side::Future,
                    ..
                }
        )
    }
}
