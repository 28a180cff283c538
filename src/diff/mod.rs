//! What changed between two robots' trees: the run that worked and the run that failed, a
//! URDF and its calibration, a tree file and the bag it was published into.
//!
//! A side ([`TreeSide`]) is the tree a tree file, a URDF, a bag or a recording holds:
//! every edge with its kind, unit and authority, a static edge's value (and, from a bag,
//! every change of it with its log time), a dynamic edge's rate, delay, longest gap and range, and its value at a time
//! when one is asked for. [`trees`] pairs the two sides' edges by child frame and names
//! every [`Difference`] beyond the [`DiffOptions`]' tolerances, most consequential first.
//! Nothing inside the tolerances is a difference.
//!
//! | kind | what |
//! |---|---|
//! | `frame_added`, `frame_removed` | a frame one side names and the other does not |
//! | `edge_added`, `edge_removed` | an edge one side has between frames both name |
//! | `reparented` | a child under another parent (`left`, `right`: the parents) |
//! | `renamed` | the same edge (parent, kind, value) under a close name: a leading `/`, a namespace, a small spelling change |
//! | `static_changed` | a static edge moved (`translation_mm`) or turned (`rotation_deg`, `rotation_axis`) |
//! | `value_changed` | a dynamic edge's value at the time asked for, likewise |
//! | `unit_changed`, `authority_changed`, `kind_changed` | the declared unit, the publisher, static against dynamic |
//! | `rate_changed`, `delay_changed`, `gaps_changed` | a dynamic edge's timing, beyond a ratio |
//!
//! Between a URDF and a bag or a recording this checks every fixed joint against the
//! published static edge (`static_changed`, `kind_changed`), every movable joint's edge
//! for being published and dynamic (`edge_removed`, `frame_removed`, `kind_changed`),
//! the frames the URDF has that nobody published (`frame_removed`), and names the
//! frames the drivers add that the URDF lacks (`frame_added`, informational).

#[cfg(feature = "bag")]
mod bag_side;
mod compare;
mod difference;
mod names;
mod options;
mod rank;
#[cfg(feature = "rerun")]
mod recording_side;
mod side;
#[cfg(test)]
mod tests;

#[cfg(feature = "bag")]
pub use bag_side::read_bag;
pub use difference::{Difference, DifferenceKind, EdgeValue, SideValue};
pub use options::{DiffError, DiffOptions};
pub use side::{EdgeKind, PublishedValue, SideEdge, SideKind, TreeSide};

/// Every difference between `left` and `right` beyond the tolerances, most consequential
/// first: a structural change on a path between two frames both sides name, before a
/// move, before a timing change; informational ones last. Empty when the two trees agree.
///
/// Tolerances that cannot be used (a negative one: see [`DiffOptions::validate`]) are
/// read as they are; validate options that come from a user first.
///
/// # Examples
///
/// A recalibrated camera, 3 mm and half a degree from where the URDF puts it:
///
/// ```
/// use frame_audit::diff::{self, DiffOptions, DifferenceKind, SideEdge, SideKind, TreeSide};
/// use frame_audit::tree::Pose;
///
/// let mut urdf = TreeSide::new(SideKind::Urdf);
/// let mount = Pose { translation_m: [0.1, 0.0, 0.3], ..Pose::IDENTITY };
/// urdf.push(SideEdge::fixed("base_link", "camera_link", mount));
///
/// let mut calibrated = TreeSide::new(SideKind::TreeFile);
/// let half_a_degree = 0.5_f64.to_radians();
/// let moved = Pose {
///     translation_m: [0.103, 0.0, 0.3],
///     rotation_xyzw: [0.0, 0.0, (half_a_degree / 2.0).sin(), (half_a_degree / 2.0).cos()],
/// };
/// calibrated.push(SideEdge::fixed("base_link", "camera_link", moved));
///
/// let differences = diff::trees(&urdf, &calibrated, &DiffOptions::default());
/// assert_eq!(differences.len(), 1);
/// assert_eq!(differences[0].kind, DifferenceKind::StaticChanged);
/// assert!((differences[0].translation_mm.unwrap() - 3.0).abs() < 1e-9);
/// assert!((differences[0].rotation_deg.unwrap() - 0.5).abs() < 1e-9);
/// assert!(diff::trees(&urdf, &urdf, &DiffOptions::default()).is_empty());
/// ```
pub fn trees(left: &TreeSide, right: &TreeSide, options: &DiffOptions) -> Vec<Difference> {
    compare::differences(left, right, options)
}
