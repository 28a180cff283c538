//! The record of a point of the program's own: where it sent something, or where it
//! ended up.

use crate::frame::{FrameId, Stamp};

/// A point the program logs: where it sent something, or where it ended up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PointKind {
    Target,
    Observed,
}

/// A point of the program's own, in a named frame.
#[derive(Debug, Clone)]
pub(crate) struct PointRecord {
    pub(crate) kind: PointKind,
    pub(crate) label: String,
    pub(crate) frame: FrameId,
    pub(crate) position_m: [f64; 3],
    pub(crate) stamp: Stamp,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
}
