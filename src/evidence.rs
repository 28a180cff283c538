//! The evidence record: one saved artifact that preserves everything needed to compare two
//! runs or replay a failing one — the exact edges used (f64, with unit, stamp, static flag,
//! authority, and for an interpolated hop both samples and the factor), the query, the
//! outputs, the tolerances and options, the latency budget and measured ages, the seed, the
//! metric definitions and the failure labels.
//!
//! The record is plain serde data with a `schema_version`, written as JSON. Frame names are
//! strings here, not interned ids, so reading a record never grows the interner.
//!
//! ```
//! use frame_audit::evidence::{EvidenceRecord, LookupEvidence, QueryTime};
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::check::Tolerances;
//! use frame_audit::{Stamp, Transform};
//!
//! let tree = FrameTree::new();
//! for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
//!     tree.set_transform(
//!         &Transform::builder("odom", "base_link")
//!             .translation_m([x, 0.0, 0.0])
//!             .stamp(Stamp::from_secs_f64(t_s)?)
//!             .build()?,
//!     )?;
//! }
//! let at = Stamp::from_secs_f64(1.25)?;
//! let trace = tree.lookup_traced("odom", "base_link", at)?;
//! let mut record = EvidenceRecord::new(Tolerances::default(), [0.0; 3]);
//! record
//!     .lookups
//!     .push(LookupEvidence::from_trace(&trace, QueryTime::At(at.nanos()), [0.0; 3], &[]));
//! let json = record.to_json()?;
//! let back = EvidenceRecord::from_json(&json)?;
//! assert!(record.compare(&back).is_equal());
//! assert_eq!(back.lookups[0].output.as_ref().unwrap().probe_in_target_m, [0.25, 0.0, 0.0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::check::{Finding, Tolerances};
use crate::frame::LengthUnit;
use crate::tree::{Hop, HopDirection, HopSamples, LookupTrace, Pose};

/// The schema version this build writes and reads.
pub const SCHEMA_VERSION: u32 = 1;

/// Why an evidence record could not be read or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EvidenceError {
    /// The text is not a valid evidence record.
    #[error("not a frame-audit evidence record (line {line}, column {column}): {reason}")]
    Malformed {
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What the JSON parser expected.
        reason: String,
    },
    /// A record of a schema this build does not know.
    #[error(
        "evidence record has schema_version {found}; this frame-audit reads version \
         {SCHEMA_VERSION}"
    )]
    UnknownSchema {
        /// The version found in the record.
        found: u32,
    },
    /// Serialising failed (a non-finite number cannot be written as JSON).
    #[error("cannot write the evidence record: {reason}")]
    Write {
        /// The serialiser's reason.
        reason: String,
    },
}

/// A whole run's evidence: configuration once, then every audited lookup.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvidenceRecord {
    /// [`SCHEMA_VERSION`] when written by this build.
    pub schema_version: u32,
    /// The frame-audit version that made the record.
    pub frame_audit_version: String,
    /// Tolerances, probe point and latency budget the checks ran with.
    pub configuration: Configuration,
    /// The random seed, where the run used one.
    pub seed: Option<u64>,
    /// What each reported number means.
    pub metrics: Vec<MetricDefinition>,
    /// Every audited lookup, in call order.
    pub lookups: Vec<LookupEvidence>,
}

/// How the checks were configured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Configuration {
    /// Every tolerance the checks used.
    pub tolerances: Tolerances,
    /// The probe point pushed through each chain, in its source frame, metres.
    pub probe_m: [f64; 3],
    /// The latency budget: the largest age a dynamic edge may have at the query time, ns.
    pub latency_budget_ns: i64,
    /// What the per-hop residual was measured against (`"nominal tree"`), if anything.
    pub reference: Option<String>,
}

/// When a lookup was evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QueryTime {
    /// tf2's latest common time.
    Latest,
    /// At this stamp, nanoseconds.
    At(i64),
}

