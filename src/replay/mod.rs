//! Replay: the exact case of an evidence record, re-run on this machine.
//!
//! For each recorded tree lookup, [`replay`] rebuilds a [`FrameTree`] holding exactly the
//! samples it used (each at its stamp, with the edge's unit, static flag and authority, its
//! f64 values stored bit for bit), and the nominal tree's value of each edge when the
//! residual was measured against one; asks the same question (the same call, time, time
//! travel); and audits the answer as the recorder does, with the stamps checked at the
//! recorded time, so the findings come out as they did, or as other [`Tolerances`] make
//! them. Each replayed lookup is recorded through the given [`Recorder`] (a new `.rrd`
//! with its own evidence), and the replay's evidence comes back to
//! [`EvidenceRecord::compare`] with the original.
//!
//! Checks, chains, compositions, inverses and known-point checks of the caller's own
//! transforms replay the same way, from their exact values (a linear part that is no
//! rotation kept as given), against the reference chain they were audited with and the
//! known point's expected position, both of which the evidence keeps. What cannot be
//! replayed is listed in [`Replayed::skipped`] with the reason: a lookup that failed (the
//! evidence holds no edges for it, only its error), a refused insert or findings the
//! program logged itself (the tree or the code that produced them is not in the
//! evidence), and records from an older frame-audit that did not keep a reference chain
//! or an expected point.
//!
//! ```
//! use frame_audit::evidence::EvidenceRecord;
//! use frame_audit::record::{Recorder, RecorderOptions};
//! use frame_audit::replay;
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::{LengthUnit, Transform};
//!
//! // A run with a camera mount typed in millimetres but declared as metres.
//! let dir = std::env::temp_dir();
//! let options = RecorderOptions {
//!     evidence_json: Some(dir.join("frame-audit-replay-doc.json")),
//!     ..RecorderOptions::default()
//! };
//! let recorder = Recorder::to_file(dir.join("frame-audit-replay-doc.rrd"), options)?;
//! let tree = FrameTree::new();
//! tree.set_static_transform(
//!     &Transform::builder("base_link", "camera").translation([120.0, 0.0, 310.0], LengthUnit::Meter).build()?,
//! )?;
//! tree.attach(&recorder);
//! tree.lookup("base_link", "camera", LookupTime::Latest)?;
//! recorder.flush()?; // writes the evidence JSON (so does the last clone's drop)
//!
//! let recorded = EvidenceRecord::read_file(dir.join("frame-audit-replay-doc.json"))?;
//! let again = Recorder::disabled_with(replay::recorder_options(&recorded, None));
//! let replayed = replay::replay(&recorded, &again)?;
//! assert!(replayed.comparison.is_equal());
//! assert_eq!(replayed.record.lookups[0].failures[0].check, "unit_plausibility");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod rebuild;
mod tolerances;

use std::sync::Arc;

use thiserror::Error;

use crate::check::Tolerances;
use crate::evidence::{Comparison, EvidenceRecord, LookupEvidence};
use crate::evidence::{EdgeEvidence, HopSource, PoseEvidence, SampleEvidence};
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::observe::TimeTravel;
use crate::record::replayed::{self, ReplayedChain, ReplayedLookup};
use crate::record::{RecordError, Recorder, RecorderOptions};
use crate::transform::Transform;
use crate::tree::{FrameTree, LookupTime, LookupTrace, TreeError};

pub use tolerances::{read_tolerances, tolerances_from_str};

/// Why a replay could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The tolerances file could not be read.
    #[error("{file}: {reason}")]
    ToleranceFile {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The tolerances file is not a YAML/JSON map.
    #[error("{file}: not a tolerances file: {reason}")]
    ToleranceSyntax {
        /// The file.
        file: String,
        /// What the parser expected.
        reason: String,
    },
    /// The tolerances file names a field `Tolerances` does not have.
    #[error("{file}: unknown tolerance `{field}`; the tolerances are: {known}")]
    UnknownTolerance {
        /// The file.
        file: String,
        /// The field it names.
        field: String,
        /// The fields there are.
        known: String,
    },
    /// A tolerance has a value of the wrong type.
    #[error("{file}: tolerance `{field}`: {reason}")]
    ToleranceValue {
        /// The file.
        file: String,
        /// The field.
        field: String,
        /// What was expected.
        reason: String,
    },
    /// The new recording could not be flushed.
    #[error("the replay's recording failed: {0}")]
    Recording(#[from] RecordError),
}

/// A recorded lookup that was not replayed, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// Its index in the original record's lookups.
    pub index: usize,
    /// Its seq in the original recording.
    pub seq: i64,
    /// Its call (`chain`, `check`, ...).
    pub kind: String,
    /// Why it was not replayed.
    pub reason: String,
}

