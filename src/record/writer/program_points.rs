//! The program's own points, target and observed, in the 3D view: one label where the
//! two meet, and the miss between them.

use super::super::layout::{self, colours};
use super::super::model::{PointKind, PointRecord};
use super::super::rows::TimePoint;
use super::{SAME_PLACE_M, Writer, chain_view, f32s};
use crate::frame::FrameId;

/// How far above a program point its label is anchored (metres, the scene's z). The
/// viewer prints a label under its anchor, where frame names sit under their origins;
/// lifted, a target's or an observation's name no longer lands on a nearby frame's.
const PROGRAM_LABEL_LIFT_M: f32 = 0.25;

/// A point of the program's own as last written, kept to draw the miss between target and
/// observed, and to merge their labels where the two coincide.
#[derive(Clone)]
pub(super) struct ProgramPoint {
    stamp_ns: i64,
    time: TimePoint,
    frame: FrameId,
    position_m: [f64; 3],
    label_at: [f32; 3],
    label: String,
    color: [u8; 3],
}

impl ProgramPoint {
    /// The point's row in the 3D view, with `label`.
    fn row(&self, label: String) -> chain_view::PointRow {
        chain_view::PointRow {
            frame: self.frame.as_str(),
            position: f32s(self.position_m),
            label_at: self.label_at,
            label,
            color: self.color,
        }
    }
}

impl Writer {
    pub(super) fn add_point(&mut self, point: PointRecord) {
        let stamp_ns = point.stamp.nanos();
        self.note_stamp(stamp_ns);
        self.note_frame(point.frame);
        let time = (stamp_ns, point.lookup_seq, point.step);
        self.last_time = time;
        let (entity, other_entity, color) = match point.kind {
            PointKind::Target => (
                layout::PROGRAM_TARGET,
                layout::PROGRAM_OBSERVED,
                colours::PROGRAM_TARGET,
            ),
            PointKind::Observed => (
                layout::PROGRAM_OBSERVED,
                layout::PROGRAM_TARGET,
                colours::PROGRAM_OBSERVED,
            ),
        };
        let position = f32s(point.position_m);
        // Up is known only in the scene's frame (z up); elsewhere the label stays at the point.
        let mut label_at = position;
        if self.scene_frame.or(self.options.world_frame) == Some(point.frame) {
            label_at[2] += PROGRAM_LABEL_LIFT_M;
        }
        let here = ProgramPoint {
            stamp_ns,
            time,
            frame: point.frame,
            position_m: point.position_m,
            label_at,
            label: point.label.clone(),
            color,
        };
        let other = match point.kind {
            PointKind::Target => {
                let other = self.program_observed.clone();
                self.program_target = Some(here.clone());
                other
            }
            PointKind::Observed => {
                let other = self.program_target.clone();
                self.program_observed = Some(here.clone());
                other
            }
        };
        let paired = other.filter(|o| o.stamp_ns == stamp_ns && o.frame == point.frame);
        let apart_m = paired.as_ref().map(|o| {
            o.position_m
                .iter()
                .zip(&here.position_m)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        });
        let mut label = point.label;
        if let (Some(other), Some(apart_m)) = (&paired, apart_m)
            && apart_m < SAME_PLACE_M
        {
            // Where the program's point landed on its target, one label names both (two
            // would print over each other): the earlier point is written again unlabelled.
            label = match point.kind {
                PointKind::Target => format!("{label} = {}", other.label),
                PointKind::Observed => format!("{} = {label}", other.label),
            };
            self.push_points(
                &other_entity.into(),
                vec![(other.time, other.row(String::new()))],
            );
        }
        self.push_points(&entity.into(), vec![(time, here.row(label))]);
        // The miss between where the program sent something and where it ended up.
        if let Some(other) = paired {
            let rows = &mut self.batch.lines;
            let line = rows.entry(layout::PROGRAM_MISS.into()).or_default();
            line.radius_ui = 2.0;
            line.times.push(time);
            line.frame.push(point.frame.as_str());
            line.strips
                .push(vec![[f32s(other.position_m), f32s(here.position_m)]]);
            line.colors.push(vec![colours::MISS]);
            // Unlabelled: the two points carry labels, and a third between them would
            // print over both; the program's own line says by how much.
            line.labels.push(vec![String::new()]);
            self.batch.rows += 1;
        }
    }
}
