//! Each chain's probe: where the chain and the reference put it, and the miss between.

use rerun::{EntityPath, RecordingStream};

use super::super::layout::colours;
use super::failed;
use super::times::{StampKind, Times};

/// The probe at a chain's end, the reference's, and the miss line between them.
#[derive(Default)]
pub(crate) struct ProbeRows {
    pub(crate) times: Times,
    pub(crate) frame: Vec<&'static str>,
    pub(crate) probe: Vec<[f32; 3]>,
    pub(crate) reference: Vec<[f32; 3]>,
    /// The miss line's label.
    pub(crate) label: Vec<String>,
    pub(crate) probe_label: Vec<&'static str>,
    pub(crate) reference_label: Vec<&'static str>,
}

pub(super) fn send_probe(
    rec: &RecordingStream,
    kind: StampKind,
    entity: EntityPath,
    rows: ProbeRows,
) -> Result<(), String> {
    if rows.times.is_empty() {
        return Ok(());
    }
    let n = rows.times.len();
    let points = rerun::Points3D::new(
        rows.probe
            .iter()
            .zip(&rows.reference)
            .flat_map(|(p, r)| [*p, *r]),
    )
    .with_colors((0..n).flat_map(|_| [colours::PROBE, colours::REFERENCE_PROBE]))
    .with_labels(
        rows.probe_label
            .into_iter()
            .zip(rows.reference_label)
            .flat_map(|(p, r)| [p, r]),
    )
    .with_radii(std::iter::repeat_n(
        rerun::components::Radius::new_ui_points(6.0),
        2 * n,
    ))
    .columns(std::iter::repeat_n(2, n))
    .map_err(failed)?;
    let lines = rerun::LineStrips3D::update_fields()
        .with_strips(
            rows.reference
                .iter()
                .zip(&rows.probe)
                .map(|(r, p)| [*r, *p]),
        )
        .with_colors(std::iter::repeat_n(colours::MISS, n))
        .with_radii(std::iter::repeat_n(
            rerun::components::Radius::new_ui_points(1.5),
            n,
        ))
        .with_labels(rows.label)
        .columns_of_unit_batches()
        .map_err(failed)?;
    let frames = rerun::CoordinateFrame::update_fields()
        .with_many_frame(rows.frame)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(
        entity,
        rows.times.columns(kind),
        points.chain(lines).chain(frames),
    )
    .map_err(failed)
}
