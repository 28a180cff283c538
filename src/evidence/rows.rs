//! The evidence as a recording holds it: one JSON string per row, on three entities, so a
//! recording stays small (each edge sample written once, lookups naming samples by id,
//! a repeated finding written once and named by id).
//!
//! - [`ENTITY_RUN`]: once, first: the record's header ([`Header`]) with no lookups.
//! - [`ENTITY_SAMPLES`]: each exact edge sample ([`SampleRow`]), the first time a
//!   lookup uses it.
//! - [`ENTITY_LABELS`]: each distinct failure label ([`LabelRow`]), the first time a lookup
//!   has it.
//! - [`ENTITY_LOOKUPS`]: one row per audited lookup ([`LookupRow`]): query, outputs,
//!   per-hop ages and references, and the ids of its samples and labels.
//!
//! Poses in rows are exact f64 bits in base64 (75 characters for the seven numbers where
//! decimals take about 150: at one row per lookup, these digits are most of the bytes);
//! the standalone JSON writes decimals.
//!
//! [`RowWriter`] turns lookups into rows; [`assemble`] turns rows back into an
//! [`EvidenceRecord`].

use std::collections::{HashMap, VecDeque};

use serde::{Deserialize, Serialize};

use super::{
    Configuration, EdgeEvidence, EvidenceError, EvidenceRecord, FailureLabel, HopSource,
    LookupEvidence, MetricDefinition, OutputEvidence, PoseEvidence, Query, ReferenceEvidence,
    SampleEvidence,
};
use crate::frame::LengthUnit;
use crate::tree::HopDirection;

/// The run's header row.
pub const ENTITY_RUN: &str = "frame_audit/evidence/run";
/// The edge samples, each once.
pub const ENTITY_SAMPLES: &str = "frame_audit/evidence/samples";
/// The failure labels, each distinct one once.
pub const ENTITY_LABELS: &str = "frame_audit/evidence/labels";
/// One row per audited lookup.
pub const ENTITY_LOOKUPS: &str = "frame_audit/evidence/lookups";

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
    #[serde(with = "super::bits::pose")]
    pub pose: PoseEvidence,
    /// As [`SampleEvidence::linear_rows`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_rows: Option<[[f64; 3]; 3]>,
}

/// One distinct failure label: the row on [`ENTITY_LABELS`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelRow {
    /// Its id, from 1.
    pub id: u64,
    /// The label.
    pub label: FailureLabel,
}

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
    #[serde(with = "super::bits::pose")]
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

/// The recent samples of one edge, newest last, with their ids.
type EdgeSamples = VecDeque<(SampleEvidence, u64)>;

/// Samples remembered per edge: a lookup uses its edges' newest samples, so a short
/// memory finds nearly every repeat while a long run's memory stays bounded. A sample
/// forgotten and used again is written again, under a new id (harmless).
const SAMPLES_REMEMBERED_PER_EDGE: usize = 64;
/// Distinct labels remembered before the memory starts over (same trade-off).
const LABELS_REMEMBERED: usize = 4096;

/// The identity of an edge, apart from its samples.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct EdgeKey {
    parent: String,
    child: String,
    unit: LengthUnit,
    is_static: bool,
    authority: Option<String>,
}

/// One row of evidence, ready to log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    /// The entity it goes on ([`ENTITY_SAMPLES`], [`ENTITY_LABELS`] or
    /// [`ENTITY_LOOKUPS`]).
    pub entity: &'static str,
    /// The row's JSON.
    pub json: String,
}

/// Turns lookups into rows, writing each sample and label once.
#[derive(Debug, Default)]
pub struct RowWriter {
    samples: HashMap<EdgeKey, EdgeSamples>,
    next_sample: u64,
    labels: HashMap<String, u64>,
    next_label: u64,
}

fn json(value: &impl Serialize) -> Result<String, EvidenceError> {
    serde_json::to_string(value).map_err(|e| EvidenceError::Write {
        reason: e.to_string(),
    })
}

/// Bit-for-bit equality: `0.0` and `-0.0` are different samples here.
fn same_sample(a: &SampleEvidence, b: &SampleEvidence) -> bool {
    let bits = |s: &SampleEvidence| {
        let mut all = [0_u64; 7];
        for (slot, value) in all
            .iter_mut()
            .zip(s.pose.quat_xyzw.iter().chain(&s.pose.translation_m))
        {
            *slot = value.to_bits();
        }
        all
    };
    let rows = |s: &SampleEvidence| s.linear_rows.map(|r| r.map(|row| row.map(f64::to_bits)));
    a.stamp_ns == b.stamp_ns && bits(a) == bits(b) && rows(a) == rows(b)
}

impl RowWriter {
    /// A writer that has written nothing.
    pub fn new() -> RowWriter {
        RowWriter::default()
    }

