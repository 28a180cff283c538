//! One audited lookup: the query, the exact edges, the outputs and the failure labels.

use serde::{Deserialize, Serialize};

use super::label::FailureLabel;
use crate::check::Finding;
use crate::frame::{LengthUnit, Stamp};
use crate::tree::{Hop, HopDirection, HopSamples, LookupTime, LookupTrace, Pose};

/// When a lookup was evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QueryTime {
    /// tf2's latest common time.
    Latest,
    /// At this stamp, nanoseconds.
    At(i64),
}

impl From<LookupTime> for QueryTime {
    fn from(time: LookupTime) -> Self {
        match time {
            LookupTime::Latest => QueryTime::Latest,
            LookupTime::At(stamp) => QueryTime::At(stamp.nanos()),
        }
    }
}

impl From<QueryTime> for LookupTime {
    fn from(time: QueryTime) -> Self {
        match time {
            QueryTime::Latest => LookupTime::Latest,
            QueryTime::At(ns) => LookupTime::At(Stamp::from_nanos(ns)),
        }
    }
}

/// The source half of a time-travel lookup (tf2's advanced `lookupTransform`):
/// `fixed_from_source` at `source_time`; the target half is at [`Query::time`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeTravelEvidence {
    /// When the source side was evaluated.
    pub source_time: QueryTime,
    /// The frame that does not move.
    pub fixed: String,
}

/// What a lookup asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Query {
    /// The call (`lookup`, `lookup_at_times`, `can_transform`, ...).
    pub kind: String,
    /// The frame the answer maps into.
    pub target: String,
    /// The frame the answer maps from.
    pub source: String,
    /// The time asked for (the target side's, for time travel).
    pub time: QueryTime,
    /// For time travel: the source side's time and the fixed frame.
    #[serde(default)]
    pub time_travel: Option<TimeTravelEvidence>,
    /// The time the chain was evaluated at (the latest common time for `latest`), ns; none
    /// when the lookup failed.
    pub evaluated_at_ns: Option<i64>,
    /// The time the edges' ages were checked against, ns (the query's own time, or the
    /// program's newest stamp for `latest`); none when stamps were not checked (time
    /// travel mixes two times on purpose).
    pub checked_at_ns: Option<i64>,
}

/// A rigid pose, `parent_from_child` or `target_from_source`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseEvidence {
    /// Unit quaternion `[x, y, z, w]`.
    pub quat_xyzw: [f64; 4],
    /// Translation in metres.
    pub translation_m: [f64; 3],
}

impl From<Pose> for PoseEvidence {
    fn from(pose: Pose) -> Self {
        PoseEvidence {
            quat_xyzw: pose.rotation_xyzw,
            translation_m: pose.translation_m,
        }
    }
}

impl From<PoseEvidence> for Pose {
    fn from(pose: PoseEvidence) -> Self {
        Pose {
            rotation_xyzw: pose.quat_xyzw,
            translation_m: pose.translation_m,
        }
    }
}

/// A stored sample of an edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleEvidence {
    /// Its stamp, ns.
    pub stamp_ns: i64,
    /// Its value, `parent_from_child`.
    pub pose: PoseEvidence,
    /// For a transform of the caller's own, its linear part exactly as given, row by row
    /// (it may be no rotation; `pose` then holds the identity rotation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_rows: Option<[[f64; 3]; 3]>,
}

/// Which samples a hop's value came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum HopSource {
    /// A static edge's one value.
    Static(SampleEvidence),
    /// A sample at exactly the evaluation time.
    Exact(SampleEvidence),
    /// Interpolated: `factor` is 0 at `earlier`, 1 at `later`.
    Between {
        /// The earlier sample.
        earlier: SampleEvidence,
        /// The later sample.
        later: SampleEvidence,
        /// Position between them.
        factor: f64,
    },
}

impl HopSource {
    /// The edge's value these samples give, `parent_from_child`: the sample itself, or the
    /// tree's interpolation between the two (translation linear, rotation slerp).
    pub fn value(&self) -> Pose {
        match *self {
            HopSource::Static(s) | HopSource::Exact(s) => s.pose.into(),
            HopSource::Between {
                earlier,
                later,
                factor,
            } => Pose::from(earlier.pose).interpolate(&later.pose.into(), factor),
        }
    }
}

/// The reference's value of an edge (the nominal tree's), which the residual per hop was
/// measured against.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceEvidence {
    /// `parent_from_child` as the reference holds it at the evaluation time.
    pub parent_from_child: PoseEvidence,
    /// The unit the reference declared.
    pub unit: LengthUnit,
    /// For a reference transform of the caller's own, its linear part exactly as given,
    /// row by row (it may be no rotation; `parent_from_child` then holds the identity
    /// rotation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_rows: Option<[[f64; 3]; 3]>,
}

/// One exact edge of a lookup, in the order the hops are applied (source side first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeEvidence {
    /// The edge's parent frame.
    pub parent: String,
    /// The edge's child frame.
    pub child: String,
    /// `"up"` (child to parent) or `"down"`.
    pub direction: HopDirection,
    /// The unit the edge was declared in.
    pub unit: LengthUnit,
    /// Whether the edge holds at every time.
    pub is_static: bool,
    /// Who published it.
    pub authority: Option<String>,
    /// The samples used.
    pub source: HopSource,
    /// The edge's value at the evaluation time, `parent_from_child`.
    pub parent_from_child: PoseEvidence,
    /// The measured age (see the `age_ns` metric); none for a static edge.
    pub age_ns: Option<i64>,
    /// The reference's value of this edge, when the reference holds it.
    #[serde(default)]
    pub reference: Option<ReferenceEvidence>,
}

