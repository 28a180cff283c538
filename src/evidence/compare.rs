//! How two evidence records differ: inputs, configuration, outputs, findings.
//!
//! Lookups are paired by what they asked (kind, target, source, time), not by position:
//! two runs of one program may record the same lookups in another order, or one more. A
//! lookup is named by its number, its 1-based position among the lookups of its record
//! in recorded order (#1 is the first), on each side.

use std::collections::{BTreeMap, VecDeque};

use serde::Serialize;

use super::{EdgeEvidence, EvidenceRecord, LookupEvidence, PoseEvidence, QueryTime, lookup_number};

/// What pairs two lookups: the call, the frames and the time asked for (and, for time
/// travel, the source side's time and the fixed frame). The times a lookup was evaluated
/// and checked at are outputs of the tree, compared once paired.
/// A time as a key: `None` for `latest`.
type PairingKey = (
    String,
    String,
    String,
    Option<i64>,
    Option<(Option<i64>, String)>,
);

fn time_key(time: QueryTime) -> Option<i64> {
    match time {
        QueryTime::Latest => None,
        QueryTime::At(ns) => Some(ns),
    }
}

fn pairing_key(lookup: &LookupEvidence) -> PairingKey {
    let q = &lookup.query;
    (
        q.kind.clone(),
        q.target.clone(),
        q.source.clone(),
        time_key(q.time),
        q.time_travel
            .as_ref()
            .map(|t| (time_key(t.source_time), t.fixed.clone())),
    )
}

/// The `n`-th lookups of the two records that asked the same thing: the k-th lookup on the
/// left with a query pairs with the k-th on the right with the same query.
fn pair_lookups(
    left: &[LookupEvidence],
    right: &[LookupEvidence],
) -> (Vec<LookupPair>, Vec<usize>, Vec<usize>) {
    let mut waiting: BTreeMap<PairingKey, VecDeque<usize>> = BTreeMap::new();
    for (index, lookup) in right.iter().enumerate() {
        waiting
            .entry(pairing_key(lookup))
            .or_default()
            .push_back(index);
    }
    let mut pairs = Vec::new();
    let mut left_only = Vec::new();
    for (index, lookup) in left.iter().enumerate() {
        match waiting
            .get_mut(&pairing_key(lookup))
            .and_then(VecDeque::pop_front)
        {
            Some(r) => pairs.push(LookupPair {
                left: lookup_number(index),
                right: lookup_number(r),
            }),
            None => left_only.push(lookup_number(index)),
        }
    }
    let mut right_only: Vec<usize> = waiting.into_values().flatten().map(lookup_number).collect();
    right_only.sort_unstable();
    (pairs, left_only, right_only)
}

impl EvidenceRecord {
    /// How this record differs from `other`: inputs, configuration, outputs, findings,
    /// with the lookups paired by query.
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
        let (pairs, left_only, right_only) = pair_lookups(&self.lookups, &other.lookups);
        if !left_only.is_empty() || !right_only.is_empty() {
            differences.push(Difference::Unpaired {
                left_only: left_only.clone(),
                right_only: right_only.clone(),
            });
        }
        for pair in &pairs {
            let (a, b) = (&self.lookups[pair.left - 1], &other.lookups[pair.right - 1]);
            compare_pair(*pair, a, b, &mut differences);
        }
        Comparison {
            differences,
            pairs,
            left_only,
            right_only,
        }
    }
}

