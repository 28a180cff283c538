//! Rows back into a record: [`assemble`] resolves each lookup's samples and labels by id,
//! and names what it could not resolve as gaps.

use std::collections::HashMap;

use super::{
    ENTITY_LABELS, ENTITY_LOOKUPS, ENTITY_PERTURBATION, ENTITY_RUN, ENTITY_SAMPLES, EvidenceGap,
    Header, HopRow, LabelRow, LookupRow, SampleIds, SampleRow,
};
use crate::evidence::{
    EdgeEvidence, EvidenceError, EvidenceRecord, FailureLabel, HopSource, LookupEvidence,
    OutputEvidence, SampleEvidence,
};

fn unit_of_sample(row: &SampleRow) -> SampleEvidence {
    SampleEvidence {
        stamp_ns: row.stamp_ns,
        pose: row.pose,
        linear_rows: row.linear_rows,
    }
}

/// The edge a hop used, from its sample rows; `Err(id)` names a missing sample.
fn edge_of(hop: &HopRow, samples: &HashMap<u64, SampleRow>) -> Result<EdgeEvidence, u64> {
    let get = |id: u64| samples.get(&id).ok_or(id);
    let (meta, source) = match hop.samples {
        SampleIds::One(id) => {
            let row = get(id)?;
            let sample = unit_of_sample(row);
            let source = if row.is_static {
                HopSource::Static(sample)
            } else {
                HopSource::Exact(sample)
            };
            (row, source)
        }
        SampleIds::Between {
            earlier,
            later,
            factor,
        } => {
            let (e, l) = (get(earlier)?, get(later)?);
            (
                l,
                HopSource::Between {
                    earlier: unit_of_sample(e),
                    later: unit_of_sample(l),
                    factor,
                },
            )
        }
    };
    Ok(EdgeEvidence {
        parent: meta.parent.clone(),
        child: meta.child.clone(),
        direction: hop.direction,
        unit: meta.unit,
        is_static: meta.is_static,
        authority: meta.authority.clone(),
        parent_from_child: source.value().into(),
        source,
        age_ns: hop.age_ns,
        reference: hop.reference,
    })
}