/// What a lookup produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputEvidence {
    /// `target_from_source`.
    pub transform: PoseEvidence,
    /// The probe point in the source frame, metres.
    pub probe_in_source_m: [f64; 3],
    /// Where the answer puts it in the target frame, metres.
    pub probe_in_target_m: [f64; 3],
    /// The residual per hop against the reference, metres (empty without a reference).
    pub residual_per_hop_m: Vec<f64>,
    /// For a known-point check, where the point is known to be in the target frame,
    /// metres (the probe is the point in the source frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expected_in_target_m: Option<[f64; 3]>,
}

impl OutputEvidence {
    /// The output of an answer `transform`: the probe point in the target frame is the
    /// answer applied to it (so a record read back from rows gives the same number).
    pub fn new(
        transform: PoseEvidence,
        probe_in_source_m: [f64; 3],
        residual_per_hop_m: Vec<f64>,
    ) -> OutputEvidence {
        OutputEvidence {
            transform,
            probe_in_source_m,
            probe_in_target_m: Pose::from(transform).apply_point(probe_in_source_m),
            residual_per_hop_m,
            expected_in_target_m: None,
        }
    }

    /// The same output with the known point's expected position in the target frame.
    pub fn with_expected(self, expected_in_target_m: Option<[f64; 3]>) -> OutputEvidence {
        OutputEvidence {
            expected_in_target_m,
            ..self
        }
    }
}

/// One audited lookup: the query, the exact edges, the output and the failures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookupEvidence {
    /// Its place among the recorded lookups (the recording's `lookup` timeline); not
    /// compared, since a replay numbers its own.
    #[serde(default)]
    pub seq: i64,
    /// What was asked.
    pub query: Query,
    /// The exact edges, in the order they were applied.
    pub edges: Vec<EdgeEvidence>,
    /// What it produced (none when the lookup failed).
    pub output: Option<OutputEvidence>,
    /// Why it failed, when it did.
    pub error: Option<String>,
    /// Every finding.
    pub failures: Vec<FailureLabel>,
}

fn sample(stamp: Stamp, pose: Pose) -> SampleEvidence {
    SampleEvidence {
        stamp_ns: stamp.nanos(),
        pose: pose.into(),
        linear_rows: None,
    }
}

/// The samples of a traced hop, with their poses.
pub(crate) fn hop_source(samples: HopSamples, parent_from_child: Pose) -> HopSource {
    match samples {
        HopSamples::Static { stamp } => HopSource::Static(sample(stamp, parent_from_child)),
        HopSamples::Exact { stamp } => HopSource::Exact(sample(stamp, parent_from_child)),
        HopSamples::Between {
            earlier,
            later,
            factor,
            earlier_pose,
            later_pose,
        } => HopSource::Between {
            earlier: sample(earlier, earlier_pose),
            later: sample(later, later_pose),
            factor,
        },
    }
}

fn edge_evidence(hop: &Hop, checked_at_ns: Option<i64>) -> EdgeEvidence {
    EdgeEvidence {
        parent: hop.parent.as_str().to_owned(),
        child: hop.child.as_str().to_owned(),
        direction: hop.direction,
        unit: hop.unit,
        is_static: hop.is_static,
        authority: hop.authority.as_deref().map(str::to_owned),
        source: hop_source(hop.samples, hop.parent_from_child),
        parent_from_child: hop.parent_from_child.into(),
        age_ns: checked_at_ns
            .filter(|_| !hop.is_static)
            .map(|at| at.saturating_sub(hop.stamp.nanos())),
        reference: None,
    }
}

impl LookupEvidence {
    /// The evidence of a traced lookup (`kind` `lookup`) with no reference: its exact
    /// edges, the probe pushed through them, and the findings the checks produced for it.
    pub fn from_trace(
        trace: &LookupTrace,
        time: QueryTime,
        probe_in_source_m: [f64; 3],
        findings: &[Finding],
    ) -> LookupEvidence {
        let evaluated_at_ns = trace.stamp.nanos();
        let checked_at_ns = match time {
            QueryTime::At(ns) => ns,
            QueryTime::Latest => evaluated_at_ns,
        };
        let pose = trace
            .transform
            .quat_xyzw()
            .map(|quat_xyzw| PoseEvidence {
                quat_xyzw,
                translation_m: trace.transform.translation_m().into(),
            })
            // A tree answer is rigid by construction; identity marks the impossible case.
            .unwrap_or(PoseEvidence {
                quat_xyzw: [0.0, 0.0, 0.0, 1.0],
                translation_m: [0.0; 3],
            });
        LookupEvidence {
            seq: 0,
            query: Query {
                kind: "lookup".to_owned(),
                target: trace.transform.into_frame().as_str().to_owned(),
                source: trace.transform.from_frame().as_str().to_owned(),
                time,
                time_travel: None,
                evaluated_at_ns: Some(evaluated_at_ns),
                checked_at_ns: Some(checked_at_ns),
            },
            edges: trace
                .hops
                .iter()
                .map(|h| edge_evidence(h, Some(checked_at_ns)))
                .collect(),
            output: Some(OutputEvidence::new(pose, probe_in_source_m, Vec::new())),
            error: None,
            failures: findings.iter().map(FailureLabel::from).collect(),
        }
    }
}
