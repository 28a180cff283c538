//! What one audited operation leaves behind, built on the calling thread after the
//! recorder's enabled branch, and turned into Rerun rows on the writer thread.
//!
//! Records hold frame ids and numbers, not strings, so building one is cheap; the only
//! strings are the findings' messages, which exist only when something was found.
//!
//! One file per kind of record, and one per way a chain record is built.

mod chain_findings;
mod chain_record;
mod check_record;
mod event_record;
mod failure_record;
mod findings_record;
mod hop_records;
mod insert_record;
mod lookup_record;
mod own_chain;
mod point_record;

use crate::check::{Finding, Severity};

pub(crate) use chain_findings::chain_findings;
pub(crate) use chain_record::{ChainRecord, HopRecord};
pub(crate) use check_record::check_record;
pub(crate) use event_record::EventRecord;
pub(crate) use failure_record::failure_record;
pub(crate) use findings_record::FindingsRecord;
pub(crate) use hop_records::rows_of;
pub(crate) use insert_record::{InsertRecord, insert_record};
pub(crate) use lookup_record::lookup_record;
pub(crate) use own_chain::{OwnChain, chain_record};
pub(crate) use point_record::{PointKind, PointRecord};

/// What the writer thread receives.
#[derive(Debug, Clone)]
pub(crate) enum Record {
    Chain(Box<ChainRecord>),
    Insert(Box<InsertRecord>),
    Point(Box<PointRecord>),
    Event(Box<EventRecord>),
    Findings(Box<FindingsRecord>),
    Perturbation(Box<crate::perturb::Perturbation>),
}

impl Record {
    /// Numbers a call's record (tree calls, compositions, checks) in call order.
    pub(crate) fn set_call_seq(&mut self, seq: &std::sync::atomic::AtomicI64) {
        let next = || seq.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        match self {
            Record::Chain(c) => c.call_seq = next(),
            Record::Insert(i) => i.call_seq = next(),
            Record::Event(e) if e.call.is_some() => e.call_seq = next(),
            _ => {}
        }
    }

    pub(crate) fn row_count(&self) -> u64 {
        match self {
            Record::Chain(c) => c.row_count(),
            Record::Insert(i) => i.row_count(),
            Record::Point(_) => 1,
            Record::Event(e) => 1 + u64::from(e.call.is_some()),
            Record::Findings(f) => f.findings.len() as u64 * 2,
            // The cloud, the ellipsoid, the point, the dominant edge, the report, the evidence.
            Record::Perturbation(_) => 6,
        }
    }

    pub(crate) fn is_problem(&self) -> bool {
        match self {
            Record::Chain(c) => c.worst().is_some_and(|s| s >= Severity::Warn),
            Record::Insert(i) => i.refused.is_some(),
            Record::Point(_) => false,
            Record::Event(e) => {
                e.level == rerun::TextLogLevel::WARN
                    || e.level == rerun::TextLogLevel::ERROR
                    || e.level == rerun::TextLogLevel::CRITICAL
            }
            Record::Findings(f) => f.findings.iter().any(Finding::is_problem),
            Record::Perturbation(_) => false,
        }
    }
}