/// What a lookup asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Query {
    /// The frame the answer maps into.
    pub target: String,
    /// The frame the answer maps from.
    pub source: String,
    /// The time asked for.
    pub time: QueryTime,
    /// The time the chain was evaluated at (the latest common time for `latest`), ns.
    pub evaluated_at_ns: i64,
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
    /// Age of the data at the query time, ns (none for a static edge).
    pub age_ns: Option<i64>,
}

/// What a lookup produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputEvidence {
    /// `target_from_source`.
    pub transform: PoseEvidence,
    /// The probe point in the source frame, metres.
    pub probe_in_source_m: [f64; 3],
    /// Where the chain put it in the target frame, metres.
    pub probe_in_target_m: [f64; 3],
    /// The residual per hop against the reference, metres (empty without a reference).
    pub residual_per_hop_m: Vec<f64>,
}

/// The category of a failure, from the source method's list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCategory {
    /// The robot saw the world wrong.
    Perception,
    /// The robot's estimate of its own state was wrong.
    State,
    /// The plan was wrong.
    Planning,
    /// The execution was wrong.
    Control,
    /// The measurement of success was wrong.
    Evaluation,
}

/// One finding, as a failure label.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailureLabel {
    /// The check's name (`unit_plausibility`, ...).
    pub check: String,
    /// `info`, `warn` or `error`.
    pub severity: String,
    /// The edge's parent (the into-frame of the subject).
    pub parent: String,
    /// The edge's child (the from-frame of the subject).
    pub child: String,
    /// The edge's index in the chain (composition order), for an edge finding.
    pub hop: Option<usize>,
    /// The time the finding refers to, ns.
    pub stamp_ns: i64,
    /// The measured value.
    pub measured: f64,
    /// The threshold it was compared with.
    pub threshold: f64,
    /// What happened and what to do.
    pub message: String,
    /// The caller's category, when one was given.
    pub category: Option<FailureCategory>,
}

impl From<&Finding> for FailureLabel {
    fn from(finding: &Finding) -> Self {
        FailureLabel {
            check: finding.check.name().to_owned(),
            severity: finding.severity.to_string(),
            parent: finding.subject.into.as_str().to_owned(),
            child: finding.subject.from.as_str().to_owned(),
            hop: finding.hop,
            stamp_ns: finding.stamp.nanos(),
            measured: finding.measured,
            threshold: finding.threshold,
            message: finding.message.clone(),
            category: None,
        }
    }
}

/// What a reported number means: its name, unit, frame and definition.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricDefinition {
    /// The field it names (`residual_per_hop_m`).
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// The frame it is measured in.
    pub frame: String,
    /// What it is.
    pub definition: String,
}

/// One audited lookup: the query, the exact edges, the output and the failures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookupEvidence {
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

fn sample(stamp: crate::frame::Stamp, pose: Pose) -> SampleEvidence {
    SampleEvidence {
        stamp_ns: stamp.nanos(),
        pose: pose.into(),
    }
}

fn edge_evidence(hop: &Hop, query_ns: i64) -> EdgeEvidence {
    let source = match hop.samples {
        HopSamples::Static { stamp } => HopSource::Static(sample(stamp, hop.parent_from_child)),
        HopSamples::Exact { stamp } => HopSource::Exact(sample(stamp, hop.parent_from_child)),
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
    };
    // The age of interpolated data is that of its later sample: the newest it used.
    let data_ns = match source {
        HopSource::Static(_) => None,
        HopSource::Exact(s) => Some(s.stamp_ns),
        HopSource::Between { later, .. } => Some(later.stamp_ns),
    };
    EdgeEvidence {
        parent: hop.parent.as_str().to_owned(),
        child: hop.child.as_str().to_owned(),
        direction: hop.direction,
        unit: hop.unit,
        is_static: hop.is_static,
        authority: hop.authority.as_deref().map(str::to_owned),
        source,
        parent_from_child: hop.parent_from_child.into(),
        age_ns: data_ns.map(|d| query_ns.saturating_sub(d)),
    }
}

