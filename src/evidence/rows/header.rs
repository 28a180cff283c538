//! The run's header row: the record without its lookups.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::ENTITY_RUN;
use crate::evidence::{Configuration, EvidenceRecord, MetricDefinition};

/// The record without its lookups: the row on [`ENTITY_RUN`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// As [`EvidenceRecord::schema_version`].
    pub schema_version: u32,
    /// As [`EvidenceRecord::frame_audit_version`].
    pub frame_audit_version: String,
    /// As [`EvidenceRecord::configuration`].
    pub configuration: Configuration,
    /// As [`EvidenceRecord::seed`].
    pub seed: Option<u64>,
    /// As [`EvidenceRecord::metrics`].
    pub metrics: Vec<MetricDefinition>,
}

impl Header {
    /// The header of `record`.
    pub fn of(record: &EvidenceRecord) -> Header {
        Header {
            schema_version: record.schema_version,
            frame_audit_version: record.frame_audit_version.clone(),
            configuration: record.configuration.clone(),
            seed: record.seed,
            metrics: record.metrics.clone(),
        }
    }
}
