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
//! A perturbation test the record holds ([`EvidenceRecord::perturbation`]) is run again
//! from the exact edge values it read, with its request and seed, and compared bit for
//! bit ([`Replayed::perturbation`]).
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

mod error;
mod outcome;
mod own_chain;
mod perturbation;
mod rebuild;
mod recorder_options;
mod tree_lookup;

use crate::evidence::EvidenceRecord;
use crate::evidence::lookup_number;
use crate::record::Recorder;
use crate::record::replayed;
#[cfg(doc)]
use crate::{check::Tolerances, tree::FrameTree};
use own_chain::{log_known_point, replay_own};
use tree_lookup::replay_one;

pub use error::ReplayError;
pub use outcome::{Replayed, Skipped};
pub use perturbation::PerturbationReplay;
pub use recorder_options::recorder_options;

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

/// Replays every tree lookup of `record` and records each through `recorder`, auditing
/// with the recorder's options (see [`recorder_options`]: the recorded tolerances, or
/// others).
///
/// # Errors
/// [`ReplayError::Recording`] when the recorder cannot flush the new recording. A lookup
/// that cannot be replayed is not an error: it is listed in [`Replayed::skipped`].
///
/// # Examples
///
/// ```
/// use frame_audit::check::Tolerances;
/// use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
/// use frame_audit::record::Recorder;
/// use frame_audit::replay;
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::Transform;
///
/// // A record of one lookup, built by hand (a recorder keeps one for every lookup).
/// let tree = FrameTree::new();
/// tree.set_static_transform(
///     &Transform::builder("base_link", "lidar").translation_m([0.2, 0.0, 0.4]).build()?,
/// )?;
/// let trace = tree.lookup_traced("base_link", "lidar", LookupTime::Latest)?;
/// let probe_m = [1.0, 0.0, 0.0];
/// let mut record = EvidenceRecord::new(Tolerances::default(), probe_m);
/// record.lookups.push(LookupEvidence::from_trace(&trace, QueryTime::Latest, probe_m, &[]));
///
/// // Replayed without writing a recording.
/// let recorder = Recorder::disabled_with(replay::recorder_options(&record, None));
/// let replayed = replay::replay(&record, &recorder)?;
/// assert!(replayed.skipped.is_empty());
/// assert!(replayed.comparison.is_equal());
/// let output = replayed.record.lookups[0].output.as_ref().unwrap();
/// assert_eq!(output.probe_in_target_m, [1.2, 0.0, 0.4]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn replay(record: &EvidenceRecord, recorder: &Recorder) -> Result<Replayed, ReplayError> {
    let options = recorder.options();
    let mut replayed = replayed::header_of(options);
    let mut original = record.clone();
    original.lookups.clear();
    original.gaps.clear();
    let mut skipped = Vec::new();
    let mut numbers = Vec::new();
    for (index, lookup) in record.lookups.iter().enumerate() {
        let skip = |reason: String| Skipped {
            index,
            number: lookup_number(index),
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
                numbers.push(lookup_number(index));
            }
            Err(reason) => skipped.push(skip(reason)),
        }
    }
    let perturbation = perturbation::replay_perturbation(record, recorder);
    recorder.flush()?;
    let comparison = original.compare(&replayed);
    Ok(Replayed {
        record: replayed,
        skipped,
        numbers,
        comparison,
        perturbation,
    })
}
