//! How two evidence records differ: inputs, configuration, outputs, findings.

use serde::Serialize;

use super::{EvidenceRecord, LookupEvidence};

impl EvidenceRecord {
    /// How this record differs from `other`: inputs, configuration, outputs, findings.
    pub fn compare(&self, other: &EvidenceRecord) -> Comparison {
        let mut differences = Vec::new();
        // The recorder's own settings (queue, flush interval) shape the file, not the
        // results; a trigger that dropped lookups shows as a different count.
        let (a, b) = (&self.configuration, &other.configuration);
        let same_configuration = a.tolerances == b.tolerances
            && a.probe_m == b.probe_m
            && a.latency_budget_ns == b.latency_budget_ns
            && a.reference == b.reference;
        if !same_configuration || self.seed != other.seed {
            differences.push(Difference::Configuration);
        }
        if self.lookups.len() != other.lookups.len() {
            differences.push(Difference::LookupCount {
                left: self.lookups.len(),
                right: other.lookups.len(),
            });
        }
        for (index, (a, b)) in self.lookups.iter().zip(&other.lookups).enumerate() {
            if a.query != b.query || a.edges != b.edges {
                differences.push(Difference::Inputs { lookup: index });
            }
            if a.output != b.output || a.error != b.error {
                differences.push(Difference::Outputs {
                    lookup: index,
                    probe_distance_m: largest_output_difference(a, b),
                });
            }
            let checks = |l: &LookupEvidence| {
                let mut v: Vec<(String, String, String)> = l
                    .failures
                    .iter()
                    .map(|f| (f.check.clone(), f.parent.clone(), f.child.clone()))
                    .collect();
                v.sort();
                v
            };
            let (left, right) = (checks(a), checks(b));
            if left != right {
                differences.push(Difference::Findings {
                    lookup: index,
                    only_left: left
                        .iter()
                        .filter(|c| !right.contains(c))
                        .cloned()
                        .collect(),
                    only_right: right
                        .iter()
                        .filter(|c| !left.contains(c))
                        .cloned()
                        .collect(),
                });
            }
        }
        Comparison { differences }
    }
}

fn largest_output_difference(a: &LookupEvidence, b: &LookupEvidence) -> Option<f64> {
    let (a, b) = (a.output.as_ref()?, b.output.as_ref()?);
    let squared: f64 = a
        .probe_in_target_m
        .iter()
        .zip(b.probe_in_target_m)
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    Some(squared.sqrt())
}

/// One way two records differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum Difference {
    /// Tolerances, probe, budget, reference or seed differ.
    Configuration,
    /// The records hold different numbers of lookups (the rest are compared pairwise).
    LookupCount {
        /// Lookups in the left record.
        left: usize,
        /// Lookups in the right record.
        right: usize,
    },
    /// Lookup `lookup` asked something else or used other edges.
    Inputs {
        /// Its index.
        lookup: usize,
    },
    /// Lookup `lookup` produced another answer.
    Outputs {
        /// Its index.
        lookup: usize,
        /// How far apart the two answers put the probe point in the target frame, metres.
        probe_distance_m: Option<f64>,
    },
    /// Lookup `lookup` has findings (check, parent, child) only one side has.
    Findings {
        /// Its index.
        lookup: usize,
        /// Findings only in the left record.
        only_left: Vec<(String, String, String)>,
        /// Findings only in the right record.
        only_right: Vec<(String, String, String)>,
    },
}

/// The result of [`EvidenceRecord::compare`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Every difference found, in lookup order.
    pub differences: Vec<Difference>,
}

impl Comparison {
    /// `true` when the two records are the same run.
    pub fn is_equal(&self) -> bool {
        self.differences.is_empty()
    }

    /// `true` when both were made on the same inputs and configuration.
    pub fn same_inputs_and_configuration(&self) -> bool {
        !self.differences.iter().any(|d| {
            matches!(
                d,
                Difference::Configuration
                    | Difference::LookupCount { .. }
                    | Difference::Inputs { .. }
            )
        })
    }
}
