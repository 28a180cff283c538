//! `diff --rrd PATH`: both trees in one 3D view (the left side grey, the right coloured,
//! each changed edge red and labelled with its difference) and the difference list as log
//! lines, most consequential first. `inspect` reads it back by its application id: the
//! sides from `DIFF_SIDES`, the lines from `DIFF_LINES` (keep their wording in step with
//! `frame_audit::inspect`'s reading of them).

use std::collections::BTreeMap;
use std::path::Path;

use frame_audit::check::Severity;
use frame_audit::diff::{Difference, SideValue, TreeSide};
use frame_audit::inspect::{
    DIFF_APPLICATION_ID, DIFF_LEFT_FRAMES, DIFF_LINES, DIFF_RIGHT_FRAMES, DIFF_SIDES, DIFF_TIMELINE,
};
use frame_audit::tree::Pose;

/// Where each frame's origin is in its root's frame: the edges' values composed from the
/// root down (an edge with no value, a dynamic one with no time asked, counts as the
/// identity, so its child sits on its parent).
fn origins(side: &TreeSide) -> BTreeMap<String, [f64; 3]> {
    let mut placed: BTreeMap<String, Pose> = BTreeMap::new();
    for frame in side.frames() {
        let mut chain = Vec::new();
        let mut at = frame.clone();
        // Walk up to a root (or a frame already placed); a cycle stops at its length.
        while let Some(edge) = side.edges.get(&at) {
            if placed.contains_key(&at) || chain.len() > side.edges.len() {
                break;
            }
            chain.push(edge);
            at = edge.parent.clone();
        }
        let mut root_from = placed.get(&at).copied().unwrap_or(Pose::IDENTITY);
        placed.entry(at).or_insert(root_from);
        for edge in chain.iter().rev() {
            root_from = root_from.compose(&edge.value.unwrap_or(Pose::IDENTITY));
            placed.entry(edge.child.clone()).or_insert(root_from);
        }
    }
    placed
        .into_iter()
        .map(|(frame, pose)| (frame, pose.translation_m))
        .collect()
}

fn f32s(p: [f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

const GREY: [u8; 4] = [150, 150, 150, 255];
const BLUE: [u8; 4] = [40, 130, 230, 255];
const RED: [u8; 4] = [230, 40, 40, 255];

/// Logs one side: its frames (labelled points) at `frames_entity`, which `inspect` reads
/// back, and its edges beside them.
fn log_side(
    rec: &rerun::RecordingStream,
    frames_entity: &str,
    side: &TreeSide,
    colour: [u8; 4],
) -> anyhow::Result<BTreeMap<String, [f64; 3]>> {
    let at = origins(side);
    let names: Vec<&String> = at.keys().collect();
    rec.log_static(
        frames_entity,
        &rerun::Points3D::new(at.values().map(|p| f32s(*p)))
            .with_labels(names.iter().map(|n| n.as_str()))
            .with_colors([rerun::Color::from_unmultiplied_rgba(
                colour[0], colour[1], colour[2], colour[3],
            )])
            .with_radii([rerun::Radius::new_ui_points(4.0)]),
    )?;
    let strips: Vec<[[f32; 3]; 2]> = side
        .edges
        .values()
        .filter_map(|e| Some([f32s(*at.get(&e.parent)?), f32s(*at.get(&e.child)?)]))
        .collect();
    rec.log_static(
        frames_entity.replace("/frames", "/edges"),
        &rerun::LineStrips3D::new(strips).with_colors([rerun::Color::from_unmultiplied_rgba(
            colour[0], colour[1], colour[2], colour[3],
        )]),
    )?;
    Ok(at)
}

/// Writes the recording of a diff to `path`.
pub fn record(
    path: &Path,
    left: (&Path, &TreeSide),
    right: (&Path, &TreeSide),
    differences: &[Difference],
) -> anyhow::Result<()> {
    let rec = rerun::RecordingStreamBuilder::new(DIFF_APPLICATION_ID).save(path)?;
    rec.log_static("/", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let left_at = log_side(&rec, DIFF_LEFT_FRAMES, left.1, GREY)?;
    let right_at = log_side(&rec, DIFF_RIGHT_FRAMES, right.1, BLUE)?;
    // Each changed edge in red on each side that has it (a reparented child's old and new
    // edge), labelled with its difference once, on the right side's edge when it has one.
    let mut strips = Vec::new();
    let mut labels = Vec::new();
    for d in differences.iter().filter(|d| d.severity >= Severity::Warn) {
        let on = |at: &BTreeMap<String, [f64; 3]>, side: &TreeSide, child: &str| {
            let edge = side.edges.get(child)?;
            Some([f32s(*at.get(&edge.parent)?), f32s(*at.get(&edge.child)?)])
        };
        // A renamed child has its new name on the right.
        let right_child = match (&d.kind, &d.right) {
            (frame_audit::diff::DifferenceKind::Renamed, Some(SideValue::Text(name))) => {
                name.as_str()
            }
            _ => d.child.as_str(),
        };
        let label = format!("{}: {}", d.kind, d.message);
        let drawn = [
            on(&right_at, right.1, right_child),
            on(&left_at, left.1, &d.child),
        ];
        for (i, strip) in drawn.into_iter().flatten().enumerate() {
            strips.push(strip);
            labels.push(if i == 0 { label.clone() } else { String::new() });
        }
    }
    if !strips.is_empty() {
        rec.log_static(
            "diff/changed",
            &rerun::LineStrips3D::new(strips)
                .with_colors([rerun::Color::from_unmultiplied_rgba(
                    RED[0], RED[1], RED[2], RED[3],
                )])
                .with_radii([rerun::Radius::new_ui_points(3.0)])
                .with_labels(labels),
        )?;
    }
    rec.log_static(
        DIFF_SIDES,
        &rerun::TextDocument::new(format!(
            "left (grey): {} ({})\nright (blue): {} ({})\nchanged edges: red",
            left.0.display(),
            left.1.kind.name(),
            right.0.display(),
            right.1.kind.name()
        )),
    )?;
    if differences.is_empty() {
        rec.log_static(
            DIFF_LINES,
            &rerun::TextLog::new("equal within the tolerances")
                .with_level(rerun::TextLogLevel::INFO),
        )?;
    }
    for (i, d) in differences.iter().enumerate() {
        rec.set_time_sequence(DIFF_TIMELINE, i as i64);
        let level = match d.severity {
            Severity::Error => rerun::TextLogLevel::ERROR,
            Severity::Warn => rerun::TextLogLevel::WARN,
            Severity::Info => rerun::TextLogLevel::INFO,
        };
        rec.log(
            DIFF_LINES,
            &rerun::TextLog::new(format!("{} {}: {}", d.severity, d.kind, d.message))
                .with_level(level),
        )?;
    }
    rec.flush_blocking()?;
    Ok(())
}
