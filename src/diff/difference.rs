//! [`Difference`] and its kinds: one change between two trees, with its numbers.

use std::fmt;

use serde::Serialize;

use super::side::PublishedValue;
use crate::check::Severity;

/// What changed. The names are the JSON's `kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum DifferenceKind {
    /// A frame only the right side has (with its edge, if it has a parent there).
    FrameAdded,
    /// A frame only the left side has (with its edge, if it had a parent there).
    FrameRemoved,
    /// An edge only the right side has, between frames the left side also names.
    EdgeAdded,
    /// An edge only the left side has; its child is still named on the right (as a root,
    /// or as another edge's parent).
    EdgeRemoved,
    /// A child under another parent: `left` and `right` are the old and new parents.
    Reparented,
    /// An edge whose parent and value match a removed one under another, close name (a
    /// leading `/`, a namespace, a small spelling change): `left` and `right` are the old
    /// and new child names.
    Renamed,
    /// A static edge's value moved or turned beyond the tolerances.
    StaticChanged,
    /// A dynamic edge's value at the time asked for (`--at`) moved or turned beyond the
    /// tolerances.
    ValueChanged,
    /// The unit the edge is declared in.
    UnitChanged,
    /// Who publishes the edge (a file, a topic).
    AuthorityChanged,
    /// Static on one side, dynamic on the other.
    KindChanged,
    /// A dynamic edge's rate changed by more than the ratio.
    RateChanged,
    /// A dynamic edge's mean delay changed by more than the ratio.
    DelayChanged,
    /// A dynamic edge's longest gap changed by more than the ratio.
    GapsChanged,
}

impl DifferenceKind {
    /// The snake_case name used in JSON.
    pub fn name(self) -> &'static str {
        match self {
            DifferenceKind::FrameAdded => "frame_added",
            DifferenceKind::FrameRemoved => "frame_removed",
            DifferenceKind::EdgeAdded => "edge_added",
            DifferenceKind::EdgeRemoved => "edge_removed",
            DifferenceKind::Reparented => "reparented",
            DifferenceKind::Renamed => "renamed",
            DifferenceKind::StaticChanged => "static_changed",
            DifferenceKind::ValueChanged => "value_changed",
            DifferenceKind::UnitChanged => "unit_changed",
            DifferenceKind::AuthorityChanged => "authority_changed",
            DifferenceKind::KindChanged => "kind_changed",
            DifferenceKind::RateChanged => "rate_changed",
            DifferenceKind::DelayChanged => "delay_changed",
            DifferenceKind::GapsChanged => "gaps_changed",
        }
    }

    /// Whether the kind changes the tree's structure: which frames a lookup can reach, and
    /// through which edges.
    pub fn is_structural(self) -> bool {
        matches!(
            self,
            DifferenceKind::Reparented
                | DifferenceKind::EdgeRemoved
                | DifferenceKind::FrameRemoved
                | DifferenceKind::Renamed
                | DifferenceKind::KindChanged
                | DifferenceKind::UnitChanged
        )
    }
}

impl fmt::Display for DifferenceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An edge's value on one side, with the unit and authority it was declared with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeValue {
    /// `parent_from_child` translation, metres.
    pub translation_m: [f64; 3],
    /// `parent_from_child` rotation, unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
    /// The unit the edge was declared in (none for a bag: tf is metres).
    pub unit: Option<String>,
    /// Who published it.
    pub authority: Option<String>,
    /// How often a static edge's value changed on that side after its first one.
    pub static_changes: usize,
    /// A bag's static edge that changed: its first value and each change, with their log
    /// times (the first 100 changes; see [`super::SideEdge::static_history`]).
    pub static_history: Vec<PublishedValue>,
    /// The changes after the first 100, counted only.
    pub static_history_dropped: usize,
}

/// What one side holds of a difference: a frame name, a number (with the difference's
/// `unit`), or an edge's value.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SideValue {
    /// A frame name, a unit, an authority, `static` or `dynamic`.
    Text(String),
    /// A rate (Hz), a delay or a gap (s).
    Number(f64),
    /// An edge's value.
    Edge(EdgeValue),
}

impl fmt::Display for SideValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SideValue::Text(text) => f.write_str(text),
            SideValue::Number(n) => write!(f, "{n:.4}"),
            SideValue::Edge(e) => {
                let [x, y, z] = e.translation_m;
                let [qx, qy, qz, qw] = e.rotation_xyzw;
                write!(
                    f,
                    "[{x:.4}, {y:.4}, {z:.4}] m, xyzw [{qx:.5}, {qy:.5}, {qz:.5}, {qw:.5}]"
                )?;
                if let Some(unit) = &e.unit {
                    write!(f, " declared in {unit}")?;
                }
                if let Some(authority) = &e.authority {
                    write!(f, " by {authority}")?;
                }
                Ok(())
            }
        }
    }
}

/// One difference between the left and the right tree, with its numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Difference {
    /// What changed.
    pub kind: DifferenceKind,
    /// How much it matters: `error` for a structural change on a path between two frames
    /// both sides name, `warn` for the others, `info` for what is worth knowing but not
    /// wrong (frames a driver publishes that a URDF lacks).
    pub severity: Severity,
    /// The edge's parent (the left side's, for a reparent or a removal; empty for a
    /// frame with no parent).
    pub parent: String,
    /// The edge's child, or the frame added or removed (the left side's name for a rename).
    pub child: String,
    /// How far the value moved, millimetres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub translation_mm: Option<f64>,
    /// How far it turned, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation_deg: Option<f64>,
    /// About which axis it turned, a unit vector in the left side's child frame
    /// (`right = left * rotation`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation_axis: Option<[f64; 3]>,
    /// The left side's value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub left: Option<SideValue>,
    /// The right side's value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub right: Option<SideValue>,
    /// The unit of `left` and `right` when they are numbers (`Hz`, `s`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<&'static str>,
    /// Whether the edge lies on a path between two frames both sides name (a lookup
    /// between them goes through it).
    pub on_shared_path: bool,
    /// One sentence for a person.
    pub message: String,
}

impl Difference {
    /// A difference of `kind` on `parent -> child` with no numbers yet.
    pub(super) fn new(kind: DifferenceKind, parent: &str, child: &str) -> Difference {
        Difference {
            kind,
            severity: Severity::Warn,
            parent: parent.to_owned(),
            child: child.to_owned(),
            translation_mm: None,
            rotation_deg: None,
            rotation_axis: None,
            left: None,
            right: None,
            unit: None,
            on_shared_path: false,
            message: String::new(),
        }
    }
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}: {}", self.severity, self.kind, self.message)
    }
}
