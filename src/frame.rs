//! Frame names, length units and timestamps: the vocabulary every transform is typed with.

// One file per word of the vocabulary; the crate root re-exports them, so each has one
// public path (`frame_audit::FrameId`) and the crate says `crate::frame::FrameId`.
mod frame_ref;
mod id;
mod name;
mod stamp;
mod unit;

pub use frame_ref::{FrameName, FrameRef};
pub use id::FrameId;
pub use name::FrameError;
pub use stamp::{Stamp, StampError};
pub use unit::{LengthUnit, UnknownUnit};
