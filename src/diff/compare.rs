//! The comparison: edges paired by child frame (through the renames), then each pair's
//! parent, kind, unit, authority, value and timing compared within the tolerances.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Quaternion, UnitQuaternion};

use super::difference::{Difference, DifferenceKind, EdgeValue, SideValue};
use super::names::{rename_distance, without_slash};
use super::options::DiffOptions;
use super::rank;
use super::side::{EdgeKind, SideEdge, SideKind, TreeSide};
use crate::tree::Pose;

/// Below this a turn is no turn (its axis is noise), degrees.
const NO_TURN_DEG: f64 = 1e-6;

/// Left frame names to the right side's names, for the frames renamed.
pub(super) type Renames = BTreeMap<String, String>;

/// How far `right` is from `left`: translation in mm, rotation in degrees and its axis
/// (in the left child frame: `right = left * delta`). Quaternions are normalised first (a
/// bag's are as published).
pub(super) fn delta(left: &Pose, right: &Pose) -> (f64, f64, [f64; 3]) {
    let [lx, ly, lz] = left.translation_m;
    let [rx, ry, rz] = right.translation_m;
    let translation_mm = ((rx - lx).powi(2) + (ry - ly).powi(2) + (rz - lz).powi(2)).sqrt() * 1e3;
    let unit =
        |q: [f64; 4]| UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2]));
    let turn = unit(left.rotation_xyzw).inverse() * unit(right.rotation_xyzw);
    let axis = turn.axis().map_or([0.0; 3], |a| [a.x, a.y, a.z]);
    (translation_mm, turn.angle().to_degrees(), axis)
}

fn beyond(left: &Pose, right: &Pose, options: &DiffOptions) -> Option<(f64, f64, [f64; 3])> {
    let (mm, deg, axis) = delta(left, right);
    // NaN (a value that is no transform) is a difference too.
    let within = mm <= options.tolerance_mm && deg <= options.tolerance_deg;
    (!within).then_some((mm, deg, axis))
}

fn values_match(left: Option<&Pose>, right: Option<&Pose>, options: &DiffOptions) -> bool {
    match (left, right) {
        (Some(l), Some(r)) => beyond(l, r, options).is_none(),
        // A value one side does not know (a dynamic edge with no time asked) cannot
        // contradict the other.
        _ => true,
    }
}

/// The renames: frames only one side names whose names are close, and whose edges (if
/// they have one) match: the same parent (through the renames found so far), the same
/// kind, values within the tolerances. Closest names first; repeated until nothing more
/// matches, so a renamed frame's renamed child is found once its parent is.
pub(super) fn find_renames(left: &TreeSide, right: &TreeSide, options: &DiffOptions) -> Renames {
    let left_frames = left.frames();
    let right_frames = right.frames();
    let left_only: Vec<&String> = left_frames.difference(&right_frames).collect();
    let right_only: Vec<&String> = right_frames.difference(&left_frames).collect();
    let mut renames = Renames::new();
    let mut taken: BTreeSet<&str> = BTreeSet::new();
    loop {
        let mut found = false;
        for a in &left_only {
            if renames.contains_key(a.as_str()) {
                continue;
            }
            let best = right_only
                .iter()
                .filter(|b| !taken.contains(b.as_str()))
                .filter_map(|b| Some((rename_distance(a, b, options.max_rename_edits)?, *b)))
                .filter(|(_, b)| compatible(left, right, a, b, &renames, options))
                .min();
            if let Some((_, b)) = best {
                renames.insert((*a).clone(), b.clone());
                taken.insert(b.as_str());
                found = true;
            }
        }
        if !found {
            return renames;
        }
    }
}

fn mapped<'n>(renames: &'n Renames, name: &'n str) -> &'n str {
    renames.get(name).map_or(name, String::as_str)
}

fn compatible(
    left: &TreeSide,
    right: &TreeSide,
    a: &str,
    b: &str,
    renames: &Renames,
    options: &DiffOptions,
) -> bool {
    match (left.edges.get(a), right.edges.get(b)) {
        (Some(l), Some(r)) => {
            mapped(renames, &l.parent) == r.parent
                && l.kind == r.kind
                && values_match(l.value.as_ref(), r.value.as_ref(), options)
        }
        // Two roots (or frames only ever named as parents).
        (None, None) => true,
        _ => false,
    }
}

fn edge_value(edge: &SideEdge, pose: &Pose) -> SideValue {
    SideValue::Edge(EdgeValue {
        translation_m: pose.translation_m,
        rotation_xyzw: pose.rotation_xyzw,
        unit: edge.unit.map(|u| u.symbol().to_owned()),
        authority: edge.authority.clone(),
        static_changes: edge.static_changes,
        static_history: edge.static_history.clone(),
        static_history_dropped: edge.static_history_dropped,
    })
}

