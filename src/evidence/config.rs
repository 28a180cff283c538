//! How a run was configured, and what its numbers mean.

use serde::{Deserialize, Serialize};

use crate::check::Tolerances;

/// How the checks were configured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Configuration {
    /// Every tolerance the checks used.
    pub tolerances: Tolerances,
    /// The probe point pushed through each chain, in its source frame, metres.
    pub probe_m: [f64; 3],
    /// The latency budget: the largest age a dynamic edge may have at the query time, ns.
    pub latency_budget_ns: i64,
    /// What the per-hop residual was measured against (`"nominal tree"`), if anything.
    pub reference: Option<String>,
    /// The recorder's options, when a recorder made the record.
    #[serde(default)]
    pub recorder: Option<RecorderSettings>,
}

/// The recorder options that shape what a recording holds (the tolerances, probe and
/// reference are in [`Configuration`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecorderSettings {
    /// Records the queue held before new ones were dropped.
    pub queue_capacity: usize,
    /// How often buffered rows were sent, ms.
    pub flush_interval_ms: u64,
    /// How long a flush waited for the sink, ms.
    pub flush_timeout_ms: u64,
    /// The triggered mode's window (records kept before and written after a problem),
    /// when only the records around problems were written.
    pub trigger: Option<[usize; 2]>,
    /// The file-size cap, bytes.
    pub max_file_bytes: Option<u64>,
    /// The frame the 3D view rendered in.
    pub world_frame: Option<String>,
    /// The Rerun application id.
    pub application_id: String,
}

/// What a reported number means: its name, unit, frame and definition.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricDefinition {
    /// The field it names (`residual_per_hop_m`).
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// The frame it is measured in.
    pub frame: String,
    /// What it is.
    pub definition: String,
}

/// The metric definitions every record carries.
pub(crate) fn standard_metrics() -> Vec<MetricDefinition> {
    let metric = |name: &str, unit: &str, frame: &str, definition: &str| MetricDefinition {
        name: name.to_owned(),
        unit: unit.to_owned(),
        frame: frame.to_owned(),
        definition: definition.to_owned(),
    };
    vec![
        metric(
            "residual_per_hop_m",
            "m",
            "the into-frame of hop k",
            "distance between the probe point pushed through the first k hops of the chain \
             and through the same hops of the reference chain (configuration.reference)",
        ),
        metric(
            "probe_in_target_m",
            "m",
            "the query's target frame",
            "the probe point (probe_in_source_m, in the source frame) mapped by the \
             lookup's answer",
        ),
        metric(
            "age_ns",
            "ns",
            "-",
            "the time the stamps were checked at (query.checked_at_ns) minus the time the \
             edge's value holds at; none for a static edge",
        ),
    ]
}
