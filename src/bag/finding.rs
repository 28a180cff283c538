//! Bag findings: one line per (check, edge), with a count and the first and last log time,
//! never one line per message.

use std::collections::HashMap;
use std::fmt;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::check::{CheckKind, Severity};

/// Which bag check produced a finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum BagCheck {
    /// A NaN or infinite translation or rotation (tf2 refuses the sample).
    NonFinite,
    /// `| |q|^2 - 1 | > 0.01` (tf2 refuses the sample as a denormalized quaternion).
    QuaternionInvalid,
    /// `| |q| - 1 |` above 1e-6 but inside tf2's tolerance: accepted, not to be trusted.
    QuaternionUntrusted,
    /// An empty `frame_id` or `child_frame_id` (tf2 refuses the sample).
    EmptyFrame,
    /// A frame published as its own parent (tf2 refuses the sample).
    SelfParent,
    /// A child published under two parents (re-parenting).
    TwoParents,
    /// The edges form a cycle.
    Cycle,
    /// The frames form more than one tree.
    Disconnected,
    /// The same frame appears with and without a leading `/` (two frames for tf2).
    LeadingSlash,
    /// A message `frame_id` that no transform ever names.
    FrameNotInTree,
    /// A gap between two samples of an edge much longer than the edge's own period.
    Stall,
    /// A stamp earlier than the previous stamp of the same edge.
    StampBackwards,
    /// The same stamp twice in a row on an edge (tf2's `TF_REPEATED_DATA`).
    RepeatedStamp,
    /// A stamp later than the time the sample was logged.
    StampAheadOfLog,
    /// A stamp that lags its log time by more than the largest tolerated age.
    Delay,
    /// A stamp from another clock than the log time (sim time against wall time).
    ClockDomain,
    /// A static edge whose value changes.
    StaticChanged,
    /// A static edge first sent long after the bag started.
    StaticLate,
    /// An edge sent both as static and as dynamic.
    StaticAndDynamic,
    /// A finding of one of the library's geometry checks ([`crate::check`]).
    Geometry(CheckKind),
    /// A transform topic whose schema is not `tf2_msgs/msg/TFMessage` in CDR.
    UnknownSchema,
    /// A message that could not be decoded.
    Undecodable,
    /// The bag holds no transform topic at all.
    NoTransforms,
    /// The file ends before its footer (a recorder that crashed), or is corrupt after some
    /// point: the audit covers what was read.
    Truncated,
    /// A static edge of a split bag (a rosbag2 directory of several files) that a later
    /// file lacks: playing that file alone loses it (informational).
    StaticNotInLaterFile,
    /// The samples of one dynamic edge alternate between two groups of values: two
    /// publishers of one child (roswtf's "multiple authority").
    TwoPublishers,
    /// A frame named like an optical frame that the optical convention check does not
    /// judge, and why (informational; [`crate::check::optical_coverage`]).
    OpticalNotJudged,
    /// Sensor messages in a frame tf2 refuses or does not know (`unknown_frame`).
    SensorUnknownFrame,
    /// Sensor messages tf2 never transforms into the target, up to the end of the bag.
    SensorNotTransformable,
    /// Sensor messages whose transform arrives later than the wait (`--wait`).
    SensorLate,
}

