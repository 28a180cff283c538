//! The hop table: a row per hop of each audited chain, with its check values.

use rerun::RecordingStream;
use rerun::components::{Scalar, Text};

use super::super::layout;
use super::times::{StampKind, Times};
use super::{i64s, send_any};

#[derive(Default)]
pub(crate) struct HopTable {
    pub(crate) times: Times,
    pub(crate) lookup: Vec<i64>,
    pub(crate) hop: Vec<i64>,
    pub(crate) order: Vec<String>,
    pub(crate) parent: Vec<&'static str>,
    pub(crate) child: Vec<&'static str>,
    pub(crate) direction: Vec<&'static str>,
    pub(crate) unit: Vec<&'static str>,
    pub(crate) authority: Vec<String>,
    pub(crate) kind: Vec<&'static str>,
    pub(crate) edge_stamp_ns: Vec<i64>,
    pub(crate) factor: Vec<f64>,
    pub(crate) residual_m: Vec<f64>,
    pub(crate) determinant: Vec<f64>,
    pub(crate) orthonormality: Vec<f64>,
    pub(crate) translation_m: Vec<f64>,
    pub(crate) age_s: Vec<f64>,
}

pub(super) fn send_hops(rec: &RecordingStream, kind: StampKind, h: HopTable) -> Result<(), String> {
    if h.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component_from_data("lookup", i64s(h.lookup))
        .with_component_from_data("hop", i64s(h.hop))
        .with_component::<Text>("order", h.order)
        .with_component::<Text>("parent", h.parent)
        .with_component::<Text>("child", h.child)
        .with_component::<Text>("direction", h.direction)
        .with_component::<Text>("unit", h.unit)
        .with_component::<Text>("authority", h.authority)
        .with_component::<Text>("kind", h.kind)
        .with_component_from_data("edge_stamp_ns", i64s(h.edge_stamp_ns))
        .with_component::<Scalar>("factor", h.factor)
        .with_component::<Scalar>("residual_m", h.residual_m)
        .with_component::<Scalar>("determinant", h.determinant)
        .with_component::<Scalar>("orthonormality", h.orthonormality)
        .with_component::<Scalar>("translation_m", h.translation_m)
        .with_component::<Scalar>("age_s", h.age_s);
    send_any(rec, layout::HOPS, h.times.columns(kind), &values)
}
