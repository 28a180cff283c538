//! The timelines every recording is indexed by.

/// The data time: the transforms' own stamps.
pub const TIMELINE_STAMP: &str = "stamp";
/// One tick per audited lookup (or chain, composition, check).
pub const TIMELINE_LOOKUP: &str = "lookup";
/// One tick per hop: the hops of lookup n follow those of lookup n - 1.
pub const TIMELINE_STEP: &str = "step";
/// A bag recording's log time (when the bag's recorder received each message). Not
/// `log_time`: the Rerun SDK fills that one with the wall clock of the audit itself.
pub const TIMELINE_BAG_LOG_TIME: &str = "bag_log_time";
/// The timeline the viewer reads blueprint data on (Rerun's, not ours to choose).
pub(crate) const TIMELINE_BLUEPRINT: &str = "blueprint";
