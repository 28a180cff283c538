//! Which optical frames of a tree [`super::optical_edge`] judges, and why the others are
//! not judged: informational, so a person knows what the REP 103 check did not look at.
//!
//! [`super::optical_edge`] judges an edge between a frame named `*_optical_frame` or
//! `*_optical` and a frame that is not so named. Tried on the URDFs of real robots (the six
//! in `tests/data/urdf/real/` and 67 others), every such frame has a non-optical parent
//! and is judged; what is left out is of three kinds:
//!
//! - a frame with `optical` in its name that ends otherwise (`camera_optical_chin` under
//!   `camera_chin` in Unitree's Go1, rotated by the REP 103 rotation): the name rule does
//!   not recognise it, so nothing judges it;
//! - an optical frame whose parent is an optical frame too (a depth optical frame under a
//!   colour optical frame): REP 103 fixes the rotation between a body frame and its
//!   optical frame, not between two optical frames;
//! - an optical frame at the root of its tree whose children are all optical: there is no
//!   body frame to judge it against.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use crate::convention::optical_stem;

/// Why an optical frame is not judged by [`super::optical_edge`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OpticalSkip {
    /// Named with `optical` but not `*_optical_frame` or `*_optical`: not recognised.
    UnrecognisedName,
    /// Its parent is an optical frame too.
    OpticalParent,
    /// A root whose children are all optical frames.
    OpticalChildrenOnly,
}

impl OpticalSkip {
    /// The snake_case name used in JSON.
    pub fn name(self) -> &'static str {
        match self {
            OpticalSkip::UnrecognisedName => "unrecognised_name",
            OpticalSkip::OpticalParent => "optical_parent",
            OpticalSkip::OpticalChildrenOnly => "optical_children_only",
        }
    }
}

/// One optical frame the check does not judge.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SkippedOptical {
    /// The frame.
    pub frame: String,
    /// Its parent (`None` at a root).
    pub parent: Option<String>,
    /// Why it is not judged.
    pub reason: OpticalSkip,
    /// The same in words.
    pub message: String,
}

/// The optical frames of a tree: the judged ones, and the others with the reason.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct OpticalCoverage {
    /// Optical frames whose edge to a non-optical frame is judged, sorted.
    pub judged: Vec<String>,
    /// Frames named like optical frames that are not judged, sorted by frame.
    pub skipped: Vec<SkippedOptical>,
}

/// The coverage of [`super::optical_edge`] on a tree given by its `(parent, child)` edges.
///
/// ```
/// use frame_audit::check::{OpticalSkip, optical_coverage};
///
/// let coverage = optical_coverage([
///     ("camera_link", "camera_color_optical_frame"),
///     ("camera_color_optical_frame", "camera_depth_optical_frame"),
///     ("camera_chin", "camera_optical_chin"),
/// ]);
/// assert_eq!(coverage.judged, ["camera_color_optical_frame"]);
/// let reasons: Vec<_> = coverage.skipped.iter().map(|s| s.reason).collect();
/// assert_eq!(reasons, [OpticalSkip::OpticalParent, OpticalSkip::UnrecognisedName]);
/// ```
pub fn optical_coverage<'a>(
    edges: impl IntoIterator<Item = (&'a str, &'a str)>,
) -> OpticalCoverage {
    let mut parents: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    let mut children: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for (parent, child) in edges {
        parents.entry(child).or_default().insert(parent);
        children.entry(parent).or_default().insert(child);
    }
    let frames: BTreeSet<&str> = parents.keys().chain(children.keys()).copied().collect();
    let optical = |f: &str| optical_stem(f).is_some();
    let mut coverage = OpticalCoverage::default();
    for frame in frames {
        let up = parents.get(frame);
        let parent = up.and_then(|p| p.iter().next()).map(|p| (*p).to_owned());
        if !optical(frame) {
            if frame.contains("optical") {
                coverage.skipped.push(SkippedOptical {
                    frame: frame.to_owned(),
                    parent: parent.clone(),
                    reason: OpticalSkip::UnrecognisedName,
                    message: format!(
                        "{frame}{} is named like an optical frame, but only *_optical_frame \
                         and *_optical names are judged against the REP 103 optical rotation",
                        parent
                            .as_ref()
                            .map_or(String::new(), |p| format!(" (under {p})"))
                    ),
                });
            }
            continue;
        }
        let neighbours = up
            .into_iter()
            .flatten()
            .chain(children.get(frame).into_iter().flatten());
        if neighbours.clone().any(|n| !optical(n)) {
            coverage.judged.push(frame.to_owned());
            continue;
        }
        let (reason, message) = match &parent {
            Some(p) => (
                OpticalSkip::OpticalParent,
                format!(
                    "{frame} is under {p}, an optical frame too: REP 103 fixes the rotation \
                     between a body frame and its optical frame, not between two optical \
                     frames"
                ),
            ),
            None => (
                OpticalSkip::OpticalChildrenOnly,
                format!(
                    "{frame} is a root whose children are optical frames: no body frame to \
                     judge it against"
                ),
            ),
        };
        coverage.skipped.push(SkippedOptical {
            frame: frame.to_owned(),
            parent,
            reason,
            message,
        });
    }
    coverage
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_reason_is_given_and_a_body_child_makes_an_optical_root_judged() {
        let coverage = optical_coverage([
            ("a_optical", "b_optical_frame"),
            ("camera_optical_frame", "camera_link"),
        ]);
        assert_eq!(coverage.judged, ["camera_optical_frame"]);
        let skipped: Vec<(&str, OpticalSkip)> = coverage
            .skipped
            .iter()
            .map(|s| (s.frame.as_str(), s.reason))
            .collect();
        assert_eq!(
            skipped,
            [
                ("a_optical", OpticalSkip::OpticalChildrenOnly),
                ("b_optical_frame", OpticalSkip::OpticalParent)
            ]
        );
        assert!(
            optical_coverage([("base_link", "laser")])
                .skipped
                .is_empty()
        );
    }
}