impl LookupEvidence {
    /// The evidence of a traced lookup: its exact edges, the probe pushed through them,
    /// and the findings the checks produced for it.
    pub fn from_trace(
        trace: &LookupTrace,
        time: QueryTime,
        probe_in_source_m: [f64; 3],
        findings: &[Finding],
    ) -> LookupEvidence {
        let evaluated_at_ns = trace.stamp.nanos();
        let query_ns = match time {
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
            query: Query {
                target: trace.transform.into_frame().as_str().to_owned(),
                source: trace.transform.from_frame().as_str().to_owned(),
                time,
                evaluated_at_ns,
            },
            edges: trace
                .hops
                .iter()
                .map(|h| edge_evidence(h, query_ns))
                .collect(),
            output: Some(OutputEvidence {
                transform: pose,
                probe_in_source_m,
                probe_in_target_m: trace.transform.apply_point(probe_in_source_m),
                residual_per_hop_m: Vec::new(),
            }),
            error: None,
            failures: findings.iter().map(FailureLabel::from).collect(),
        }
    }
}

/// The metric definitions every record carries.
fn standard_metrics() -> Vec<MetricDefinition> {
    let metric = |name: &str, unit: &str, frame: &str, definition: &str| MetricDefinition {
        name: name.to_owned(),
        unit: unit.to_owned(),
        frame: frame.to_owned(),
        definition: definition.to_owned(),
    };
    vec![
        metric(
            "residual_per_hop_m",
            "m",
            "the into-frame of hop k",
            "distance between the probe point pushed through the first k hops of the chain \
             and through the same hops of the reference chain",
        ),
        metric(
            "probe_in_target_m",
            "m",
            "the query's target frame",
            "the probe point (configuration.probe_m, in the source frame) mapped by the \
             lookup's answer",
        ),
        metric(
            "age_ns",
            "ns",
            "-",
            "query time minus the stamp of the newest sample an edge's value used",
        ),
    ]
}

impl EvidenceRecord {
    /// An empty record made by this build, with the given configuration.
    pub fn new(tolerances: Tolerances, probe_m: [f64; 3]) -> EvidenceRecord {
        EvidenceRecord {
            schema_version: SCHEMA_VERSION,
            frame_audit_version: env!("CARGO_PKG_VERSION").to_owned(),
            configuration: Configuration {
                latency_budget_ns: tolerances.max_age_ns,
                tolerances,
                probe_m,
                reference: None,
            },
            seed: None,
            metrics: standard_metrics(),
            lookups: Vec::new(),
        }
    }

    /// The record as pretty-printed JSON.
    ///
    /// # Errors
    /// [`EvidenceError::Write`] when a number is not finite (JSON has no NaN).
    pub fn to_json(&self) -> Result<String, EvidenceError> {
        serde_json::to_string_pretty(self).map_err(|e| EvidenceError::Write {
            reason: e.to_string(),
        })
    }

    /// Reads a record written by [`EvidenceRecord::to_json`].
    ///
    /// # Errors
    /// [`EvidenceError::Malformed`] with the line and column of the first problem, or
    /// [`EvidenceError::UnknownSchema`] for a record of another schema version.
    pub fn from_json(text: &str) -> Result<EvidenceRecord, EvidenceError> {
        #[derive(Deserialize)]
        struct Version {
            schema_version: u32,
        }
        let malformed = |e: serde_json::Error| EvidenceError::Malformed {
            line: e.line(),
            column: e.column(),
            reason: e.to_string(),
        };
        // The version first, so a newer record is named as such, not as malformed.
        let version: Version = serde_json::from_str(text).map_err(malformed)?;
        if version.schema_version != SCHEMA_VERSION {
            return Err(EvidenceError::UnknownSchema {
                found: version.schema_version,
            });
        }
        serde_json::from_str(text).map_err(malformed)
    }

