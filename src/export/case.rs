//! The case an export hands on: the record's tree lookups that have an answer, each with
//! its exact edges, checked once for what tf2 and ROS time cannot hold.

use crate::evidence::{EvidenceRecord, HopSource, LookupEvidence, SampleEvidence, lookup_number};
use crate::tree::Pose;

use super::ExportError;

/// The calls a tree answers, by the name recordings give them (the ones `replay`
/// rebuilds a tree for): tf2 can be asked each of them.
const TREE_KINDS: [&str; 6] = [
    "lookup",
    "lookup_pose",
    "lookup_traced",
    "lookup_at_times",
    "lookup_wait",
    "can_transform",
];

/// The largest stamp ROS time holds: `builtin_interfaces/Time` has `int32` seconds (and
/// ROS 1's `uint32` seconds hold it too), so the case plays in both.
const MAX_STAMP_NS: i64 = (1_i64 << 31) * 1_000_000_000 - 1;

/// One lookup of the case.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportedLookup {
    /// Its number in the record (#1 is the first), as `inspect` and `replay` number it.
    pub number: usize,
    /// The lookup as recorded.
    pub lookup: LookupEvidence,
    /// The direction vector asked, in the source frame (a unit vector): the source
    /// frame's z axis (a camera optical frame's viewing axis), or its x axis when the
    /// probe point lies on z, so that the point and the direction test different axes.
    pub direction_in_source: [f64; 3],
    /// The direction in the target frame as frame-audit's answer turns it (the recorded
    /// `target_from_source` rotation applied by frame-audit's own arithmetic).
    pub direction_in_target: [f64; 3],
}

/// A record of the evidence that is not exported, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotExported {
    /// Its number in the record.
    pub number: usize,
    /// Its call (`check`, `lookup`, ...).
    pub kind: String,
    /// Why tf2 is not asked it.
    pub reason: String,
}

/// The lookups of a record that tf2 can be asked, and the records it cannot.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The tree lookups with an answer, in record order.
    pub lookups: Vec<ExportedLookup>,
    /// The other records, in record order.
    pub not_exported: Vec<NotExported>,
}

fn why_not(lookup: &LookupEvidence) -> Option<String> {
    let kind = lookup.query.kind.as_str();
    if !TREE_KINDS.contains(&kind) {
        return Some(format!(
            "`{kind}`: the caller's own transforms or findings, not a tree lookup"
        ));
    }
    if lookup.output.is_none() || lookup.edges.is_empty() {
        return Some(match &lookup.error {
            Some(error) => format!("it failed ({error}): no answer to compare"),
            None => "it used no edges".to_owned(),
        });
    }
    None
}

fn samples(source: &HopSource) -> Vec<SampleEvidence> {
    match *source {
        HopSource::Static(s) | HopSource::Exact(s) => vec![s],
        HopSource::Between { earlier, later, .. } => vec![earlier, later],
    }
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Refuses what tf2, SciPy or a ROS message cannot hold: a number that is not finite, a
/// stamp outside ROS time.
fn validate(number: usize, lookup: &LookupEvidence) -> Result<(), ExportError> {
    for edge in &lookup.edges {
        let bad = |stamp_ns: i64, field: &'static str, values: &[f64]| ExportError::NonFinite {
            lookup: number,
            parent: edge.parent.clone(),
            child: edge.child.clone(),
            stamp_ns,
            field,
            values: values.to_vec(),
        };
        for sample in samples(&edge.source) {
            if !finite(&sample.pose.quat_xyzw) {
                return Err(bad(sample.stamp_ns, "quat_xyzw", &sample.pose.quat_xyzw));
            }
            if !finite(&sample.pose.translation_m) {
                return Err(bad(
                    sample.stamp_ns,
                    "translation_m",
                    &sample.pose.translation_m,
                ));
            }
            if !(0..=MAX_STAMP_NS).contains(&sample.stamp_ns) {
                return Err(ExportError::StampOutOfRange {
                    lookup: number,
                    parent: edge.parent.clone(),
                    child: edge.child.clone(),
                    stamp_ns: sample.stamp_ns,
                });
            }
        }
        if let HopSource::Between { later, factor, .. } = edge.source
            && !factor.is_finite()
        {
            return Err(bad(later.stamp_ns, "factor", &[factor]));
        }
    }
    if let Some(output) = &lookup.output {
        let at = lookup.query.evaluated_at_ns.unwrap_or_default();
        let first = lookup.edges.first();
        let bad = |field: &'static str, values: &[f64]| ExportError::NonFinite {
            lookup: number,
            parent: first.map(|e| e.parent.clone()).unwrap_or_default(),
            child: first.map(|e| e.child.clone()).unwrap_or_default(),
            stamp_ns: at,
            field,
            values: values.to_vec(),
        };
        if !finite(&output.probe_in_source_m) {
            return Err(bad("probe point", &output.probe_in_source_m));
        }
        if !finite(&output.probe_in_target_m) {
            return Err(bad("answer's point", &output.probe_in_target_m));
        }
        if !finite(&output.transform.quat_xyzw) || !finite(&output.transform.translation_m) {
            return Err(bad("answer's transform", &output.transform.quat_xyzw));
        }
    }
    Ok(())
}

