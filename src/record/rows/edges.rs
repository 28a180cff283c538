//! An edge's rows: its `Transform3D` values, and the metadata of its inserts.

use rerun::RecordingStream;
use rerun::components::Text;

use super::super::layout;
use super::times::{StampKind, Times};
use super::{failed, i64s, send_any};
use crate::frame::FrameId;

/// An edge's `Transform3D` rows (from inserts and from lookup hops), and the metadata rows
/// of its inserts (a hop's metadata is in the hop table already).
#[derive(Default)]
pub(crate) struct EdgeRows {
    pub(crate) times: Times,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) translation: Vec<[f32; 3]>,
    pub(crate) columns_major: Vec<[f32; 9]>,
    pub(crate) inserts: Times,
    pub(crate) insert_parent: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) authority: Vec<String>,
    pub(crate) kind: Vec<&'static str>,
    pub(crate) edge_stamp_ns: Vec<i64>,
}

pub(super) fn send_edge(
    rec: &RecordingStream,
    kind: StampKind,
    child: FrameId,
    rows: EdgeRows,
) -> Result<(), String> {
    let entity = layout::tree_entity(child);
    if !rows.inserts.is_empty() {
        let n = rows.inserts.len();
        let metadata = rerun::AnyValues::default()
            .with_component::<Text>("parent", rows.insert_parent)
            .with_component::<Text>("child", std::iter::repeat_n(child.as_str(), n))
            .with_component::<Text>("unit", rows.unit)
            .with_component::<Text>("authority", rows.authority)
            .with_component::<Text>("kind", rows.kind)
            .with_component_from_data("edge_stamp_ns", i64s(rows.edge_stamp_ns));
        send_any(rec, entity.clone(), rows.inserts.columns(kind), &metadata)?;
    }
    let transforms = rerun::Transform3D::update_fields()
        .with_many_translation(rows.translation)
        .with_many_mat3x3(rows.columns_major.into_iter().map(rerun::datatypes::Mat3x3))
        .with_many_parent_frame(rows.parent)
        .with_many_child_frame(rows.child)
        .columns_of_unit_batches()
        .map_err(failed)?;
    rec.send_columns(entity, rows.times.columns(kind), transforms)
        .map_err(failed)
}
