//! Why a case could not be exported.

use std::path::PathBuf;

use thiserror::Error;

/// Why [`crate::export`] could not write the case of an evidence record.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The record holds no tree lookup with an answer: nothing for tf2 to ask.
    #[error(
        "the evidence record holds no lookup to hand to tf2 ({records} records: {kinds}); \
         record a lookup (`frame-audit --evidence OUT.json lookup ...`, or a recorder \
         attached to the tree) and export that"
    )]
    NoLookups {
        /// How many records the evidence holds.
        records: usize,
        /// What they are and why each is not exported (`3 check (the caller's own
        /// transforms, not a tree lookup)`), or `none` for an empty record.
        kinds: String,
    },
    /// A sample of an edge holds a number that is not finite.
    #[error(
        "lookup #{lookup}: the edge {parent} -> {child} (sample at {stamp_ns} ns) holds a \
         {field} that is not finite: {values:?}"
    )]
    NonFinite {
        /// The lookup's number in the record (#1 is the first).
        lookup: usize,
        /// The edge's parent frame.
        parent: String,
        /// The edge's child frame.
        child: String,
        /// The sample's stamp, ns.
        stamp_ns: i64,
        /// `quat_xyzw`, `translation_m`, `factor`, or `probe point`.
        field: &'static str,
        /// The numbers as recorded.
        values: Vec<f64>,
    },
    /// A stamp that ROS time cannot hold (before 1970, or after 2038 for the `int32`
    /// seconds of `builtin_interfaces/Time`).
    #[error(
        "lookup #{lookup}: the edge {parent} -> {child} has a sample at {stamp_ns} ns, which \
         ROS time cannot hold (0 to 2^31 s)"
    )]
    StampOutOfRange {
        /// The lookup's number in the record.
        lookup: usize,
        /// The edge's parent frame.
        parent: String,
        /// The edge's child frame.
        child: String,
        /// The stamp, ns.
        stamp_ns: i64,
    },
    /// The output file could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's (or the MCAP writer's) reason.
        reason: String,
    },
}
