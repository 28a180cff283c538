//! The words a tree answers in: the [`LookupTime`] asked for, the [`Pose`] and the
//! [`LookupTrace`] of hops it answers with, and the [`TreeError`] it fails with.
//!
//! They sit below the observation spine, which carries them to observers, and below the
//! tree that produces them; each is public at its one path in [`crate::tree`].

mod error;
mod pose;
mod time;
mod trace;

pub use error::{Side, TreeError};
pub use pose::{Pose, slerp};
pub use time::LookupTime;
pub use trace::{Hop, HopDirection, HopSamples, LookupTrace};
