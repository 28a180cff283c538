//! A failure label's row: each distinct label written once, named by id.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::ENTITY_LABELS;
use crate::evidence::FailureLabel;

/// One distinct failure label: the row on [`ENTITY_LABELS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelRow {
    /// Its id, from 1.
    pub id: u64,
    /// The label.
    pub label: FailureLabel,
}