    /// How this record differs from `other`: inputs, configuration, outputs, findings.
    pub fn compare(&self, other: &EvidenceRecord) -> Comparison {
        let mut differences = Vec::new();
        if self.configuration != other.configuration || self.seed != other.seed {
            differences.push(Difference::Configuration);
        }
        if self.lookups.len() != other.lookups.len() {
            differences.push(Difference::LookupCount {
                left: self.lookups.len(),
                right: other.lookups.len(),
            });
        }
        for (index, (a, b)) in self.lookups.iter().zip(&other.lookups).enumerate() {
            if a.query != b.query || a.edges != b.edges {
                differences.push(Difference::Inputs { lookup: index });
            }
            if a.output != b.output || a.error != b.error {
                differences.push(Difference::Outputs {
                    lookup: index,
                    probe_distance_m: largest_output_difference(a, b),
                });
            }
            let checks = |l: &LookupEvidence| {
                let mut v: Vec<(String, String, String)> = l
                    .failures
                    .iter()
                    .map(|f| (f.check.clone(), f.parent.clone(), f.child.clone()))
                    .collect();
                v.sort();
                v
            };
            let (left, right) = (checks(a), checks(b));
            if left != right {
                differences.push(Difference::Findings {
                    lookup: index,
                    only_left: left
                        .iter()
                        .filter(|c| !right.contains(c))
                        .cloned()
                        .collect(),
                    only_right: right
                        .iter()
                        .filter(|c| !left.contains(c))
                        .cloned()
                        .collect(),
                });
            }
        }
        Comparison { differences }
    }
}

fn largest_output_difference(a: &LookupEvidence, b: &LookupEvidence) -> Option<f64> {
    let (a, b) = (a.output.as_ref()?, b.output.as_ref()?);
    let squared: f64 = a
        .probe_in_target_m
        .iter()
        .zip(b.probe_in_target_m)
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    Some(squared.sqrt())
}

/// One way two records differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum Difference {
    /// Tolerances, probe, budget, reference or seed differ.
    Configuration,
    /// The records hold different numbers of lookups (the rest are compared pairwise).
    LookupCount {
        /// Lookups in the left record.
        left: usize,
        /// Lookups in the right record.
        right: usize,
    },
    /// Lookup `lookup` asked something else or used other edges.
    Inputs {
        /// Its index.
        lookup: usize,
    },
    /// Lookup `lookup` produced another answer.
    Outputs {
        /// Its index.
        lookup: usize,
        /// How far apart the two answers put the probe point in the target frame, metres.
        probe_distance_m: Option<f64>,
    },
    /// Lookup `lookup` has findings (check, parent, child) only one side has.
    Findings {
        /// Its index.
        lookup: usize,
        /// Findings only in the left record.
        only_left: Vec<(String, String, String)>,
        /// Findings only in the right record.
        only_right: Vec<(String, String, String)>,
    },
}

/// The result of [`EvidenceRecord::compare`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Every difference found, in lookup order.
    pub differences: Vec<Difference>,
}

impl Comparison {
    /// `true` when the two records are the same run.
    pub fn is_equal(&self) -> bool {
        self.differences.is_empty()
    }

