//! The record of a text line of the program's own, or of a note of the recorder's.

use crate::frame::Stamp;

/// A free-form line of the program's own, or a note of the recorder's (a clear).
#[derive(Debug, Clone)]
pub(crate) struct EventRecord {
    /// A Rerun text-log level.
    pub(crate) level: &'static str,
    pub(crate) text: String,
    pub(crate) stamp: Stamp,
    /// For a tree call (a clear), the call's name: it also gets a row in the call table.
    pub(crate) call: Option<&'static str>,
    pub(crate) lookup_seq: i64,
    pub(crate) step: i64,
    pub(crate) call_seq: i64,
}