    /// The header row of `record` (its lookups are not written).
    ///
    /// # Errors
    /// [`EvidenceError::Write`] when a number in the configuration is not finite.
    pub fn header(record: &EvidenceRecord) -> Result<String, EvidenceError> {
        json(&Header::of(record))
    }

    fn sample_id(
        &mut self,
        edge: &EdgeEvidence,
        sample: &SampleEvidence,
        rows: &mut Vec<Row>,
    ) -> Result<u64, EvidenceError> {
        let key = EdgeKey {
            parent: edge.parent.clone(),
            child: edge.child.clone(),
            unit: edge.unit,
            is_static: edge.is_static,
            authority: edge.authority.clone(),
        };
        let known = self.samples.entry(key).or_default();
        if let Some((_, id)) = known.iter().rev().find(|(s, _)| same_sample(s, sample)) {
            return Ok(*id);
        }
        self.next_sample += 1;
        let id = self.next_sample;
        rows.push(Row {
            entity: ENTITY_SAMPLES,
            json: json(&SampleRow {
                id,
                parent: edge.parent.clone(),
                child: edge.child.clone(),
                unit: edge.unit,
                is_static: edge.is_static,
                authority: edge.authority.clone(),
                stamp_ns: sample.stamp_ns,
                pose: sample.pose,
                linear_rows: sample.linear_rows,
            })?,
        });
        if known.len() == SAMPLES_REMEMBERED_PER_EDGE {
            known.pop_front();
        }
        known.push_back((*sample, id));
        Ok(id)
    }

    fn label_id(
        &mut self,
        label: &FailureLabel,
        rows: &mut Vec<Row>,
    ) -> Result<u64, EvidenceError> {
        let text = json(label)?;
        if let Some(id) = self.labels.get(&text) {
            return Ok(*id);
        }
        if self.labels.len() == LABELS_REMEMBERED {
            self.labels.clear();
        }
        self.next_label += 1;
        let id = self.next_label;
        rows.push(Row {
            entity: ENTITY_LABELS,
            json: json(&LabelRow {
                id,
                label: label.clone(),
            })?,
        });
        self.labels.insert(text, id);
        Ok(id)
    }

    /// The rows of one lookup, in the order they must be written: samples and labels not
    /// written before, then the lookup row.
    ///
    /// # Errors
    /// [`EvidenceError::Write`] when a number is not finite (JSON has no NaN).
    pub fn lookup(&mut self, lookup: &LookupEvidence) -> Result<Vec<Row>, EvidenceError> {
        let mut rows = Vec::new();
        let mut hops = Vec::with_capacity(lookup.edges.len());
        for edge in &lookup.edges {
            let samples = match &edge.source {
                HopSource::Static(s) | HopSource::Exact(s) => {
                    SampleIds::One(self.sample_id(edge, s, &mut rows)?)
                }
                HopSource::Between {
                    earlier,
                    later,
                    factor,
                } => SampleIds::Between {
                    earlier: self.sample_id(edge, earlier, &mut rows)?,
                    later: self.sample_id(edge, later, &mut rows)?,
                    factor: *factor,
                },
            };
            hops.push(HopRow {
                samples,
                direction: edge.direction,
                age_ns: edge.age_ns,
                reference: edge.reference,
            });
        }
        let failures = lookup
            .failures
            .iter()
            .map(|label| self.label_id(label, &mut rows))
            .collect::<Result<Vec<u64>, EvidenceError>>()?;
        rows.push(Row {
            entity: ENTITY_LOOKUPS,
            json: json(&LookupRow {
                seq: lookup.seq,
                query: lookup.query.clone(),
                hops,
                output: lookup.output.as_ref().map(|o| OutputRow {
                    transform: o.transform,
                    probe_in_source_m: o.probe_in_source_m,
                    residual_per_hop_m: o.residual_per_hop_m.clone(),
                    expected_in_target_m: o.expected_in_target_m,
                }),
                error: lookup.error.clone(),
                failures,
            })?,
        });
        Ok(rows)
    }
}

/// Something [`assemble`] could not resolve: the record is complete except for it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
#[non_exhaustive]
pub enum EvidenceGap {
    /// A lookup names a sample the recording does not hold (a file cut short, rows
    /// dropped): the lookup is left out.
    MissingSample {
        /// The lookup's seq.
        lookup: i64,
        /// The sample's id.
        sample: u64,
    },
    /// A lookup names a failure label the recording does not hold: the lookup is kept
    /// without it.
    MissingLabel {
        /// The lookup's seq.
        lookup: i64,
        /// The label's id.
        label: u64,
    },
    /// A row that is not valid evidence; it is skipped.
    MalformedRow {
        /// Its entity path.
        entity: String,
        /// Its index among the evidence rows, from 0.
        row: usize,
        /// What the JSON parser expected.
        reason: String,
    },
    /// A second header row; the first one counts.
    ExtraHeader {
        /// Its index among the evidence rows, from 0.
        row: usize,
    },
}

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
                super::check_schema(text).map_err(|e| match e {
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
