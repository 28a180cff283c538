//! [`EdgeLabel`] and [`Authority`]: what names a transform in findings and recordings.

use std::fmt;
use std::sync::Arc;

use serde::Serialize;

use crate::frame::{FrameId, LengthUnit, Stamp};

/// The sensor, node or file a transform came from (tf2's "authority").
pub type Authority = Arc<str>;

/// The metadata that identifies a transform in findings and recordings: which frames, in
/// which unit, at which time, from whom.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EdgeLabel {
    /// The frame it maps into (the parent of a tree edge).
    pub into: FrameId,
    /// The frame it maps from (the child of a tree edge).
    pub from: FrameId,
    /// The unit its translation was declared in.
    pub unit: LengthUnit,
    /// Its timestamp.
    pub stamp: Stamp,
    /// Whether it holds at every time.
    pub is_static: bool,
    /// Where it came from, if known.
    pub authority: Option<Authority>,
}

impl EdgeLabel {
    /// The `into_from_from` name of the transform, e.g. `base_link_from_camera_link`.
    pub fn name(&self) -> String {
        format!("{}_from_{}", self.into, self.from)
    }
}

impl fmt::Display for EdgeLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}_from_{} [{}]", self.into, self.from, self.unit)?;
        if self.is_static {
            write!(f, " static")?;
        } else {
            write!(f, " @ {}", self.stamp)?;
        }
        if let Some(authority) = &self.authority {
            write!(f, " by {authority}")?;
        }
        Ok(())
    }
}
