//! Line strips in a named frame: each hop's segment, the program's miss.

use rerun::{EntityPath, RecordingStream};

use super::failed;
use super::times::{StampKind, Times};

/// Line strips in a named frame, a few per row, with a colour and an optional label each.
#[derive(Default)]
pub(crate) struct LineRows {
    pub(crate) times: Times,
    pub(crate) frame: Vec<&'static str>,
    pub(crate) strips: Vec<Vec<[[f32; 3]; 2]>>,
    pub(crate) colors: Vec<Vec<[u8; 3]>>,
    pub(crate) labels: Vec<Vec<String>>,
    /// On-screen radius in UI points.
    pub(crate) radius_ui: f32,
}

pub(super) fn send_lines(
    rec: &RecordingStream,
    kind: StampKind,
    entity: EntityPath,
    rows: LineRows,
) -> Result<(), String> {
    if rows.times.is_empty() {
        return Ok(());
    }
    let lengths: Vec<usize> = rows.strips.iter().map(Vec::len).collect();
    // A row's first strip is the line itself; any further one (a label's leader) is thin.
    let radius = rerun::components::Radius::new_ui_points(rows.radius_ui);
    let thin = rerun::components::Radius::new_ui_points(1.0);
    let lines = rerun::LineStrips3D::new(rows.strips.into_iter().flatten())
        .with_colors(rows.colors.into_iter().flatten())
        .with_labels(rows.labels.into_iter().flatten())
        .with_radii(lengths.iter().flat_map(|n| {
            std::iter::once(radius).chain(std::iter::repeat_n(thin, n.saturating_sub(1)))
        }))
        .columns(lengths)
        .map_err(failed)?;
    let frames = rerun::CoordinateFrame::update_fields()
        .with_many_frame(rows.frame)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, rows.times.columns(kind), lines.chain(frames))
        .map_err(failed)
}