/// What a replay produced.
#[derive(Debug, Clone)]
pub struct Replayed {
    /// The replay's own evidence: the header of the recorder it ran with, and one lookup
    /// per replayed lookup.
    pub record: EvidenceRecord,
    /// The recorded lookups it did not replay.
    pub skipped: Vec<Skipped>,
    /// The original (without the skipped lookups) compared with the replay: equal when the
    /// case reproduced bit for bit with the same tolerances.
    pub comparison: Comparison,
}

/// Options for a recorder that replays `record`: its tolerances (or `tolerances`), its
/// probe point, its seed, and a nominal tree when its residuals had one.
pub fn recorder_options(
    record: &EvidenceRecord,
    tolerances: Option<&Tolerances>,
) -> RecorderOptions {
    let configuration = &record.configuration;
    RecorderOptions {
        tolerances: tolerances
            .cloned()
            .unwrap_or_else(|| configuration.tolerances.clone()),
        probe_m: configuration.probe_m,
        // Each lookup gets its own nominal tree; this one only says there is a reference.
        nominal: configuration
            .reference
            .as_ref()
            .map(|_| Arc::new(FrameTree::new())),
        seed: record.seed,
        ..RecorderOptions::default()
    }
}

/// The calls a tree answers, by the name recordings give them.
fn tree_kind(kind: &str) -> Option<&'static str> {
    [
        "lookup",
        "lookup_pose",
        "lookup_traced",
        "lookup_at_times",
        "lookup_wait",
        "can_transform",
    ]
    .into_iter()
    .find(|k| *k == kind)
}

/// The records of the caller's own chains that replay, by name.
fn own_kind(kind: &str) -> Option<&'static str> {
    [
        "check",
        "chain",
        "compose",
        "compose_chain",
        "inverse",
        "known_point",
    ]
    .into_iter()
    .find(|k| *k == kind)
}

