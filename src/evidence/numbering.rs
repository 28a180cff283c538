//! One numbering for every output of every command: **a lookup's number is its 1-based
//! position among the lookups of the evidence record, in recorded order** (#1 is the
//! first). `compare` names pairs and one-sided lookups by it, `inspect` its rows and
//! `replay` its replayed and skipped lookups, all through [`lookup_number`].

/// The number of the lookup at `position` (0-based) in an evidence record's lookups.
///
/// # Examples
///
/// ```
/// use frame_audit::evidence::lookup_number;
///
/// assert_eq!(lookup_number(0), 1);
/// assert_eq!(lookup_number(6), 7);
/// ```
pub fn lookup_number(position: usize) -> usize {
    position.saturating_add(1)
}
