//! The record of an insert into a tree, accepted or refused.

use crate::check::Finding;
use crate::evidence::FailureCategory;
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::Authority;

/// An insert into a tree, accepted or refused.
#[derive(Debug, Clone)]
pub(crate) struct InsertRecord {
    /// The call that inserted (`set_transform`, `insert`, ...).
    pub(crate) call: &'static str,
    pub(crate) parent: FrameId,
    pub(crate) child: FrameId,
    pub(crate) unit: LengthUnit,
    pub(crate) authority: Option<Authority>,
    pub(crate) is_static: bool,
    pub(crate) stamp: Stamp,
    pub(crate) rotation_xyzw: [f64; 4],
    pub(crate) translation_m: [f64; 3],
    /// Why it was refused, and the check's finding when a check refused it.
    pub(crate) refused: Option<(String, Option<Finding>)>,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
    pub(crate) call_seq: i64,
    /// The caller's category for a refusal (assigned when queued).
    pub(crate) category: Option<FailureCategory>,
}

impl InsertRecord {
    pub(crate) fn row_count(&self) -> u64 {
        // At most: the call row and the edge row with its metadata, or the call row, the
        // refusal's table row and its log line.
        3
    }
}

/// The record of an insert into a tree, from the tree's observer event.
pub(crate) fn insert_record(insert: &crate::observe::InsertEvent<'_>) -> InsertRecord {
    let refused = insert.outcome.err().map(|e| {
        let finding = match e {
            crate::tree::TreeError::NotRigid { finding, .. } => Some((**finding).clone()),
            _ => None,
        };
        (e.to_string(), finding)
    });
    InsertRecord {
        call: insert.form.name(),
        parent: insert.parent,
        child: insert.child,
        unit: insert.unit,
        authority: insert.authority.cloned(),
        is_static: insert.is_static,
        stamp: insert.stamp,
        rotation_xyzw: insert.rotation_xyzw,
        translation_m: insert.translation_m(),
        refused,
        lookup_seq: 0,
        step: 0,
        call_seq: 0,
        category: None,
    }
}
