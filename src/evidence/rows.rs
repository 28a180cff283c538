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
//! - [`ENTITY_PERTURBATION`]: a perturbation test's result, whole (the last one wins).
//!
//! Poses in rows are exact f64 bits in base64 (75 characters for the seven numbers where
//! decimals take about 150: at one row per lookup, these digits are most of the bytes);
//! the standalone JSON writes decimals.
//!
//! [`RowWriter`] turns lookups into rows; [`assemble`] turns rows back into an
//! [`EvidenceRecord`].

mod assemble;
mod gap;
mod header;
mod label_row;
mod lookup_row;
mod row_writer;
mod sample_row;

#[cfg(doc)]
use super::EvidenceRecord;

pub use assemble::assemble;
pub use gap::EvidenceGap;
pub use header::Header;
pub use label_row::LabelRow;
pub use lookup_row::{HopRow, LookupRow, OutputRow, SampleIds};
pub use row_writer::{Row, RowWriter};
pub use sample_row::SampleRow;

/// The run's header row.
pub const ENTITY_RUN: &str = "frame_audit/evidence/run";
/// The edge samples, each once.
pub const ENTITY_SAMPLES: &str = "frame_audit/evidence/samples";
/// The failure labels, each distinct one once.
pub const ENTITY_LABELS: &str = "frame_audit/evidence/labels";
/// One row per audited lookup.
pub const ENTITY_LOOKUPS: &str = "frame_audit/evidence/lookups";
/// A perturbation test's whole result ([`crate::perturb::Perturbation`], with its seed,
/// noise model and the path as read), one row per test.
pub const ENTITY_PERTURBATION: &str = "frame_audit/evidence/perturbation";