fn text(value: &str) -> Option<SideValue> {
    Some(SideValue::Text(value.to_owned()))
}

/// Both sides' kinds, which decide what can be compared.
#[derive(Clone, Copy)]
struct Kinds {
    left: SideKind,
    right: SideKind,
}

impl Kinds {
    /// Authorities are names in a container's own terms (a file and its joint, a topic):
    /// only two containers of one kind can disagree about them. A URDF's are made from its
    /// path, so two URDFs at two paths always would.
    fn authorities_comparable(self) -> bool {
        self.left == self.right && self.left != SideKind::Urdf
    }
}

/// `a` and `b` differ by more than `ratio` (the larger over the smaller) and by more than
/// `floor` (absolute).
fn ratio_beyond(a: f64, b: f64, ratio: f64, floor: f64) -> bool {
    let (small, large) = if a <= b { (a, b) } else { (b, a) };
    if large - small <= floor {
        return false;
    }
    small <= 0.0 || large / small > ratio
}

fn timing(l: &SideEdge, r: &SideEdge, options: &DiffOptions, out: &mut Vec<Difference>) {
    let checks = [
        (
            DifferenceKind::RateChanged,
            l.rate_hz,
            r.rate_hz,
            "Hz",
            0.0,
            "rate",
        ),
        (
            DifferenceKind::DelayChanged,
            l.delay_mean_s,
            r.delay_mean_s,
            "s",
            options.min_delay_change_s,
            "mean delay",
        ),
        (
            DifferenceKind::GapsChanged,
            l.max_gap_s,
            r.max_gap_s,
            "s",
            options.min_gap_change_s,
            "longest gap",
        ),
    ];
    for (kind, a, b, unit, floor, what) in checks {
        let (Some(a), Some(b)) = (a, b) else { continue };
        if !ratio_beyond(a, b, options.rate_ratio, floor) {
            continue;
        }
        let mut d = Difference::new(kind, &l.parent, &l.child);
        d.left = Some(SideValue::Number(a));
        d.right = Some(SideValue::Number(b));
        d.unit = Some(unit);
        d.message = if unit == "Hz" {
            format!(
                "{} -> {}: {what} {a:.2} Hz -> {b:.2} Hz (x{:.2})",
                l.parent,
                l.child,
                b / a
            )
        } else {
            format!(
                "{} -> {}: {what} {:.1} ms -> {:.1} ms",
                l.parent,
                l.child,
                a * 1e3,
                b * 1e3
            )
        };
        out.push(d);
    }
}

fn compare_pair(
    l: &SideEdge,
    r: &SideEdge,
    renames: &Renames,
    kinds: Kinds,
    options: &DiffOptions,
    out: &mut Vec<Difference>,
) {
    let edge = format!("{} -> {}", l.parent, l.child);
    if mapped(renames, &l.parent) != r.parent {
        let mut d = Difference::new(DifferenceKind::Reparented, &l.parent, &l.child);
        d.left = text(&l.parent);
        d.right = text(&r.parent);
        d.message = format!("{}: parent {} -> {}", l.child, l.parent, r.parent);
        if without_slash(&l.parent) == without_slash(&r.parent) {
            // Both sides name the bare frame too, so this is no rename: tf2 strips one
            // leading `/` on insert, and ROS 2 code that compares names does not.
            d.message.push_str(" (the same name up to a leading `/`)");
        }
        out.push(d);
        return;
    }
    if l.child != r.child {
        let mut d = Difference::new(DifferenceKind::Renamed, &l.parent, &l.child);
        d.left = text(&l.child);
        d.right = text(&r.child);
        d.message = format!("{edge}: child renamed {} -> {}", l.child, r.child);
        out.push(d);
    }
    if l.kind != r.kind {
        let mut d = Difference::new(DifferenceKind::KindChanged, &l.parent, &l.child);
        d.left = text(l.kind.name());
        d.right = text(r.kind.name());
        d.message = format!("{edge}: {} -> {}", l.kind.name(), r.kind.name());
        out.push(d);
        return;
    }
    if let (Some(a), Some(b)) = (l.unit, r.unit)
        && a != b
    {
        let mut d = Difference::new(DifferenceKind::UnitChanged, &l.parent, &l.child);
        d.left = text(a.symbol());
        d.right = text(b.symbol());
        d.message = format!("{edge}: declared in {a} -> {b}");
        out.push(d);
    }
    if kinds.authorities_comparable()
        && let (Some(a), Some(b)) = (&l.authority, &r.authority)
        && a != b
    {
        let mut d = Difference::new(DifferenceKind::AuthorityChanged, &l.parent, &l.child);
        d.left = text(a);
        d.right = text(b);
        d.message = format!("{edge}: published by {a} -> {b}");
        out.push(d);
    }
    if let (Some(a), Some(b)) = (&l.value, &r.value)
        && let Some((mm, deg, axis)) = beyond(a, b, options)
    {
        let kind = match l.kind {
            EdgeKind::Static => DifferenceKind::StaticChanged,
            EdgeKind::Dynamic => DifferenceKind::ValueChanged,
        };
        let mut d = Difference::new(kind, &l.parent, &l.child);
        d.translation_mm = Some(mm);
        d.rotation_deg = Some(deg);
        // A rotation of (numerically) zero has no axis: the noise of a round trip through
        // roll-pitch-yaw would point it anywhere.
        d.rotation_axis = (deg > NO_TURN_DEG).then_some(axis);
        d.left = Some(edge_value(l, a));
        d.right = Some(edge_value(r, b));
        let [x, y, z] = axis;
        d.message = if d.rotation_axis.is_some() {
            format!("{edge}: moved {mm:.2} mm, turned {deg:.3} deg about [{x:.3}, {y:.3}, {z:.3}]")
        } else {
            format!("{edge}: moved {mm:.2} mm, not turned")
        };
        out.push(d);
    }
    if l.kind == EdgeKind::Dynamic {
        timing(l, r, options, out);
    }
}

