//! Each frame in the 3D view: its axes and its name, a label shared by a static child in
//! its parent's place; and the frame the view renders in.

use super::super::layout::{self, colours};
use super::{SAME_PLACE_M, Writer};
use crate::frame::FrameId;

impl Writer {
    pub(super) fn note_frame(&mut self, frame: FrameId) {
        if self.known_frames.insert(frame) {
            self.log_frame(frame);
        }
    }

    /// The frame's axes, and its name as a label (the axes' own name labels cannot be
    /// merged, so frames in one place would print their names over each other).
    fn log_frame(&mut self, frame: FrameId) {
        let mut label = frame.as_str().to_owned();
        if let Some(others) = self.label_shared_with.get(&frame) {
            for other in others {
                label.push_str(&format!(" = {other}"));
            }
        }
        let name = rerun::Points3D::new([[0.0_f32; 3]])
            .with_labels([label])
            .with_colors([colours::LABEL])
            .with_radii([rerun::components::Radius::new_ui_points(2.0)])
            .with_show_labels(!self.label_hidden.contains(&frame));
        let _ = self.rec.log_static(
            layout::frame_entity(frame),
            &[
                &rerun::CoordinateFrame::new(frame.as_str()) as &dyn rerun::AsComponents,
                &rerun::TransformAxes3D::new(0.1_f32).with_show_frame(false),
                &name,
            ],
        );
    }

    /// A static child in its parent's place shares the parent's label.
    pub(super) fn note_same_place(&mut self, parent: FrameId, child: FrameId, t_m: [f64; 3]) {
        let length = t_m.iter().map(|v| v * v).sum::<f64>().sqrt();
        let same_place = length.is_finite() && length < SAME_PLACE_M;
        if !same_place || self.label_hidden.contains(&child) {
            return;
        }
        // Only one level: a parent that itself shares its label keeps it hidden.
        if self.label_hidden.contains(&parent) {
            return;
        }
        self.label_hidden.insert(child);
        self.label_shared_with
            .entry(parent)
            .or_default()
            .push(child);
        self.log_frame(child);
        self.log_frame(parent);
    }

    pub(super) fn note_world(&mut self, frame: FrameId) {
        if self.scene_frame.is_none() {
            let world = self.options.world_frame.unwrap_or(frame);
            self.scene_frame = Some(world);
            // The 3D view renders in the frame of its origin entity; z is up (REP 103).
            let _ = self.rec.log_static(
                layout::SCENE,
                &[
                    &rerun::CoordinateFrame::new(world.as_str()) as &dyn rerun::AsComponents,
                    &rerun::ViewCoordinates::RIGHT_HAND_Z_UP(),
                ],
            );
        }
    }
}