impl BagCheck {
    /// The snake_case name used in JSON and recordings.
    pub fn name(self) -> &'static str {
        match self {
            BagCheck::NonFinite => "non_finite",
            BagCheck::QuaternionInvalid => "quaternion_invalid",
            BagCheck::QuaternionUntrusted => "quaternion_untrusted",
            BagCheck::EmptyFrame => "empty_frame",
            BagCheck::SelfParent => "self_parent",
            BagCheck::TwoParents => "two_parents",
            BagCheck::Cycle => "cycle",
            BagCheck::Disconnected => "disconnected",
            BagCheck::LeadingSlash => "leading_slash",
            BagCheck::FrameNotInTree => "frame_not_in_tree",
            BagCheck::Stall => "stall",
            BagCheck::StampBackwards => "stamp_backwards",
            BagCheck::RepeatedStamp => "repeated_stamp",
            BagCheck::StampAheadOfLog => "stamp_ahead_of_log",
            BagCheck::Delay => "delay",
            BagCheck::ClockDomain => "clock_domain",
            BagCheck::StaticChanged => "static_changed",
            BagCheck::StaticLate => "static_late",
            BagCheck::StaticAndDynamic => "static_and_dynamic",
            BagCheck::Geometry(kind) => kind.name(),
            BagCheck::UnknownSchema => "unknown_schema",
            BagCheck::Undecodable => "undecodable",
            BagCheck::NoTransforms => "no_transforms",
            BagCheck::Truncated => "truncated",
            BagCheck::StaticNotInLaterFile => "static_not_in_later_file",
            BagCheck::TwoPublishers => "two_publishers",
            BagCheck::OpticalNotJudged => "optical_not_judged",
            BagCheck::SensorUnknownFrame => "sensor_unknown_frame",
            BagCheck::SensorNotTransformable => "sensor_not_transformable",
            BagCheck::SensorLate => "sensor_late",
        }
    }
}

impl fmt::Display for BagCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for BagCheck {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// Every check but the geometry ones, whose names are [`CheckKind`]'s.
const NON_GEOMETRY: [BagCheck; 29] = [
    BagCheck::NonFinite,
    BagCheck::QuaternionInvalid,
    BagCheck::QuaternionUntrusted,
    BagCheck::EmptyFrame,
    BagCheck::SelfParent,
    BagCheck::TwoParents,
    BagCheck::Cycle,
    BagCheck::Disconnected,
    BagCheck::LeadingSlash,
    BagCheck::FrameNotInTree,
    BagCheck::Stall,
    BagCheck::StampBackwards,
    BagCheck::RepeatedStamp,
    BagCheck::StampAheadOfLog,
    BagCheck::Delay,
    BagCheck::ClockDomain,
    BagCheck::StaticChanged,
    BagCheck::StaticLate,
    BagCheck::StaticAndDynamic,
    BagCheck::UnknownSchema,
    BagCheck::Undecodable,
    BagCheck::NoTransforms,
    BagCheck::Truncated,
    BagCheck::StaticNotInLaterFile,
    BagCheck::TwoPublishers,
    BagCheck::OpticalNotJudged,
    BagCheck::SensorUnknownFrame,
    BagCheck::SensorNotTransformable,
    BagCheck::SensorLate,
];

/// From its JSON name, so a report read back (a fleet's workers send theirs as JSON) is
/// the report that was written. `clock_domain` is both a bag check and a geometry check's
/// name: the bag's own check, the one a bag report holds.
impl<'de> Deserialize<'de> for BagCheck {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        if let Some(check) = NON_GEOMETRY.iter().find(|c| c.name() == name) {
            return Ok(*check);
        }
        CheckKind::deserialize(serde::de::value::StrDeserializer::<D::Error>::new(&name))
            .map(BagCheck::Geometry)
            .map_err(|_| serde::de::Error::unknown_variant(&name, &["a bag check's name"]))
    }
}

/// One grouped finding: every occurrence of one check on one edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BagFinding {
    /// The check.
    pub check: BagCheck,
    /// How bad the worst occurrence is.
    pub severity: Severity,
    /// The edge's parent frame as published (empty when the finding has no edge).
    pub parent: String,
    /// The edge's child frame as published (or the frame the finding is about).
    pub child: String,
    /// How many samples (or structures) it concerns.
    pub count: u64,
    /// Log time of the first occurrence, nanoseconds.
    pub first_log_time_ns: i64,
    /// Log time of the last occurrence, nanoseconds.
    pub last_log_time_ns: i64,
    /// The worst occurrence, with its numbers, in words a person can act on.
    pub message: String,
}