/// The source frame's z axis, or its x axis when the probe lies on z (within a
/// thousandth of its length), so the direction and the point are not the same test.
fn direction_for(probe_m: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = probe_m;
    let off_axis = (x * x + y * y).sqrt();
    let length = (off_axis * off_axis + z * z).sqrt();
    if length > 0.0 && off_axis <= 1e-3 * length {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    }
}

impl Case {
    /// The case of `record`: every tree lookup with an answer (the others listed with
    /// the reason), each checked for what tf2 and ROS time cannot hold.
    ///
    /// # Errors
    ///
    /// [`ExportError::NoLookups`] when the record holds no tree lookup with an answer;
    /// [`ExportError::NonFinite`] for a sample, a factor or an answer with a number that
    /// is not finite; [`ExportError::StampOutOfRange`] for a sample ROS time cannot
    /// hold. Each names the lookup, the edge and the numbers.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::check::Tolerances;
    /// use frame_audit::evidence::EvidenceRecord;
    /// use frame_audit::export::{Case, ExportError};
    /// let empty = EvidenceRecord::new(Tolerances::default(), [0.0; 3]);
    /// assert!(matches!(Case::of(&empty), Err(ExportError::NoLookups { records: 0, .. })));
    /// ```
    pub fn of(record: &EvidenceRecord) -> Result<Case, ExportError> {
        let mut case = Case {
            lookups: Vec::new(),
            not_exported: Vec::new(),
        };
        for (index, lookup) in record.lookups.iter().enumerate() {
            let number = lookup_number(index);
            if let Some(reason) = why_not(lookup) {
                case.not_exported.push(NotExported {
                    number,
                    kind: lookup.query.kind.clone(),
                    reason,
                });
                continue;
            }
            validate(number, lookup)?;
            let Some(output) = &lookup.output else {
                continue; // why_not refused it
            };
            let direction_in_source = direction_for(output.probe_in_source_m);
            let direction_in_target = Pose::from(output.transform).rotate(direction_in_source);
            case.lookups.push(ExportedLookup {
                number,
                lookup: lookup.clone(),
                direction_in_source,
                direction_in_target,
            });
        }
        if case.lookups.is_empty() {
            return Err(ExportError::NoLookups {
                records: record.lookups.len(),
                kinds: kinds(&case.not_exported),
            });
        }
        Ok(case)
    }
}

/// `3 check, 1 lookup (failed)` style counts of what was not exported.
fn kinds(not_exported: &[NotExported]) -> String {
    if not_exported.is_empty() {
        return "none".to_owned();
    }
    let mut counts: Vec<(String, usize)> = Vec::new();
    for n in not_exported {
        let label = if TREE_KINDS.contains(&n.kind.as_str()) {
            format!("{} without an answer", n.kind)
        } else {
            n.kind.clone()
        };
        match counts.iter_mut().find(|(k, _)| *k == label) {
            Some((_, c)) => *c += 1,
            None => counts.push((label, 1)),
        }
    }
    counts
        .iter()
        .map(|(k, c)| format!("{c} {k}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_direction_is_z_unless_the_probe_lies_on_z() {
        assert_eq!(direction_for([0.5, 0.05, 2.0]), [0.0, 0.0, 1.0]);
        assert_eq!(direction_for([0.0, 0.0, 2.0]), [1.0, 0.0, 0.0]);
        assert_eq!(direction_for([0.0, 0.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(direction_for([1.0, 0.0, 0.0]), [0.0, 0.0, 1.0]);
    }
}
