//! The entity paths the reader looks for, as `record::layout` writes them (that module is
//! private to `record`). The round-trip tests record with the library and read back, so a
//! change on the writing side that is not made here fails them.

pub(crate) use crate::record::{TIMELINE_LOOKUP, TIMELINE_STAMP};

/// `tree/<child>`: each edge's `Transform3D` rows and insert metadata.
pub(crate) const TREE_PREFIX: &str = "tree/";
/// `frames/<frame>`: one labelled axes per frame.
pub(crate) const FRAMES_PREFIX: &str = "frames/";
/// One row per hop.
pub(crate) const HOPS: &str = "lookup/hops";
/// One row per lookup.
pub(crate) const LOOKUPS: &str = "lookups";
/// One row per finding.
pub(crate) const FINDING_TABLE: &str = "findings/table";
/// One row per observed call.
pub(crate) const CALLS: &str = "calls";
/// The evidence rows' common prefix ([`crate::evidence::rows`] names each entity).
pub(crate) const EVIDENCE_PREFIX: &str = "frame_audit/evidence/";
/// A diagnosis recording's entities (`frame-audit diagnose --rrd`, `diagnose::record`).
pub(crate) const DIAGNOSIS_PREFIX: &str = "diagnosis/";