impl BagFinding {
    /// Writes the finding with its log times in seconds after `start_ns` (the bag's first
    /// message), as the human report shows them.
    pub(crate) fn write_relative(&self, f: &mut fmt::Formatter<'_>, start_ns: i64) -> fmt::Result {
        self.write_head(f)?;
        write!(
            f,
            " x{} (log {:+.3} .. {:+.3} s): {}",
            self.count,
            self.first_log_time_ns.saturating_sub(start_ns) as f64 * 1e-9,
            self.last_log_time_ns.saturating_sub(start_ns) as f64 * 1e-9,
            self.message
        )
    }

    fn write_head(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}] {}", self.severity, self.check)?;
        match (self.parent.is_empty(), self.child.is_empty()) {
            (true, true) => {}
            (true, false) => write!(f, " {}", self.child)?,
            _ => write!(f, " {} -> {}", self.parent, self.child)?,
        }
        Ok(())
    }
}

impl fmt::Display for BagFinding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_head(f)?;
        write!(
            f,
            " x{} (log {:.3} .. {:.3} s): {}",
            self.count,
            self.first_log_time_ns as f64 * 1e-9,
            self.last_log_time_ns as f64 * 1e-9,
            self.message
        )
    }
}

struct Group {
    finding: BagFinding,
    worst: f64,
}

/// Collects occurrences into one [`BagFinding`] per (check, parent, child).
#[derive(Default)]
pub(crate) struct FindingSet {
    groups: HashMap<(BagCheck, String, String), Group>,
}

impl FindingSet {
    /// Records one occurrence. `measured` ranks occurrences (the group keeps the message
    /// of the worst); `message` is only called when this occurrence becomes the worst.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn add(
        &mut self,
        check: BagCheck,
        severity: Severity,
        parent: &str,
        child: &str,
        log_time_ns: i64,
        measured: f64,
        message: impl FnOnce() -> String,
    ) {
        self.add_many(
            check,
            severity,
            parent,
            child,
            1,
            (log_time_ns, log_time_ns),
            measured,
            message,
        );
    }

    /// Records `count` occurrences spanning `log_range_ns` at once.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn add_many(
        &mut self,
        check: BagCheck,
        severity: Severity,
        parent: &str,
        child: &str,
        count: u64,
        log_range_ns: (i64, i64),
        measured: f64,
        message: impl FnOnce() -> String,
    ) {
        let key = (check, parent.to_owned(), child.to_owned());
        match self.groups.get_mut(&key) {
            Some(group) => {
                let f = &mut group.finding;
                f.count += count;
                f.first_log_time_ns = f.first_log_time_ns.min(log_range_ns.0);
                f.last_log_time_ns = f.last_log_time_ns.max(log_range_ns.1);
                f.severity = f.severity.max(severity);
                // NaN never ranks above a number already kept, so `>` keeps the first.
                if measured > group.worst {
                    group.worst = measured;
                    f.message = message();
                }
            }
            None => {
                let finding = BagFinding {
                    check,
                    severity,
                    parent: key.1.clone(),
                    child: key.2.clone(),
                    count,
                    first_log_time_ns: log_range_ns.0,
                    last_log_time_ns: log_range_ns.1,
                    message: message(),
                };
                self.groups.insert(
                    key,
                    Group {
                        finding,
                        worst: measured,
                    },
                );
            }
        }
    }

    /// The findings, most severe first, then by first log time, check and edge.
    pub(crate) fn into_sorted(self) -> Vec<BagFinding> {
        let mut findings: Vec<BagFinding> = self.groups.into_values().map(|g| g.finding).collect();
        sort_findings(&mut findings);
        findings
    }
}

/// Most severe first, then by first log time, check name and edge.
pub(crate) fn sort_findings(findings: &mut [BagFinding]) {
    findings.sort_by(|a, b| {
        b.severity
            .cmp(&a.severity)
            .then(a.first_log_time_ns.cmp(&b.first_log_time_ns))
            .then(a.check.name().cmp(b.check.name()))
            .then(a.parent.cmp(&b.parent))
            .then(a.child.cmp(&b.child))
    });
}
