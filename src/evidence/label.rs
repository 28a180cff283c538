//! Failure labels: every finding of a lookup, with the caller's category when one is given.

use serde::{Deserialize, Serialize};

use crate::check::Finding;

/// The category of a failure, from the source method's list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCategory {
    /// The robot saw the world wrong.
    Perception,
    /// The robot's estimate of its own state was wrong.
    State,
    /// The plan was wrong.
    Planning,
    /// The execution was wrong.
    Control,
    /// The measurement of success was wrong.
    Evaluation,
}

impl FailureCategory {
    /// Every category, in the source method's order.
    pub const ALL: [FailureCategory; 5] = [
        FailureCategory::Perception,
        FailureCategory::State,
        FailureCategory::Planning,
        FailureCategory::Control,
        FailureCategory::Evaluation,
    ];
}

/// One finding, as a failure label.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailureLabel {
    /// The check's name (`unit_plausibility`, ...).
    pub check: String,
    /// `info`, `warn` or `error`.
    pub severity: String,
    /// The edge's parent (the into-frame of the subject).
    pub parent: String,
    /// The edge's child (the from-frame of the subject).
    pub child: String,
    /// The edge's index in the chain (composition order), for an edge finding.
    pub hop: Option<usize>,
    /// The time the finding refers to, ns.
    pub stamp_ns: i64,
    /// The measured value (none when it is not a finite number).
    pub measured: Option<f64>,
    /// The threshold it was compared with (none when it is not a finite number).
    pub threshold: Option<f64>,
    /// What happened and what to do.
    pub message: String,
    /// The caller's category, when one was given.
    pub category: Option<FailureCategory>,
}

/// JSON has no NaN or infinity: a number that is not finite is written as absent.
fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

impl FailureLabel {
    /// The label of `finding`, in `category` when the caller gave one.
    pub fn of(finding: &Finding, category: Option<FailureCategory>) -> FailureLabel {
        FailureLabel {
            check: finding.check.name().to_owned(),
            severity: finding.severity.to_string(),
            parent: finding.subject.into.as_str().to_owned(),
            child: finding.subject.from.as_str().to_owned(),
            hop: finding.hop,
            stamp_ns: finding.stamp.nanos(),
            measured: finite(finding.measured),
            threshold: finite(finding.threshold),
            message: finding.message.clone(),
            category,
        }
    }
}

impl From<&Finding> for FailureLabel {
    fn from(finding: &Finding) -> Self {
        FailureLabel::of(finding, None)
    }
}
