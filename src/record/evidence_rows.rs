//! The evidence rows of a recording ([`crate::evidence::rows`]), built on the writer
//! thread from the records the callers queued: the header once, first; each exact sample
//! and each distinct failure label once; one JSON row per lookup naming them by id. With
//! [`super::RecorderOptions::evidence_json`] the same rows are also kept and written as one
//! standalone evidence JSON file at each flush and at the end.

use std::path::PathBuf;

use rerun::components::Text;
use rerun::{RecordingStream, TimeColumn};

use super::layout::{self, TIMELINE_LOOKUP};
use super::model::{self, ChainRecord, FindingsRecord, HopRecord, InsertRecord};
use super::rows::TimePoint;
use super::{RecorderOptions, Trigger};
use crate::evidence::rows::{Row, RowWriter, assemble};
use crate::evidence::{
    EdgeEvidence, EvidenceRecord, FailureLabel, HopSource, LookupEvidence, OutputEvidence,
    PoseEvidence, Query, QueryTime, RecorderSettings, ReferenceEvidence, SampleEvidence,
    TimeTravelEvidence,
};
use crate::transform::Transform;
use crate::tree::Pose;

/// What the writer needs to write the evidence.
pub(crate) struct EvidenceOptions {
    /// The header: the record with no lookups.
    pub(crate) header: EvidenceRecord,
    /// Where to write the standalone JSON, if anywhere.
    pub(crate) json_path: Option<PathBuf>,
}

fn millis(d: std::time::Duration) -> u64 {
    u64::try_from(d.as_millis()).unwrap_or(u64::MAX)
}

impl EvidenceOptions {
    pub(crate) fn of(options: &RecorderOptions) -> EvidenceOptions {
        let mut header = EvidenceRecord::new(options.tolerances.clone(), options.probe_m);
        header.seed = options.seed;
        header.configuration.reference = options.nominal.as_ref().map(|_| "nominal tree".into());
        header.configuration.recorder = Some(RecorderSettings {
            queue_capacity: options.queue_capacity,
            flush_interval_ms: millis(options.flush_interval),
            flush_timeout_ms: millis(options.flush_timeout),
            trigger: options
                .trigger
                .map(|Trigger { before, after }| [before, after]),
            max_file_bytes: options.max_file_bytes,
            world_frame: options.world_frame.map(|f| f.as_str().to_owned()),
            application_id: options.application_id.clone(),
        });
        EvidenceOptions {
            header,
            json_path: options.evidence_json.clone(),
        }
    }
}

/// Rows of one entity waiting to be sent. They go on the `lookup` timeline only: no view
/// shows them, and two more time columns would cost a fifth of their bytes.
#[derive(Default)]
struct Pending {
    lookup: Vec<i64>,
    json: Vec<String>,
}

impl Pending {
    fn push(&mut self, (_, lookup, _): TimePoint, json: String) {
        self.lookup.push(lookup);
        self.json.push(json);
    }

    fn send(&mut self, rec: &RecordingStream, entity: &str) -> Result<(), String> {
        if self.json.is_empty() {
            return Ok(());
        }
        let Pending { lookup, json } = std::mem::take(self);
        send_json(
            rec,
            entity,
            [TimeColumn::new_sequence(TIMELINE_LOOKUP, lookup)],
            json,
        )
    }
}

fn send_json<const N: usize>(
    rec: &RecordingStream,
    entity: &str,
    times: [TimeColumn; N],
    json: Vec<String>,
) -> Result<(), String> {
    use rerun::AsComponents as _;
    let values = rerun::AnyValues::default().with_component::<Text>("json", json);
    let columns = values
        .as_serialized_batches()
        .into_iter()
        .map(|batch| batch.column_of_unit_batches())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    rec.send_columns(entity, times, columns)
        .map_err(|e| e.to_string())
}

