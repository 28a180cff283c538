//! Ranking: most consequential first. A structural change on a path between two frames
//! both sides name (a lookup between them now fails or goes elsewhere) comes before a
//! move, a move before a timing change, and what is only worth knowing comes last.

use std::collections::{BTreeMap, BTreeSet};

use super::compare::Renames;
use super::difference::{Difference, DifferenceKind, SideValue};
use super::options::DiffOptions;
use super::side::{SideKind, TreeSide};
use crate::check::Severity;

/// The frames below `child` in `side` (itself included).
fn subtree(side: &TreeSide, child: &str) -> BTreeSet<String> {
    let mut children: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for edge in side.edges.values() {
        children
            .entry(edge.parent.as_str())
            .or_default()
            .push(edge.child.as_str());
    }
    let mut seen = BTreeSet::new();
    let mut stack = vec![child];
    while let Some(frame) = stack.pop() {
        if !seen.insert(frame.to_owned()) {
            continue; // a cycle in a bag's edges
        }
        stack.extend(children.get(frame).into_iter().flatten());
    }
    seen
}

/// Whether the edge into `child` of `side` separates two frames `shared` holds: one in
/// its subtree and one outside it.
fn on_shared_path(side: &TreeSide, child: &str, shared: &dyn Fn(&str) -> bool) -> bool {
    if child.is_empty() || !side.edges.contains_key(child) {
        return false;
    }
    let below = subtree(side, child);
    below.iter().any(|f| shared(f))
        && side
            .frames()
            .iter()
            .any(|f| !below.contains(f) && shared(f))
}

/// Whether a difference is only worth knowing: between a URDF and what a robot
/// published, the frames drivers add that the URDF lacks (odometry, a camera driver's own
/// frames) are expected.
fn informational(d: &Difference, left: SideKind, right: SideKind) -> bool {
    let added = matches!(
        d.kind,
        DifferenceKind::FrameAdded | DifferenceKind::EdgeAdded
    );
    let removed = matches!(
        d.kind,
        DifferenceKind::FrameRemoved | DifferenceKind::EdgeRemoved
    );
    (added && left == SideKind::Urdf && right.is_published())
        || (removed && right == SideKind::Urdf && left.is_published())
}

/// Larger is more: a move over its tolerance, a rate's ratio.
fn magnitude(d: &Difference, options: &DiffOptions) -> f64 {
    if let (Some(mm), Some(deg)) = (d.translation_mm, d.rotation_deg) {
        let over_mm = mm / options.tolerance_mm.max(f64::MIN_POSITIVE);
        let over_deg = deg / options.tolerance_deg.max(f64::MIN_POSITIVE);
        return over_mm.max(over_deg);
    }
    match (&d.left, &d.right) {
        (Some(SideValue::Number(a)), Some(SideValue::Number(b))) => {
            let (small, large) = if a <= b { (*a, *b) } else { (*b, *a) };
            if small > 0.0 {
                large / small
            } else {
                f64::INFINITY
            }
        }
        _ => 0.0,
    }
}

fn tier(kind: DifferenceKind) -> u8 {
    match kind {
        DifferenceKind::Reparented
        | DifferenceKind::EdgeRemoved
        | DifferenceKind::KindChanged
        | DifferenceKind::UnitChanged => 0,
        DifferenceKind::FrameRemoved | DifferenceKind::Renamed => 1,
        DifferenceKind::StaticChanged | DifferenceKind::ValueChanged => 2,
        DifferenceKind::RateChanged
        | DifferenceKind::DelayChanged
        | DifferenceKind::GapsChanged => 3,
        DifferenceKind::FrameAdded | DifferenceKind::EdgeAdded => 4,
        _ => 5,
    }
}

/// Sets each difference's `on_shared_path` and `severity`, then sorts: informational
/// last, then by tier (structure, names, values, timing, additions, authorities), on a
/// shared path first, larger first, then by child and parent.
pub(super) fn rank(
    out: &mut [Difference],
    left: &TreeSide,
    right: &TreeSide,
    renames: &Renames,
    options: &DiffOptions,
) {
    let right_frames = right.frames();
    let left_frames: BTreeSet<String> = left
        .frames()
        .iter()
        .map(|f| renames.get(f).unwrap_or(f).clone())
        .collect();
    // Shared frames, by the right side's names; a left name is mapped through the renames.
    let shared_right = |f: &str| right_frames.contains(f) && left_frames.contains(f);
    let shared_left = |f: &str| shared_right(renames.get(f).map_or(f, String::as_str));
    for d in out.iter_mut() {
        d.on_shared_path = match d.kind {
            DifferenceKind::FrameAdded | DifferenceKind::EdgeAdded => {
                on_shared_path(right, &d.child, &shared_right)
            }
            _ => on_shared_path(left, &d.child, &shared_left),
        };
        d.severity = if informational(d, left.kind, right.kind) {
            Severity::Info
        } else if d.kind.is_structural() && d.on_shared_path {
            Severity::Error
        } else {
            Severity::Warn
        };
    }
    out.sort_by(|a, b| {
        let key = |d: &Difference| {
            (
                d.severity == Severity::Info,
                tier(d.kind),
                !d.on_shared_path,
            )
        };
        key(a)
            .cmp(&key(b))
            .then(magnitude(b, options).total_cmp(&magnitude(a, options)))
            .then_with(|| (&a.child, &a.parent, a.kind).cmp(&(&b.child, &b.parent, b.kind)))
    });
}
