//! The lookup table: a row per audited lookup, chain, composition or check.

use rerun::RecordingStream;
use rerun::components::{Scalar, Text};

use super::super::layout;
use super::times::{StampKind, Times};
use super::{i64s, send_any};

#[derive(Default)]
pub(crate) struct LookupRows {
    pub(crate) times: Times,
    pub(crate) kind: Vec<&'static str>,
    pub(crate) target: Vec<&'static str>,
    pub(crate) source: Vec<&'static str>,
    pub(crate) hops: Vec<i64>,
    pub(crate) final_residual_m: Vec<f64>,
    pub(crate) findings: Vec<i64>,
    pub(crate) worst: Vec<&'static str>,
    pub(crate) error: Vec<String>,
    /// The first hop (application order, from 1) whose residual leaves the tolerance or
    /// whose edge a finding names; 0 when none.
    pub(crate) faulty_hop: Vec<i64>,
    /// That hop's `parent_from_child` name, or empty.
    pub(crate) faulty_edge: Vec<String>,
}

pub(super) fn send_lookups(
    rec: &RecordingStream,
    kind: StampKind,
    l: LookupRows,
) -> Result<(), String> {
    if l.times.is_empty() {
        return Ok(());
    }
    let values = rerun::AnyValues::default()
        .with_component::<Text>("kind", l.kind)
        .with_component::<Text>("target", l.target)
        .with_component::<Text>("source", l.source)
        .with_component_from_data("hops", i64s(l.hops))
        .with_component::<Scalar>("final_residual_m", l.final_residual_m)
        .with_component_from_data("findings", i64s(l.findings))
        .with_component::<Text>("worst", l.worst)
        .with_component::<Text>("error", l.error)
        .with_component_from_data("faulty_hop", i64s(l.faulty_hop))
        .with_component::<Text>("faulty_edge", l.faulty_edge);
    send_any(rec, layout::LOOKUPS, l.times.columns(kind), &values)
}