/// The frames a side names that have no edge of their own: its roots and lone frames.
fn without_edge(side: &TreeSide) -> Vec<String> {
    side.frames()
        .into_iter()
        .filter(|f| !side.edges.contains_key(f))
        .collect()
}

/// Every difference between `left` and `right`, ranked most consequential first.
pub(super) fn differences(
    left: &TreeSide,
    right: &TreeSide,
    options: &DiffOptions,
) -> Vec<Difference> {
    let renames = find_renames(left, right, options);
    let kinds = Kinds {
        left: left.kind,
        right: right.kind,
    };
    let left_frames: BTreeSet<String> = left
        .frames()
        .iter()
        .map(|f| mapped(&renames, f).to_owned())
        .collect();
    let right_frames = right.frames();
    let mut out = Vec::new();
    let mut paired: BTreeSet<&str> = BTreeSet::new();
    for (child, l) in &left.edges {
        let on_right = mapped(&renames, child);
        if let Some(r) = right.edges.get(on_right) {
            paired.insert(r.child.as_str());
            compare_pair(l, r, &renames, kinds, options, &mut out);
            continue;
        }
        let (kind, what) = if right_frames.contains(on_right) {
            (
                DifferenceKind::EdgeRemoved,
                "edge removed (the frame is still named)",
            )
        } else {
            (DifferenceKind::FrameRemoved, "frame removed with its edge")
        };
        let mut d = Difference::new(kind, &l.parent, child);
        d.message = format!("{} -> {child}: {what}", l.parent);
        out.push(d);
    }
    for (child, r) in &right.edges {
        if paired.contains(child.as_str()) {
            continue;
        }
        let (kind, what) = if left_frames.contains(child) {
            (
                DifferenceKind::EdgeAdded,
                "edge added between frames both name",
            )
        } else {
            (DifferenceKind::FrameAdded, "frame added with its edge")
        };
        let mut d = Difference::new(kind, &r.parent, child);
        d.message = format!("{} -> {child}: {what}", r.parent);
        out.push(d);
    }
    for frame in without_edge(left) {
        let on_right = mapped(&renames, &frame);
        if on_right != frame {
            let mut d = Difference::new(DifferenceKind::Renamed, "", &frame);
            d.left = text(&frame);
            d.right = text(on_right);
            d.message = format!("frame {frame} renamed {on_right}");
            out.push(d);
        } else if !right_frames.contains(frame.as_str()) {
            let mut d = Difference::new(DifferenceKind::FrameRemoved, "", &frame);
            d.message = format!("{frame}: frame removed (it had no parent)");
            out.push(d);
        }
    }
    for frame in without_edge(right) {
        if !left_frames.contains(frame.as_str()) {
            let mut d = Difference::new(DifferenceKind::FrameAdded, "", &frame);
            d.message = format!("{frame}: frame added (with no parent)");
            out.push(d);
        }
    }
    rank::rank(&mut out, left, right, &renames, options);
    out
}