/// Rebuilds an [`EvidenceRecord`] from the evidence rows of a recording, in file order:
/// `(entity path, json)` pairs (a leading `/` on the path is fine; rows on other entities
/// are ignored). A recording cut short is read as far as it goes: rows after the cut are
/// simply absent, and a lookup whose samples are missing is left out and named in
/// [`EvidenceRecord::gaps`], as is any row that is not valid evidence.
///
/// # Errors
/// [`EvidenceError::NoHeader`] without the header row, [`EvidenceError::UnknownSchema`]
/// or [`EvidenceError::MalformedHeader`] for a header this build cannot read.
///
/// # Examples
///
/// ```
/// use frame_audit::evidence::rows::{self, RowWriter, assemble};
/// use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
/// use frame_audit::tree::FrameTree;
/// use frame_audit::Transform;
/// use frame_audit::check::Tolerances;
///
/// let tree = FrameTree::new();
/// tree.set_static_transform(
///     &Transform::builder("base_link", "camera").translation_m([0.1, 0.0, 0.3]).build()?,
/// )?;
/// let trace = tree.lookup_traced("base_link", "camera", frame_audit::tree::LookupTime::Latest)?;
/// let mut record = EvidenceRecord::new(Tolerances::default(), [0.5, 0.4, 1.0]);
/// let lookup = LookupEvidence::from_trace(&trace, QueryTime::Latest, [0.5, 0.4, 1.0], &[]);
/// record.lookups = vec![lookup.clone(), lookup];
///
/// let mut writer = RowWriter::new();
/// let mut file = vec![(rows::ENTITY_RUN, RowWriter::header(&record)?)];
/// for lookup in &record.lookups {
///     file.extend(writer.lookup(lookup)?.into_iter().map(|row| (row.entity, row.json)));
/// }
/// // One header, the static sample once, two lookup rows.
/// assert_eq!(file.len(), 4);
/// let back = assemble(file.iter().map(|(entity, json)| (*entity, json.as_str())))?;
/// assert_eq!(back, record);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn assemble<'a>(
    rows: impl IntoIterator<Item = (&'a str, &'a str)>,
) -> Result<EvidenceRecord, EvidenceError> {
    let mut header: Option<Header> = None;
    let mut samples: HashMap<u64, SampleRow> = HashMap::new();
    let mut labels: HashMap<u64, FailureLabel> = HashMap::new();
    let mut lookups = Vec::new();
    let mut perturbation = None;
    let mut gaps = Vec::new();
    let mut count = 0;
    for (index, (entity, text)) in rows.into_iter().enumerate() {
        let entity = entity.trim_start_matches('/');
        count = index + 1;
        let bad = |e: serde_json::Error| EvidenceGap::MalformedRow {
            entity: entity.to_owned(),
            row: index,
            reason: e.to_string(),
        };
        match entity {
            ENTITY_RUN if header.is_some() => gaps.push(EvidenceGap::ExtraHeader { row: index }),
            ENTITY_RUN => {
                crate::evidence::check_schema(text).map_err(|e| match e {
                    EvidenceError::Malformed { reason, .. } => {
                        EvidenceError::MalformedHeader { reason }
                    }
                    other => other,
                })?;
                header = Some(serde_json::from_str(text).map_err(|e| {
                    EvidenceError::MalformedHeader {
                        reason: e.to_string(),
                    }
                })?);
            }
            ENTITY_SAMPLES => match serde_json::from_str::<SampleRow>(text) {
                Ok(row) => {
                    samples.insert(row.id, row);
                }
                Err(e) => gaps.push(bad(e)),
            },
            ENTITY_LABELS => match serde_json::from_str::<LabelRow>(text) {
                Ok(row) => {
                    labels.insert(row.id, row.label);
                }
                Err(e) => gaps.push(bad(e)),
            },
            ENTITY_LOOKUPS => match serde_json::from_str::<LookupRow>(text) {
                Ok(row) => {
                    if let Some(lookup) = resolve(row, &samples, &labels, &mut gaps) {
                        lookups.push(lookup);
                    }
                }
                Err(e) => gaps.push(bad(e)),
            },
            ENTITY_PERTURBATION => match serde_json::from_str(text) {
                Ok(row) => perturbation = Some(row),
                Err(e) => gaps.push(bad(e)),
            },
            _ => {}
        }
    }
    let Some(header) = header else {
        return Err(EvidenceError::NoHeader { rows: count });
    };
    Ok(EvidenceRecord {
        schema_version: header.schema_version,
        frame_audit_version: header.frame_audit_version,
        configuration: header.configuration,
        seed: header.seed,
        metrics: header.metrics,
        lookups,
        perturbation,
        gaps,
    })
}

/// A lookup row with its samples and labels filled in, or `None` (and a gap) when a
/// sample is missing.
fn resolve(
    row: LookupRow,
    samples: &HashMap<u64, SampleRow>,
    labels: &HashMap<u64, FailureLabel>,
    gaps: &mut Vec<EvidenceGap>,
) -> Option<LookupEvidence> {
    let mut edges = Vec::with_capacity(row.hops.len());
    for hop in &row.hops {
        match edge_of(hop, samples) {
            Ok(edge) => edges.push(edge),
            Err(sample) => {
                gaps.push(EvidenceGap::MissingSample {
                    lookup: row.seq,
                    sample,
                });
                return None;
            }
        }
    }
    let mut failures = Vec::with_capacity(row.failures.len());
    for id in &row.failures {
        match labels.get(id) {
            Some(label) => failures.push(label.clone()),
            None => gaps.push(EvidenceGap::MissingLabel {
                lookup: row.seq,
                label: *id,
            }),
        }
    }
    Some(LookupEvidence {
        seq: row.seq,
        query: row.query,
        edges,
        output: row.output.map(|o| {
            OutputEvidence::new(o.transform, o.probe_in_source_m, o.residual_per_hop_m)
                .with_expected(o.expected_in_target_m)
        }),
        error: row.error,
        failures,
    })
}
