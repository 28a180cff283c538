//! An edge sample's row: written once, named by id by every lookup that uses it.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::ENTITY_SAMPLES;
use crate::evidence::PoseEvidence;
#[cfg(doc)]
use crate::evidence::SampleEvidence;
use crate::frame::LengthUnit;

/// One exact edge sample: the row on [`ENTITY_SAMPLES`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleRow {
    /// Its id, from 1, in the order first used.
    pub id: u64,
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// The unit the edge was declared in.
    pub unit: LengthUnit,
    /// Whether the edge holds at every time.
    pub is_static: bool,
    /// Who published it.
    pub authority: Option<String>,
    /// Its stamp, ns.
    pub stamp_ns: i64,
    /// Its value, `parent_from_child`, as exact bits (see the module docs).
    #[serde(with = "crate::evidence::bits::pose")]
    pub pose: PoseEvidence,
    /// As [`SampleEvidence::linear_rows`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_rows: Option<[[f64; 3]; 3]>,
}
