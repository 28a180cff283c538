//! What [`crate::replay`] needs of the recorder: the same record a live lookup makes, built
//! from a rebuilt tree's trace at the recorded check time, its evidence, and a way to queue
//! it.

use super::model;
pub(crate) use super::model::ChainRecord;
use super::{Recorder, RecorderOptions, evidence_rows};
use crate::check::Finding;
use crate::evidence::{EvidenceRecord, FailureCategory, LookupEvidence};
use crate::frame::{FrameId, Stamp};
use crate::observe::TimeTravel;
use crate::transform::Transform;
use crate::tree::{LookupTime, LookupTrace};

/// A traced lookup to record as a live one would be.
pub(crate) struct ReplayedLookup<'a> {
    pub(crate) trace: &'a LookupTrace,
    pub(crate) kind: &'static str,
    pub(crate) target: FrameId,
    pub(crate) source: FrameId,
    pub(crate) at: LookupTime,
    pub(crate) time_travel: Option<TimeTravel>,
    /// The time the stamps were checked at; `None` when they were not.
    pub(crate) checked_at: Option<Stamp>,
    pub(crate) category: Option<FailureCategory>,
}

/// The record and its evidence (numbered `seq`), audited with `options`.
pub(crate) fn replayed_record(
    lookup: ReplayedLookup<'_>,
    options: &RecorderOptions,
    seq: i64,
) -> (ChainRecord, LookupEvidence) {
    let mut record = model::lookup_record(
        lookup.trace,
        lookup.target,
        lookup.source,
        lookup.checked_at.unwrap_or(lookup.trace.stamp),
        options,
        lookup.checked_at.is_some(),
    );
    record.kind = lookup.kind;
    record.asked(lookup.at, lookup.time_travel);
    record.category = lookup.category;
    record.lookup_seq = seq;
    let evidence = evidence_rows::lookup_evidence(&record);
    (record, evidence)
}

/// A chain of the caller's own to record as the recorder's wrappers do: `chain` in
/// composition order, its stamps checked at `query` when given.
pub(crate) struct ReplayedChain<'a> {
    pub(crate) kind: &'static str,
    /// A transform with the record's frames (the composed chain, or an inverse's).
    pub(crate) composed: &'a Transform,
    pub(crate) chain: &'a [Transform],
    /// The reference chain it was audited against (composition order), if any.
    pub(crate) reference: Option<&'a [Transform]>,
    pub(crate) query: Option<Stamp>,
    pub(crate) probe_m: [f64; 3],
    /// For a known-point check: the point's expected position, and the check's findings.
    pub(crate) expected_m: Option<[f64; 3]>,
    pub(crate) extra_findings: Vec<Finding>,
    pub(crate) category: Option<FailureCategory>,
}

/// The record and evidence of a replayed chain of the caller's own.
pub(crate) fn replayed_chain(
    own: ReplayedChain<'_>,
    options: &RecorderOptions,
    seq: i64,
) -> (ChainRecord, LookupEvidence) {
    let mut record = model::chain_record(
        model::OwnChain {
            kind: own.kind,
            composed: own.composed,
            chain: own.chain,
            reference: own.reference,
            query: own.query,
            probe_m: own.probe_m,
        },
        own.extra_findings,
        &options.tolerances,
    );
    record.expected_m = own.expected_m;
    record.category = own.category;
    record.lookup_seq = seq;
    let evidence = evidence_rows::lookup_evidence(&record);
    (record, evidence)
}

/// The header a recorder with `options` writes: its record with no lookups.
pub(crate) fn header_of(options: &RecorderOptions) -> EvidenceRecord {
    evidence_rows::EvidenceOptions::of(options).header
}

impl Recorder {
    /// Queues a replayed lookup's record (nothing when recording is off).
    pub(crate) fn push_replayed(&self, mut record: ChainRecord) {
        if let Some(inner) = &self.inner {
            let category = record.category;
            // The recorder numbers it; the category is the recorded one, not the current.
            record.lookup_seq = 0;
            Recorder::push_chain_with_category(inner, record, category);
        }
    }
}
