//! [`LookupTime`]: when a lookup is evaluated.

use crate::frame::Stamp;

/// When a lookup is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LookupTime {
    /// tf2's latest common time: the earliest of the newest stamps of the dynamic edges on
    /// the path (static edges hold at every time). tf2 spells this as time 0.
    Latest,
    /// At this stamp. Zero is an ordinary time here, not "latest".
    At(Stamp),
}

impl From<Stamp> for LookupTime {
    fn from(stamp: Stamp) -> Self {
        LookupTime::At(stamp)
    }
}