/// The writer thread's evidence state.
pub(crate) struct EvidenceRows {
    header: EvidenceRecord,
    rows: RowWriter,
    samples: Pending,
    labels: Pending,
    lookups: Pending,
    perturbations: Pending,
    /// Every row so far, for the standalone JSON (only when one was asked for).
    kept: Option<Vec<(&'static str, String)>>,
    json_path: Option<PathBuf>,
    /// Lookups that could not be written as JSON (a number that is not finite).
    unwritable: u64,
}

impl EvidenceRows {
    pub(crate) fn new(options: &EvidenceOptions) -> EvidenceRows {
        EvidenceRows {
            header: options.header.clone(),
            rows: RowWriter::new(),
            samples: Pending::default(),
            labels: Pending::default(),
            lookups: Pending::default(),
            perturbations: Pending::default(),
            kept: options.json_path.as_ref().map(|_| Vec::new()),
            json_path: options.json_path.clone(),
            unwritable: 0,
        }
    }

    /// The header row, static, sent before any other evidence row.
    pub(crate) fn send_header(&mut self, rec: &RecordingStream) {
        match RowWriter::header(&self.header) {
            Ok(json) => {
                if let Some(kept) = &mut self.kept {
                    kept.push((layout::EVIDENCE_RUN, json.clone()));
                }
                if let Err(reason) = send_json(rec, layout::EVIDENCE_RUN, [], vec![json]) {
                    log::warn!("frame-audit: the recording has no evidence header ({reason})");
                }
            }
            Err(reason) => {
                log::warn!("frame-audit: the evidence header cannot be written ({reason})");
            }
        }
    }

    /// The evidence rows of one audited record, at `time` (the lookup row's).
    pub(crate) fn add_chain(&mut self, chain: &ChainRecord, time: TimePoint) {
        self.add_lookup(&lookup_evidence(chain), time);
    }

    /// The evidence of a refused insert, at `time`: its error and its failure label.
    pub(crate) fn add_refused_insert(&mut self, insert: &InsertRecord, time: TimePoint) {
        if let Some(lookup) = refused_insert_evidence(insert) {
            self.add_lookup(&lookup, time);
        }
    }

    /// The evidence of findings the program logged itself, at `time`.
    pub(crate) fn add_findings(&mut self, record: &FindingsRecord, time: TimePoint) {
        if let Some(lookup) = findings_evidence(record) {
            self.add_lookup(&lookup, time);
        }
    }

    fn add_lookup(&mut self, lookup: &LookupEvidence, time: TimePoint) {
        let rows = match self.rows.lookup(lookup) {
            Ok(rows) => rows,
            Err(_) => {
                self.unwritable += 1;
                return;
            }
        };
        for Row { entity, json } in rows {
            if let Some(kept) = &mut self.kept {
                kept.push((entity, json.clone()));
            }
            let pending = match entity {
                layout::EVIDENCE_SAMPLES => &mut self.samples,
                layout::EVIDENCE_LABELS => &mut self.labels,
                _ => &mut self.lookups,
            };
            pending.push(time, json);
        }
    }

    /// The evidence row of a perturbation test, at `time`.
    pub(crate) fn add_perturbation(
        &mut self,
        perturbation: &crate::perturb::Perturbation,
        time: TimePoint,
    ) {
        let Ok(json) = serde_json::to_string(perturbation) else {
            self.unwritable += 1;
            return;
        };
        if let Some(kept) = &mut self.kept {
            kept.push((layout::EVIDENCE_PERTURBATION, json.clone()));
        }
        self.perturbations.push(time, json);
    }

    /// Sends the buffered rows: samples and labels before the lookups that name them.
    pub(crate) fn send(&mut self, rec: &RecordingStream) -> Result<(), String> {
        self.samples.send(rec, layout::EVIDENCE_SAMPLES)?;
        self.labels.send(rec, layout::EVIDENCE_LABELS)?;
        self.lookups.send(rec, layout::EVIDENCE_LOOKUPS)?;
        self.perturbations.send(rec, layout::EVIDENCE_PERTURBATION)
    }

