//! The record of findings computed elsewhere and logged by the program.

use crate::check::Finding;
use crate::evidence::FailureCategory;

/// Findings computed elsewhere.
#[derive(Debug, Clone)]
pub(crate) struct FindingsRecord {
    pub(crate) findings: Vec<Finding>,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
    /// The caller's category for these findings.
    pub(crate) category: Option<FailureCategory>,
}