fn compare_pair(
    pair: LookupPair,
    a: &LookupEvidence,
    b: &LookupEvidence,
    differences: &mut Vec<Difference>,
) {
    let edges = edge_changes(&a.edges, &b.edges);
    if a.query != b.query || a.edges != b.edges {
        differences.push(Difference::Inputs {
            lookup: pair.left,
            right_lookup: pair.right,
            edges: edges.clone(),
        });
    }
    if a.output != b.output || a.error != b.error {
        differences.push(Difference::Outputs {
            lookup: pair.left,
            right_lookup: pair.right,
            probe_distance_m: largest_output_difference(a, b),
            edges,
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
            lookup: pair.left,
            right_lookup: pair.right,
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

/// The edges of two paired lookups that differ, matched by (parent, child).
fn edge_changes(left: &[EdgeEvidence], right: &[EdgeEvidence]) -> Vec<EdgeChange> {
    let find = |edges: &[EdgeEvidence], e: &EdgeEvidence| {
        edges
            .iter()
            .find(|o| o.parent == e.parent && o.child == e.child)
            .cloned()
    };
    let mut changes = Vec::new();
    for a in left {
        match find(right, a) {
            None => changes.push(EdgeChange::one_sided(a, EdgeSide::LeftOnly)),
            Some(b) if &b != a => changes.push(EdgeChange::between(a, &b)),
            Some(_) => {}
        }
    }
    for b in right {
        if find(left, b).is_none() {
            changes.push(EdgeChange::one_sided(b, EdgeSide::RightOnly));
        }
    }
    changes
}

/// Which sides hold an edge that differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeSide {
    /// Both lookups used the edge, with something different about it.
    Both,
    /// Only the left lookup's chain holds it.
    LeftOnly,
    /// Only the right lookup's chain holds it.
    RightOnly,
}

/// One edge of a pair of lookups that differs between the two records.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeChange {
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// Whether both chains hold it.
    pub side: EdgeSide,
    /// What differs, by the evidence's field names (`parent_from_child`, `unit`, `source`,
    /// `age_ns`, ...); empty for an edge on one side only.
    pub fields: Vec<&'static str>,
    /// How far apart the two values put the child's origin in the parent frame, metres,
    /// when the value differs.
    pub translation_apart_m: Option<f64>,
    /// The angle of the rotation between the two values, radians, when the value differs.
    pub rotation_apart_rad: Option<f64>,
}

impl EdgeChange {
    fn one_sided(edge: &EdgeEvidence, side: EdgeSide) -> EdgeChange {
        EdgeChange {
            parent: edge.parent.clone(),
            child: edge.child.clone(),
            side,
            fields: Vec::new(),
            translation_apart_m: None,
            rotation_apart_rad: None,
        }
    }

    fn between(a: &EdgeEvidence, b: &EdgeEvidence) -> EdgeChange {
        let mut fields = Vec::new();
        let mut differs = |differs: bool, name: &'static str| {
            if differs {
                fields.push(name);
            }
        };
        differs(
            a.parent_from_child != b.parent_from_child,
            "parent_from_child",
        );
        differs(a.unit != b.unit, "unit");
        differs(a.direction != b.direction, "direction");
        differs(a.is_static != b.is_static, "is_static");
        differs(a.authority != b.authority, "authority");
        differs(a.source != b.source, "source");
        differs(a.age_ns != b.age_ns, "age_ns");
        differs(a.reference != b.reference, "reference");
        let value_differs = a.parent_from_child != b.parent_from_child;
        EdgeChange {
            parent: a.parent.clone(),
            child: a.child.clone(),
            side: EdgeSide::Both,
            fields,
            translation_apart_m: value_differs
                .then(|| translation_apart_m(&a.parent_from_child, &b.parent_from_child)),
            rotation_apart_rad: value_differs
                .then(|| rotation_apart_rad(&a.parent_from_child, &b.parent_from_child)),
        }
    }
}

fn translation_apart_m(a: &PoseEvidence, b: &PoseEvidence) -> f64 {
    a.translation_m
        .iter()
        .zip(b.translation_m)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The angle of `a`'s rotation relative to `b`'s: `2 acos |<qa, qb>|` (a quaternion and its
/// negation are one rotation).
fn rotation_apart_rad(a: &PoseEvidence, b: &PoseEvidence) -> f64 {
    let dot: f64 = a
        .quat_xyzw
        .iter()
        .zip(b.quat_xyzw)
        .map(|(x, y)| x * y)
        .sum();
    2.0 * dot.abs().min(1.0).acos()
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

/// Two lookups, one per record, that asked the same thing; each named by its number in its
/// own record (1-based, in recorded order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct LookupPair {
    /// Its number in the left record.
    pub left: usize,
    /// Its number in the right record.
    pub right: usize,
}

/// One way two records differ. Lookups are named by their numbers (1-based, in recorded
/// order): `lookup` in the left record, `right_lookup` in the right one.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum Difference {
    /// Tolerances, probe, budget, reference or seed differ.
    Configuration,
    /// The records hold different numbers of lookups.
    LookupCount {
        /// Lookups in the left record.
        left: usize,
        /// Lookups in the right record.
        right: usize,
    },
    /// Lookups that asked something the other record never asked (or asked fewer times).
    Unpaired {
        /// Their numbers in the left record.
        left_only: Vec<usize>,
        /// Their numbers in the right record.
        right_only: Vec<usize>,
    },
    /// A pair of lookups evaluated at other times or through other edges.
    Inputs {
        /// Its number in the left record.
        lookup: usize,
        /// Its number in the right record.
        right_lookup: usize,
        /// The edges that differ.
        edges: Vec<EdgeChange>,
    },
    /// A pair of lookups produced other answers.
    Outputs {
        /// Its number in the left record.
        lookup: usize,
        /// Its number in the right record.
        right_lookup: usize,
        /// How far apart the two answers put the probe point in the target frame, metres.
        probe_distance_m: Option<f64>,
        /// The edges whose values (or anything else) differ: the answers' cause, when the
        /// list is not empty.
        edges: Vec<EdgeChange>,
    },
    /// A pair of lookups has findings (check, parent, child) only one side has.
    Findings {
        /// Its number in the left record.
        lookup: usize,
        /// Its number in the right record.
        right_lookup: usize,
        /// Findings only in the left record.
        only_left: Vec<(String, String, String)>,
        /// Findings only in the right record.
        only_right: Vec<(String, String, String)>,
    },
}

/// The result of [`EvidenceRecord::compare`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Every difference found, in the left record's lookup order.
    pub differences: Vec<Difference>,
    /// The lookups paired by query, in the left record's order.
    pub pairs: Vec<LookupPair>,
    /// The numbers of the left record's lookups with no counterpart on the right.
    pub left_only: Vec<usize>,
    /// The numbers of the right record's lookups with no counterpart on the left.
    pub right_only: Vec<usize>,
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
                    | Difference::Unpaired { .. }
                    | Difference::Inputs { .. }
            )
        })
    }
}
