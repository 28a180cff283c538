//! The recording layout: every entity path ([`paths`]), timeline ([`timelines`]) and
//! colour ([`colours`]) of the recordings frame-audit writes (the recorder's, a bag
//! audit's, a diagnosis's), defined once and read by their writers and by the reader
//! ([`crate::inspect`]); and the recorder's blueprint that lays them out ([`blueprint`],
//! [`eye`]), and when a 3D view can place each frame of a tree that grows ([`placement`]). Public from here: the timelines, [`blueprint()`] and [`ViewEye`], at
//! `record::`.

pub(crate) mod blueprint;
pub(crate) mod colours;
pub(crate) mod eye;
pub(crate) mod kind;
pub(crate) mod paths;
pub(crate) mod placement;
pub(crate) mod timelines;

pub use blueprint::blueprint;
pub use eye::ViewEye;
pub(crate) use eye::{send_blueprint, send_blueprint_with_eye};
pub use kind::RecordingLayout;
pub(crate) use paths::*;
pub use timelines::{TIMELINE_BAG_LOG_TIME, TIMELINE_LOOKUP, TIMELINE_STAMP, TIMELINE_STEP};
