//! The events an [`super::Observer`] hears: a tree's inserts, lookups and clears, and the
//! program's own events.

use std::time::Duration;

use crate::finding::Finding;
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::{Authority, Transform};
use crate::tree_vocab::{LookupTime, LookupTrace, TreeError};

/// Which tree an event came from ([`crate::tree::FrameTree::id`]): unique in the process.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TreeId(pub(crate) u64);

/// Which call inserted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum InsertForm {
    /// [`crate::tree::FrameTree::set_transform`].
    SetTransform,
    /// [`crate::tree::FrameTree::set_static_transform`].
    SetStaticTransform,
    /// [`crate::tree::FrameTree::insert`] through an edge handle.
    Insert,
    /// One sample of [`crate::tree::FrameTree::insert_batch`].
    InsertBatch,
    /// [`crate::tree::FrameTree::reparent`].
    Reparent,
}

impl InsertForm {
    /// The method's name, as recordings show it.
    pub fn name(self) -> &'static str {
        match self {
            InsertForm::SetTransform => "set_transform",
            InsertForm::SetStaticTransform => "set_static_transform",
            InsertForm::Insert => "insert",
            InsertForm::InsertBatch => "insert_batch",
            InsertForm::Reparent => "reparent",
        }
    }
}

/// One insert: the edge, the sample as given, and whether it was stored.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct InsertEvent<'a> {
    /// The tree inserted into.
    pub tree: TreeId,
    /// Which call.
    pub form: InsertForm,
    /// The edge's parent frame.
    pub parent: FrameId,
    /// The edge's child frame.
    pub child: FrameId,
    /// The sample's stamp.
    pub stamp: Stamp,
    /// The unit the translation is given in.
    pub unit: LengthUnit,
    /// Whether the edge is static.
    pub is_static: bool,
    /// Who published it, when known.
    pub authority: Option<&'a Authority>,
    /// `parent_from_child` as given: the rotation `[x, y, z, w]` (the identity when the
    /// linear part is no rotation, which the outcome then says) ...
    pub rotation_xyzw: [f64; 4],
    /// ... and the translation, in `unit`.
    pub translation: [f64; 3],
    /// The transform, for the forms that take one.
    pub transform: Option<&'a Transform>,
    /// Stored, or refused with the reason.
    pub outcome: Result<(), &'a TreeError>,
}

impl<'a> InsertEvent<'a> {
    /// The event of an insert that took a transform.
    pub(crate) fn of_transform(
        tree: TreeId,
        form: InsertForm,
        t: &'a Transform,
        is_static: bool,
        outcome: Result<(), &'a TreeError>,
    ) -> InsertEvent<'a> {
        InsertEvent {
            tree,
            form,
            parent: t.into_frame(),
            child: t.from_frame(),
            stamp: t.stamp(),
            unit: t.unit(),
            is_static,
            authority: t.authority(),
            rotation_xyzw: t.quat_xyzw().unwrap_or([0.0, 0.0, 0.0, 1.0]),
            translation: t.translation_given(),
            transform: Some(t),
            outcome,
        }
    }

    /// The translation in metres.
    pub fn translation_m(&self) -> [f64; 3] {
        self.translation.map(|v| self.unit.to_meters(v))
    }
}

/// Which call looked up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum LookupForm {
    /// [`crate::tree::FrameTree::lookup`].
    Lookup,
    /// [`crate::tree::FrameTree::lookup_pose`].
    LookupPose,
    /// [`crate::tree::FrameTree::lookup_traced`].
    LookupTraced,
    /// [`crate::tree::FrameTree::lookup_at_times`] (time travel).
    LookupAtTimes,
    /// [`crate::tree::FrameTree::lookup_wait`].
    LookupWait,
    /// [`crate::tree::FrameTree::can_transform`].
    CanTransform,
}

impl LookupForm {
    /// The method's name, as recordings show it.
    pub fn name(self) -> &'static str {
        match self {
            LookupForm::Lookup => "lookup",
            LookupForm::LookupPose => "lookup_pose",
            LookupForm::LookupTraced => "lookup_traced",
            LookupForm::LookupAtTimes => "lookup_at_times",
            LookupForm::LookupWait => "lookup_wait",
            LookupForm::CanTransform => "can_transform",
        }
    }
}

/// The second half of a time-travel lookup: `fixed_from_source` evaluated at
/// `source_time`, then `target_from_fixed` at the event's `at`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimeTravel {
    /// When the source side was evaluated.
    pub source_time: LookupTime,
    /// The frame that does not move.
    pub fixed: FrameId,
}

/// One lookup: what was asked, and the chain that answered it or why it failed.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct LookupEvent<'a> {
    /// The tree asked.
    pub tree: TreeId,
    /// Which call.
    pub form: LookupForm,
    /// The frame the answer maps into.
    pub target: FrameId,
    /// The frame the answer maps from.
    pub source: FrameId,
    /// When (the target side's time for time travel).
    pub at: LookupTime,
    /// For [`LookupForm::LookupAtTimes`]: the source side's time and the fixed frame.
    pub time_travel: Option<TimeTravel>,
    /// The chain hop by hop (for time travel, the source side's hops then the target
    /// side's) and the answer the caller got (`trace.transform`), or the error. For
    /// [`LookupForm::CanTransform`] an error is the reason the answer was `false`.
    pub outcome: Result<&'a LookupTrace, &'a TreeError>,
    /// For [`LookupForm::LookupWait`]: how long the call took, waiting included.
    pub waited: Option<Duration>,
    /// The time the data the answer is for was stamped, when the caller said
    /// (`Recorder::lookup_latest_for`): a latest-time answer's stamps are checked against
    /// it.
    pub data_time: Option<Stamp>,
}

/// What [`crate::tree::FrameTree::clear`] dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct ClearEvent {
    /// The tree cleared.
    pub tree: TreeId,
    /// Dynamic edges emptied.
    pub dynamic_edges: usize,
    /// Samples dropped.
    pub dropped_samples: usize,
    /// Static edges kept.
    pub static_edges: usize,
}

/// The level of a program event, as a text log shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EventLevel {
    /// Fine-grained tracing.
    Trace,
    /// Debugging detail.
    Debug,
    /// Something the program did.
    Info,
    /// Something that looks wrong.
    Warn,
    /// Something that went wrong.
    Error,
}

/// An event of the program's own: where it sent something, where it ended up, a line of
/// text, or findings it computed elsewhere.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum ProgramEvent<'a> {
    /// Where the program sent something (the gripper's goal), in `frame`, metres.
    Target {
        /// What it is.
        label: &'a str,
        /// The frame the position is in.
        frame: FrameId,
        /// The position, metres.
        position_m: [f64; 3],
        /// When.
        stamp: Stamp,
    },
    /// Where it ended up (the gripper's measured position).
    Observed {
        /// What it is.
        label: &'a str,
        /// The frame the position is in.
        frame: FrameId,
        /// The position, metres.
        position_m: [f64; 3],
        /// When.
        stamp: Stamp,
    },
    /// A line of text with a level.
    Line {
        /// How bad.
        level: EventLevel,
        /// The line.
        text: &'a str,
        /// When.
        stamp: Stamp,
    },
    /// Findings computed elsewhere (a check the program ran itself, a diagnosis).
    Findings(&'a [Finding]),
}
