//! Labelled points in a named frame: the program's target and observed points.

use rerun::{EntityPath, RecordingStream};

use super::failed;
use super::times::{StampKind, Times};

#[derive(Default)]
pub(crate) struct PointRows {
    pub(crate) times: Times,
    pub(crate) frame: Vec<&'static str>,
    pub(crate) position: Vec<[f32; 3]>,
    /// Where each label hangs from: a second, small point of the row.
    pub(crate) label_at: Vec<[f32; 3]>,
    pub(crate) label: Vec<String>,
    pub(crate) color: Vec<[u8; 3]>,
}

pub(super) fn send_points(
    rec: &RecordingStream,
    kind: StampKind,
    entity: EntityPath,
    rows: PointRows,
) -> Result<(), String> {
    if rows.times.is_empty() {
        return Ok(());
    }
    let n = rows.times.len();
    // Each row: the point, unlabelled, then the small anchor its label hangs from.
    let points = rerun::Points3D::new(
        rows.position
            .iter()
            .zip(&rows.label_at)
            .flat_map(|(p, a)| [*p, *a]),
    )
    .with_labels(rows.label.into_iter().flat_map(|l| [String::new(), l]))
    .with_colors(rows.color.iter().flat_map(|c| [*c, *c]))
    // Sized on screen, so the point stays visible however far a mistake throws it.
    .with_radii((0..n).flat_map(|_| {
        [
            rerun::components::Radius::new_ui_points(6.0),
            // Drawn only for its label.
            rerun::components::Radius::new_ui_points(0.0),
        ]
    }))
    .columns(std::iter::repeat_n(2, n))
    .map_err(failed)?;
    let frames = rerun::CoordinateFrame::update_fields()
        .with_many_frame(rows.frame)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, rows.times.columns(kind), points.chain(frames))
        .map_err(failed)
}
