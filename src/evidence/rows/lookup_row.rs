//! A lookup's row: its query, its hops (their samples by id), its outputs and its failure
//! labels by id.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::ENTITY_LOOKUPS;
#[cfg(doc)]
use crate::evidence::{EdgeEvidence, LookupEvidence, OutputEvidence};
use crate::evidence::{PoseEvidence, Query, ReferenceEvidence};
use crate::tree::HopDirection;

/// Which samples a hop used, by id.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SampleIds {
    /// One sample (a static edge's, or one at exactly the evaluation time).
    One(u64),
    /// Interpolated between two.
    Between {
        /// The earlier sample's id.
        earlier: u64,
        /// The later sample's id.
        later: u64,
        /// Position between them, 0 at `earlier`.
        factor: f64,
    },
}

/// One hop of a lookup row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopRow {
    /// Its samples.
    pub samples: SampleIds,
    /// `up` or `down`.
    pub direction: HopDirection,
    /// As [`EdgeEvidence::age_ns`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub age_ns: Option<i64>,
    /// As [`EdgeEvidence::reference`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceEvidence>,
}

/// What a lookup produced, as its row holds it: the probe point in the target frame is
/// the answer applied to the probe, so it is not stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputRow {
    /// `target_from_source`, as exact bits (see the module docs).
    #[serde(with = "crate::evidence::bits::pose")]
    pub transform: PoseEvidence,
    /// As [`OutputEvidence::probe_in_source_m`].
    pub probe_in_source_m: [f64; 3],
    /// As [`OutputEvidence::residual_per_hop_m`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub residual_per_hop_m: Vec<f64>,
    /// As [`OutputEvidence::expected_in_target_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expected_in_target_m: Option<[f64; 3]>,
}

/// One audited lookup: the row on [`ENTITY_LOOKUPS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookupRow {
    /// As [`LookupEvidence::seq`].
    pub seq: i64,
    /// As [`LookupEvidence::query`].
    pub query: Query,
    /// The hops, in the order applied.
    pub hops: Vec<HopRow>,
    /// As [`LookupEvidence::output`], without what the answer gives.
    pub output: Option<OutputRow>,
    /// As [`LookupEvidence::error`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The ids of its failure labels.
    pub failures: Vec<u64>,
}