    /// Writes the standalone evidence JSON, when one was asked for.
    pub(crate) fn write_json(&self) {
        let (Some(path), Some(kept)) = (&self.json_path, &self.kept) else {
            return;
        };
        let written = assemble(kept.iter().map(|(entity, json)| (*entity, json.as_str())))
            .and_then(|record| record.write_file(path));
        if let Err(reason) = written {
            log::warn!("frame-audit: the evidence JSON was not written: {reason}");
        }
        if self.unwritable > 0 {
            log::warn!(
                "frame-audit: {} lookups held a number that is not finite and are not in the \
                 evidence",
                self.unwritable
            );
        }
    }
}

fn pose_of(pose: Pose) -> PoseEvidence {
    pose.into()
}

/// A hop's exact edge: the tree's samples for a tree hop; for the caller's own transform,
/// its value as one exact sample at its stamp.
fn edge_of(hop: &HopRecord, checked_at_ns: Option<i64>) -> EdgeEvidence {
    let (source, parent_from_child, reference) = match &hop.tree {
        Some(tree) => (
            crate::evidence::hop_source(tree.samples, tree.parent_from_child),
            tree.parent_from_child,
            tree.reference.map(|(pose, unit)| ReferenceEvidence {
                parent_from_child: pose_of(pose),
                unit,
                linear_rows: None,
            }),
        ),
        None => {
            let pose = Pose {
                rotation_xyzw: rotation_of_rows(&hop.parent_from_child_rows)
                    .unwrap_or([0.0, 0.0, 0.0, 1.0]),
                translation_m: hop.parent_from_child_m,
            };
            let sample = SampleEvidence {
                stamp_ns: hop.edge_stamp.nanos(),
                pose: pose.into(),
                linear_rows: Some(hop.parent_from_child_rows),
            };
            let source = if hop.is_static {
                HopSource::Static(sample)
            } else {
                HopSource::Exact(sample)
            };
            (source, pose, hop.own_reference.as_ref().map(own_reference))
        }
    };
    let age_ns = match hop.tree {
        // The hop's own evaluation time: the sample's, or the interpolated time.
        Some(_) => checked_at_ns
            .filter(|_| !hop.is_static)
            .map(|at| at.saturating_sub(hop_time_ns(hop))),
        None => checked_at_ns
            .filter(|_| !hop.is_static)
            .map(|at| at.saturating_sub(hop_time_ns(hop))),
    };
    EdgeEvidence {
        parent: hop.parent.as_str().to_owned(),
        child: hop.child.as_str().to_owned(),
        direction: hop.direction,
        unit: hop.unit,
        is_static: hop.is_static,
        authority: hop.authority.as_deref().map(str::to_owned),
        source,
        parent_from_child: pose_of(parent_from_child),
        age_ns,
        reference,
    }
}

/// A reference transform of the caller's own, exactly as given (its rows too, since it
/// may be no rotation).
fn own_reference(reference: &Transform) -> ReferenceEvidence {
    let rows = model::rows_of(reference.linear());
    ReferenceEvidence {
        parent_from_child: PoseEvidence {
            quat_xyzw: rotation_of_rows(&rows).unwrap_or([0.0, 0.0, 0.0, 1.0]),
            translation_m: reference.translation_m().into(),
        },
        unit: reference.unit(),
        linear_rows: Some(rows),
    }
}

fn hop_time_ns(hop: &HopRecord) -> i64 {
    hop.edge_stamp.nanos()
}

/// The rotation of a rigid matrix as a unit quaternion, or `None` when it is not a
/// rotation (the caller's own transforms may be anything).
fn rotation_of_rows(rows: &[[f64; 3]; 3]) -> Option<[f64; 4]> {
    let m = nalgebra::Matrix3::from_fn(|r, c| rows[r][c]);
    let orthonormal = (m.transpose() * m - nalgebra::Matrix3::identity()).norm() < 1e-9;
    if !orthonormal || m.determinant() < 0.0 {
        return None;
    }
    let q = nalgebra::UnitQuaternion::from_matrix(&m);
    Some([q.i, q.j, q.k, q.w])
}

/// The evidence of one record: its query, exact edges, outputs and failure labels.
pub(crate) fn lookup_evidence(chain: &ChainRecord) -> LookupEvidence {
    let tree_query = chain.tree_query.as_deref();
    let checked_at_ns = match tree_query {
        Some(q) if q.checks_stamps => Some(chain.query.nanos()),
        Some(_) => None,
        None => chain.own_query.map(|s| s.nanos()),
    };
    let edges: Vec<EdgeEvidence> = chain
        .hops
        .iter()
        .map(|hop| edge_of(hop, checked_at_ns))
        .collect();
    // A tree lookup's answer is exact; a chain of the caller's own is known as the
    // partial transform after its last hop (where the source frame's axes went).
    let answer = tree_query.and_then(|q| q.answer).or_else(|| {
        let last = chain.hops.last()?;
        let rows = std::array::from_fn(|r| std::array::from_fn(|c| last.partial_axes[c][r]));
        Some(Pose {
            rotation_xyzw: rotation_of_rows(&rows)?,
            translation_m: last.partial_origin_m,
        })
    });
    let output = answer.map(|answer| {
        OutputEvidence::new(
            answer.into(),
            chain.probe_m,
            chain.hops.iter().filter_map(|h| h.residual_m).collect(),
        )
        .with_expected(chain.expected_m)
    });
    let query = Query {
        kind: chain.kind.to_owned(),
        target: chain.target.as_str().to_owned(),
        source: chain.source.as_str().to_owned(),
        time: tree_query.map_or(QueryTime::At(chain.query.nanos()), |q| q.at.into()),
        time_travel: tree_query
            .and_then(|q| q.time_travel)
            .map(|t| TimeTravelEvidence {
                source_time: t.source_time.into(),
                fixed: t.fixed.as_str().to_owned(),
            }),
        evaluated_at_ns: tree_query.and_then(|q| q.evaluated_at).map(|s| s.nanos()),
        checked_at_ns,
    };
    LookupEvidence {
        seq: chain.lookup_seq,
        query,
        edges,
        output,
        error: chain.error.clone(),
        failures: chain
            .findings
            .iter()
            .map(|f| FailureLabel::of(f, chain.category))
            .collect(),
    }
}

/// The evidence of a refused insert (kind: the insert call): no edges, since the refused
/// value may be one JSON cannot hold; its error, and its finding as a label (a refusal
/// that is no check's finding, a re-parenting or a cycle, gets an `insert` label).
fn refused_insert_evidence(insert: &InsertRecord) -> Option<LookupEvidence> {
    let (why, finding) = insert.refused.as_ref()?;
    let label = match finding {
        Some(finding) => FailureLabel::of(finding, insert.category),
        None => FailureLabel {
            check: "insert".to_owned(),
            severity: crate::check::Severity::Error.to_string(),
            parent: insert.parent.as_str().to_owned(),
            child: insert.child.as_str().to_owned(),
            hop: None,
            stamp_ns: insert.stamp.nanos(),
            measured: None,
            threshold: None,
            message: why.clone(),
            category: insert.category,
        },
    };
    Some(LookupEvidence {
        seq: insert.lookup_seq,
        query: Query {
            kind: insert.call.to_owned(),
            target: insert.parent.as_str().to_owned(),
            source: insert.child.as_str().to_owned(),
            time: QueryTime::At(insert.stamp.nanos()),
            time_travel: None,
            evaluated_at_ns: None,
            checked_at_ns: None,
        },
        edges: Vec::new(),
        output: None,
        error: Some(why.clone()),
        failures: vec![label],
    })
}

/// The evidence of findings the program logged itself (kind `findings`): the findings as
/// labels, under the frames of the first one and the newest stamp.
fn findings_evidence(record: &FindingsRecord) -> Option<LookupEvidence> {
    let first = record.findings.first()?;
    let stamp_ns = record
        .findings
        .iter()
        .map(|f| f.stamp.nanos())
        .max()
        .unwrap_or_default();
    Some(LookupEvidence {
        seq: record.lookup_seq,
        query: Query {
            kind: "findings".to_owned(),
            target: first.subject.into.as_str().to_owned(),
            source: first.subject.from.as_str().to_owned(),
            time: QueryTime::At(stamp_ns),
            time_travel: None,
            evaluated_at_ns: None,
            checked_at_ns: None,
        },
        edges: Vec::new(),
        output: None,
        error: None,
        failures: record
            .findings
            .iter()
            .map(|f| FailureLabel::of(f, record.category))
            .collect(),
    })
}
