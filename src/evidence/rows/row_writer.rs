//! Lookups into rows: [`RowWriter`] writes each sample and label once, and remembers a
//! bounded number of them to find the repeats.

use std::collections::{HashMap, VecDeque};

use serde::Serialize;

use super::{
    ENTITY_LABELS, ENTITY_LOOKUPS, ENTITY_SAMPLES, Header, HopRow, LabelRow, LookupRow, OutputRow,
    SampleIds, SampleRow,
};
use crate::evidence::{
    EdgeEvidence, EvidenceError, EvidenceRecord, FailureLabel, HopSource, LookupEvidence,
    SampleEvidence,
};
use crate::frame::LengthUnit;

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
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::check::Tolerances;
    /// use frame_audit::evidence::EvidenceRecord;
    /// use frame_audit::evidence::rows::{Header, RowWriter};
    ///
    /// let record = EvidenceRecord::new(Tolerances::default(), [0.0; 3]);
    /// let json = RowWriter::header(&record)?;
    /// assert_eq!(serde_json::from_str::<Header>(&json)?, Header::of(&record));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::evidence::rows::{self, RowWriter};
    /// use frame_audit::evidence::{LookupEvidence, QueryTime};
    /// use frame_audit::tree::{FrameTree, LookupTime};
    /// use frame_audit::Transform;
    ///
    /// let tree = FrameTree::new();
    /// tree.set_static_transform(
    ///     &Transform::builder("base_link", "imu").translation_m([0.0, 0.0, 0.1]).build()?,
    /// )?;
    /// let trace = tree.lookup_traced("base_link", "imu", LookupTime::Latest)?;
    /// let lookup = LookupEvidence::from_trace(&trace, QueryTime::Latest, [0.0; 3], &[]);
    ///
    /// let mut writer = RowWriter::new();
    /// // The sample first, then the lookup row that names it by id...
    /// let entities: Vec<&str> = writer.lookup(&lookup)?.iter().map(|row| row.entity).collect();
    /// assert_eq!(entities, [rows::ENTITY_SAMPLES, rows::ENTITY_LOOKUPS]);
    /// // ...and a lookup of the same sample again is its lookup row only.
    /// assert_eq!(writer.lookup(&lookup)?.len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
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