/// The rows of a rotation given as a unit quaternion `[x, y, z, w]`.
fn rows_of_quat([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
    let m = q.to_rotation_matrix();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// The one sample of a hop of the caller's own, and whether it is static.
fn own_sample(edge: &EdgeEvidence) -> Result<(SampleEvidence, bool), String> {
    match edge.source {
        HopSource::Static(s) => Ok((s, true)),
        HopSource::Exact(s) => Ok((s, false)),
        HopSource::Between { .. } => {
            Err("an interpolated hop in a chain of the caller's own".to_owned())
        }
    }
}

/// A transform of the caller's own, `edge.parent_from_child`, rebuilt from its exact
/// values: the linear part as given (`linear_rows`, which may be no rotation; the pose's
/// rotation when a record has none), the translation in metres, at the stamp of the
/// edge's sample.
fn own_transform(
    edge: &EdgeEvidence,
    linear_rows: Option<[[f64; 3]; 3]>,
    pose: PoseEvidence,
    unit: LengthUnit,
    authority: Option<&str>,
) -> Result<Transform, String> {
    let rows = linear_rows.unwrap_or_else(|| rows_of_quat(pose.quat_xyzw));
    let translation_m = pose.translation_m;
    let (sample, is_static) = own_sample(edge)?;
    let stamp_ns = sample.stamp_ns;
    let mut builder = Transform::builder(edge.parent.as_str(), edge.child.as_str())
        .matrix3_row_major(rows)
        .translation(translation_m.map(|m| rebuild::given_for(unit, m)), unit)
        .stamp(Stamp::from_nanos(stamp_ns));
    if is_static {
        builder = builder.static_edge();
    }
    if let Some(authority) = authority {
        builder = builder.authority(authority);
    }
    builder
        .build()
        .map_err(|e| format!("its transforms cannot be rebuilt: {e}"))
}

/// The caller's own transforms of a recorded chain, in composition order.
fn own_chain(lookup: &LookupEvidence) -> Result<Vec<Transform>, String> {
    lookup
        .edges
        .iter()
        .rev()
        .map(|edge| {
            let (sample, _) = own_sample(edge)?;
            own_transform(
                edge,
                sample.linear_rows,
                sample.pose,
                edge.unit,
                edge.authority.as_deref(),
            )
        })
        .collect()
}

/// The reference chain a chain of the caller's own was audited against, in composition
/// order, or `None` when it had none.
fn own_reference(lookup: &LookupEvidence) -> Result<Option<Vec<Transform>>, String> {
    if lookup.edges.iter().all(|e| e.reference.is_none()) {
        if lookup
            .output
            .as_ref()
            .is_some_and(|o| !o.residual_per_hop_m.is_empty())
        {
            // Recorded by a frame-audit that did not keep the reference chain.
            return Err("its reference chain is not in the evidence".to_owned());
        }
        return Ok(None);
    }
    lookup
        .edges
        .iter()
        .rev()
        .map(|edge| {
            let reference = edge.reference.ok_or_else(|| {
                format!(
                    "the hop {} -> {} has no reference value",
                    edge.parent, edge.child
                )
            })?;
            own_transform(
                edge,
                reference.linear_rows,
                reference.parent_from_child,
                reference.unit,
                None,
            )
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// One chain of the caller's own (a known-point check too), replayed.
fn replay_own(
    lookup: &LookupEvidence,
    kind: &'static str,
    options: &RecorderOptions,
    seq: i64,
) -> Result<(replayed::ChainRecord, LookupEvidence), String> {
    if lookup.edges.is_empty() {
        return Err(match &lookup.error {
            Some(error) => format!("it failed ({error}): no transforms to rebuild"),
            None => "it holds no transforms".to_owned(),
        });
    }
    let output = lookup.output.as_ref();
    let chain = own_chain(lookup)?;
    let reference = own_reference(lookup)?;
    let probe_m = output.map_or(options.probe_m, |o| o.probe_in_source_m);
    let _quiet = crate::observe::Quiet::enter();
    let composed = match kind {
        "inverse" => chain.first().map(Transform::rigid_inverse),
        _ => crate::check::compose_chain(&chain).ok(),
    }
    .ok_or_else(|| "its transforms do not compose".to_owned())?;
    let (expected_m, extra_findings) = if kind == "known_point" {
        let expected = output.and_then(|o| o.expected_in_target_m).ok_or_else(|| {
            "its known point's expected position is not in the evidence".to_owned()
        })?;
        let report = crate::check::known_point(
            &chain,
            probe_m,
            expected,
            reference.as_deref(),
            &options.tolerances,
        )
        .map_err(|e| format!("its known-point check does not run: {e}"))?;
        (Some(expected), report.findings)
    } else {
        (None, Vec::new())
    };
    Ok(replayed::replayed_chain(
        ReplayedChain {
            kind,
            composed: &composed,
            chain: &chain,
            reference: reference.as_deref(),
            query: lookup.query.checked_at_ns.map(Stamp::from_nanos),
            probe_m,
            expected_m,
            extra_findings,
            category: lookup.failures.iter().find_map(|f| f.category),
        },
        options,
        seq,
    ))
}

/// Why a lookup cannot be replayed, as text for [`Skipped::reason`].
fn frame(name: &str) -> Result<FrameId, String> {
    FrameId::new(name).map_err(|e| e.to_string())
}

fn traced(tree: &FrameTree, lookup: &LookupEvidence) -> Result<LookupTrace, String> {
    let query = &lookup.query;
    let at: LookupTime = query.time.into();
    let Some(travel) = &query.time_travel else {
        return tree
            .lookup_traced(query.target.as_str(), query.source.as_str(), at)
            .map_err(|e| e.to_string());
    };
    tree.lookup_at_times_traced(
        query.target.as_str(),
        at,
        query.source.as_str(),
        LookupTime::from(travel.source_time),
        travel.fixed.as_str(),
    )
    .map_err(|e| e.to_string())
}

fn why_not(e: TreeError) -> String {
    format!("its edges cannot be rebuilt: {e}")
}

/// One lookup, replayed: its record for the recorder and its evidence.
fn replay_one(
    lookup: &LookupEvidence,
    kind: &'static str,
    options: &RecorderOptions,
    seq: i64,
) -> Result<(replayed::ChainRecord, LookupEvidence), String> {
    if lookup.edges.is_empty() {
        return Err(match &lookup.error {
            Some(error) => format!("it failed ({error}): no edges to rebuild"),
            None => "it used no edges".to_owned(),
        });
    }
    let tree = rebuild::tree_of(lookup).map_err(why_not)?;
    let mut options = options.clone();
    if let Some(output) = &lookup.output {
        options.probe_m = output.probe_in_source_m;
    }
    if options.nominal.is_some() {
        options.nominal = Some(Arc::new(rebuild::nominal_of(lookup).map_err(why_not)?));
    }
    let trace = traced(&tree, lookup)?;
    let query = &lookup.query;
    let (record, evidence) = replayed::replayed_record(
        ReplayedLookup {
            trace: &trace,
            kind,
            target: frame(&query.target)?,
            source: frame(&query.source)?,
            at: query.time.into(),
            time_travel: match &query.time_travel {
                Some(t) => Some(TimeTravel {
                    source_time: t.source_time.into(),
                    fixed: frame(&t.fixed)?,
                }),
                None => None,
            },
            checked_at: query.checked_at_ns.map(Stamp::from_nanos),
            category: lookup.failures.iter().find_map(|f| f.category),
        },
        &options,
        seq,
    );
    Ok((record, evidence))
}

/// Why a record of `kind` that is neither a tree lookup nor a chain of the caller's own is
/// not replayed.
fn not_replayed(kind: &str) -> String {
    match kind {
        "findings" => "findings the program computed and logged itself: the code that \
                       computed them is not in the evidence"
            .to_owned(),
        "set_transform" | "set_static_transform" | "insert" | "insert_batch" | "reparent" => {
            "a refused insert: the tree it was refused by is not in the evidence".to_owned()
        }
        other => format!("`{other}` records are not replayed"),
    }
}

/// A replayed known-point check's point and where the chain puts it, drawn as the
/// recorder's `known_point` draws them.
fn log_known_point(recorder: &Recorder, evidence: &LookupEvidence, stamp: Stamp) {
    let Some(output) = &evidence.output else {
        return;
    };
    let Some(expected_m) = output.expected_in_target_m else {
        return;
    };
    let target = evidence.query.target.as_str();
    let _ = recorder.log_target("known point", target, expected_m, stamp);
    let _ = recorder.log_observed(
        "where the chain puts it",
        target,
        output.probe_in_target_m,
        stamp,
    );
}

/// Replays every tree lookup of `record` and records each through `recorder`, auditing
/// with the recorder's options (see [`recorder_options`]: the recorded tolerances, or
/// others).
///
/// # Errors
/// [`ReplayError::Recording`] when the recorder cannot flush the new recording. A lookup
/// that cannot be replayed is not an error: it is listed in [`Replayed::skipped`].
pub fn replay(record: &EvidenceRecord, recorder: &Recorder) -> Result<Replayed, ReplayError> {
    let options = recorder.options();
    let mut replayed = replayed::header_of(options);
    let mut original = record.clone();
    original.lookups.clear();
    original.gaps.clear();
    let mut skipped = Vec::new();
    for (index, lookup) in record.lookups.iter().enumerate() {
        let skip = |reason: String| Skipped {
            index,
            seq: lookup.seq,
            kind: lookup.query.kind.clone(),
            reason,
        };
        let seq = replayed.lookups.len() as i64 + 1;
        let result = if let Some(kind) = tree_kind(&lookup.query.kind) {
            replay_one(lookup, kind, options, seq)
        } else if let Some(kind) = own_kind(&lookup.query.kind) {
            replay_own(lookup, kind, options, seq)
        } else {
            Err(not_replayed(&lookup.query.kind))
        };
        match result {
            Ok((chain, evidence)) => {
                let stamp = chain.query;
                recorder.push_replayed(chain);
                log_known_point(recorder, &evidence, stamp);
                replayed.lookups.push(evidence);
                original.lookups.push(lookup.clone());
            }
            Err(reason) => skipped.push(skip(reason)),
        }
    }
    recorder.flush()?;
    let comparison = original.compare(&replayed);
    Ok(Replayed {
        record: replayed,
        skipped,
        comparison,
    })
}