    /// `true` when both were made on the same inputs and configuration.
    pub fn same_inputs_and_configuration(&self) -> bool {
        !self.differences.iter().any(|d| {
            matches!(
                d,
                Difference::Configuration
                    | Difference::LookupCount { .. }
                    | Difference::Inputs { .. }
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Stamp;
    use crate::transform::Transform;
    use crate::tree::FrameTree;

    fn tree(mount_x_m: f64) -> FrameTree {
        let tree = FrameTree::new();
        tree.set_static_transform(
            &Transform::builder("base_link", "camera_link")
                .translation_m([mount_x_m, 0.0, 0.3])
                .static_edge()
                .authority("robot.urdf")
                .build()
                .unwrap(),
        )
        .unwrap();
        for (t_s, x) in [(1.0, 0.0), (2.0, 1.0)] {
            tree.set_transform(
                &Transform::builder("odom", "base_link")
                    .rpy(0.0, 0.0, 0.1 * t_s)
                    .translation_m([x, 0.0, 0.0])
                    .stamp(Stamp::from_secs_f64(t_s).unwrap())
                    .build()
                    .unwrap(),
            )
            .unwrap();
        }
        tree
    }

    fn record(mount_x_m: f64, tolerances: Tolerances) -> EvidenceRecord {
        let at = Stamp::from_secs_f64(1.5).unwrap();
        let trace = tree(mount_x_m)
            .lookup_traced("odom", "camera_link", at)
            .unwrap();
        let mut record = EvidenceRecord::new(tolerances, [0.5, 0.4, 1.0]);
        record.lookups.push(LookupEvidence::from_trace(
            &trace,
            QueryTime::At(at.nanos()),
            [0.5, 0.4, 1.0],
            &[],
        ));
        record
    }

    #[test]
    fn an_interpolated_hop_keeps_both_samples_and_the_factor() {
        let r = record(0.1, Tolerances::default());
        let edges = &r.lookups[0].edges;
        assert_eq!(edges.len(), 2);
        assert_eq!(
            (edges[0].parent.as_str(), edges[0].child.as_str()),
            ("base_link", "camera_link")
        );
        assert!(matches!(edges[0].source, HopSource::Static(_)));
        match edges[1].source {
            HopSource::Between {
                earlier,
                later,
                factor,
            } => {
                assert_eq!(earlier.stamp_ns, 1_000_000_000);
                assert_eq!(later.stamp_ns, 2_000_000_000);
                assert_eq!(later.pose.translation_m, [1.0, 0.0, 0.0]);
                assert!((factor - 0.5).abs() < 1e-15);
            }
            other => panic!("expected an interpolated hop, got {other:?}"),
        }
        assert_eq!(edges[1].age_ns, Some(-500_000_000));
        assert_eq!(edges[0].authority.as_deref(), Some("robot.urdf"));
    }

    #[test]
    fn json_round_trips_bit_for_bit() {
        let r = record(0.123456789012345, Tolerances::default());
        let back = EvidenceRecord::from_json(&r.to_json().unwrap()).unwrap();
        assert_eq!(back, r);
        assert!(r.compare(&back).is_equal());
    }

    #[test]
    fn compare_tells_inputs_from_configuration_from_outputs() {
        let base = record(0.1, Tolerances::default());
        let moved = record(0.2, Tolerances::default());
        let strict = record(
            0.1,
            Tolerances {
                max_age_ns: 1,
                ..Tolerances::default()
            },
        );
        let c = base.compare(&moved);
        assert!(!c.is_equal() && !c.same_inputs_and_configuration());
        assert!(c.differences.iter().any(|d| matches!(
            d,
            Difference::Outputs { probe_distance_m: Some(m), .. } if (m - 0.1).abs() < 1e-9
        )));
        let c = base.compare(&strict);
        assert_eq!(c.differences, vec![Difference::Configuration]);
    }

    #[test]
    fn bad_text_and_other_schemas_are_named() {
        assert!(matches!(
            EvidenceRecord::from_json("{\"schema_version\": 99}"),
            Err(EvidenceError::UnknownSchema { found: 99 })
        ));
        match EvidenceRecord::from_json("{\n  \"schema_version\": 1,\n  oops") {
            Err(EvidenceError::Malformed { line, .. }) => assert_eq!(line, 3),
            other => panic!("expected a malformed-record error, got {other:?}"),
        }
        let mut value: serde_json::Value =
            serde_json::from_str(&record(0.1, Tolerances::default()).to_json().unwrap()).unwrap();
        value["surprise"] = serde_json::Value::Bool(true);
        assert!(matches!(
            EvidenceRecord::from_json(&value.to_string()),
            Err(EvidenceError::Malformed { .. })
        ));
    }
}
