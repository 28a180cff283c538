//! The evidence record: one saved artifact that preserves everything needed to compare two
//! runs or replay a failing one — the exact edges used (f64, with unit, stamp, static flag,
//! authority, and for an interpolated hop both samples and the factor), the query (time
//! travel too), the outputs, the tolerances and recorder options, the latency budget and
//! measured ages, the seed, the metric definitions and the failure labels.
//!
//! The record is plain serde data with a `schema_version`, written as JSON. Frame names are
//! strings here, not interned ids, so reading a record never grows the interner.
//!
//! Every recording carries its evidence as rows ([`rows`]): the run's header once, each
//! edge sample once, and one row per lookup that names its samples by id;
//! [`rows::assemble`] turns the rows back into a record, and [`crate::replay`] re-runs it.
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

mod bits;
mod compare;
mod config;
mod label;
mod lookup;
mod numbering;
pub mod rows;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::check::Tolerances;

pub use compare::{Comparison, Difference, EdgeChange, EdgeSide, LookupPair};
pub use config::{Configuration, MetricDefinition, RecorderSettings};
pub use label::{FailureCategory, FailureLabel};
#[cfg(feature = "rerun")]
pub(crate) use lookup::hop_source;
pub use lookup::{
    EdgeEvidence, HopSource, LookupEvidence, OutputEvidence, PoseEvidence, Query, QueryTime,
    ReferenceEvidence, SampleEvidence, TimeTravelEvidence,
};
pub use numbering::lookup_number;
use rows::EvidenceGap;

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
    /// Serialising failed. (A non-finite number does not fail here: serde_json writes it
    /// as `null`, which reading back refuses as [`EvidenceError::Malformed`].)
    #[error("cannot write the evidence record: {reason}")]
    Write {
        /// The serialiser's reason.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{}: {reason}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        reason: String,
    },
    /// Evidence rows without the run's header row (`frame_audit/evidence/run`): not a
    /// frame-audit recording, or one cut before its first rows.
    #[error(
        "no evidence header row ({}) among {rows} evidence rows: not a frame-audit \
         recording, or one cut short before its first rows",
        rows::ENTITY_RUN
    )]
    NoHeader {
        /// How many evidence rows there were.
        rows: usize,
    },
    /// The header row is not a valid header.
    #[error("the evidence header row is not valid: {reason}")]
    MalformedHeader {
        /// What the JSON parser expected.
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
    /// Tolerances, probe point, latency budget, reference and recorder options.
    pub configuration: Configuration,
    /// The random seed, where the run used one.
    pub seed: Option<u64>,
    /// What each reported number means.
    pub metrics: Vec<MetricDefinition>,
    /// Every audited lookup, in call order.
    pub lookups: Vec<LookupEvidence>,
    /// A perturbation test (`frame-audit perturb`): its request (point, noise model,
    /// samples, seed, latency), its result and the path as read, which
    /// [`crate::perturb::Perturbation::rerun`] reproduces bit for bit. Optional, so a
    /// record written before it existed still reads (the schema stays version 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perturbation: Option<crate::perturb::Perturbation>,
    /// What was missing when the record was assembled from a recording cut short (a
    /// lookup whose samples were never written, a row that is not valid evidence).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gaps: Vec<EvidenceGap>,
}

fn malformed(e: serde_json::Error) -> EvidenceError {
    EvidenceError::Malformed {
        line: e.line(),
        column: e.column(),
        reason: e.to_string(),
    }
}

/// Checks the `schema_version` of a JSON object first, so a newer record is named as
/// such, not as malformed.
pub(crate) fn check_schema(text: &str) -> Result<(), EvidenceError> {
    #[derive(Deserialize)]
    struct Version {
        schema_version: u32,
    }
    let version: Version = serde_json::from_str(text).map_err(malformed)?;
    if version.schema_version != SCHEMA_VERSION {
        return Err(EvidenceError::UnknownSchema {
            found: version.schema_version,
        });
    }
    Ok(())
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
                recorder: None,
            },
            seed: None,
            metrics: config::standard_metrics(),
            lookups: Vec::new(),
            perturbation: None,
            gaps: Vec::new(),
        }
    }

    /// The record as pretty-printed JSON.
    ///
    /// # Errors
    ///
    /// [`EvidenceError::Write`] if the serialiser refuses the record, which its plain
    /// fields never make it do. A number that is not finite is not refused here: JSON has no
    /// NaN, so it is written as `null`, which [`EvidenceRecord::from_json`] then refuses as
    /// [`EvidenceError::Malformed`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::check::Tolerances;
    /// use frame_audit::evidence::{EvidenceError, EvidenceRecord};
    /// let json = EvidenceRecord::new(Tolerances::default(), [0.5, 0.4, 1.0]).to_json()?;
    /// assert!(json.contains("\"schema_version\": 1"));
    /// let nan = EvidenceRecord::new(Tolerances::default(), [f64::NAN, 0.0, 0.0]).to_json();
    /// let nan = nan?;
    /// assert!(nan.contains("null"));
    /// assert!(matches!(EvidenceRecord::from_json(&nan), Err(EvidenceError::Malformed { .. })));
    /// # Ok::<(), EvidenceError>(())
    /// ```
    pub fn to_json(&self) -> Result<String, EvidenceError> {
        serde_json::to_string_pretty(self).map_err(|e| EvidenceError::Write {
            reason: e.to_string(),
        })
    }

    /// Reads a record written by [`EvidenceRecord::to_json`].
    ///
    /// # Errors
    ///
    /// [`EvidenceError::Malformed`] with the line and column of the first problem, or
    /// [`EvidenceError::UnknownSchema`] for a record of another schema version.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::check::Tolerances;
    /// use frame_audit::evidence::{EvidenceError, EvidenceRecord};
    /// let record = EvidenceRecord::new(Tolerances::default(), [0.5, 0.4, 1.0]);
    /// assert_eq!(EvidenceRecord::from_json(&record.to_json()?)?, record);
    /// let newer = EvidenceRecord::from_json(r#"{"schema_version": 99}"#);
    /// assert!(matches!(newer, Err(EvidenceError::UnknownSchema { found: 99 })));
    /// let cut = EvidenceRecord::from_json(r#"{"schema_version": 1, "seed": "#);
    /// assert!(matches!(cut, Err(EvidenceError::Malformed { line: 1, .. })));
    /// # Ok::<(), EvidenceError>(())
    /// ```
    pub fn from_json(text: &str) -> Result<EvidenceRecord, EvidenceError> {
        check_schema(text)?;
        serde_json::from_str(text).map_err(malformed)
    }

    /// Writes the record as JSON to `path`.
    ///
    /// # Errors
    ///
    /// [`EvidenceError::Io`] when the file cannot be written; [`EvidenceError::Write`] as
    /// [`EvidenceRecord::to_json`] (never, for the record's plain fields).
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::check::Tolerances;
    /// use frame_audit::evidence::{EvidenceError, EvidenceRecord};
    /// let record = EvidenceRecord::new(Tolerances::default(), [0.5, 0.4, 1.0]);
    /// let path = std::env::temp_dir().join("frame-audit-write-file-doc.json");
    /// record.write_file(&path)?;
    /// assert!(std::fs::read_to_string(&path).unwrap().starts_with('{'));
    /// let no_dir = record.write_file("/no/such/directory/evidence.json");
    /// assert!(matches!(no_dir, Err(EvidenceError::Io { .. })));
    /// # std::fs::remove_file(&path).unwrap();
    /// # Ok::<(), EvidenceError>(())
    /// ```
    pub fn write_file(&self, path: impl AsRef<Path>) -> Result<(), EvidenceError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_json()?).map_err(|e| EvidenceError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
    }

    /// Reads a record from a JSON file.
    ///
    /// # Errors
    /// [`EvidenceError::Io`] when the file cannot be read (or is not UTF-8), and the
    /// errors of [`EvidenceRecord::from_json`].
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::evidence::{EvidenceError, EvidenceRecord};
    ///
    /// let path = std::env::temp_dir().join("frame-audit-evidence-doc.json");
    /// let record = EvidenceRecord::new(frame_audit::check::Tolerances::default(), [0.5, 0.4, 1.0]);
    /// record.write_file(&path)?;
    /// assert_eq!(EvidenceRecord::read_file(&path)?, record);
    /// assert!(matches!(
    ///     EvidenceRecord::read_file("/no/such/evidence.json"),
    ///     Err(EvidenceError::Io { .. })
    /// ));
    /// # Ok::<(), EvidenceError>(())
    /// ```
    pub fn read_file(path: impl AsRef<Path>) -> Result<EvidenceRecord, EvidenceError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| EvidenceError::Io {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        EvidenceRecord::from_json(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::rows::assemble;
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
        // Checked at the query time, which the interpolated value holds at.
        assert_eq!(edges[1].age_ns, Some(0));
        // The value recomputed from the two samples is the tree's, bit for bit.
        assert_eq!(edges[1].source.value(), edges[1].parent_from_child.into());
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

    fn rows_of(record: &EvidenceRecord) -> Vec<(&'static str, String)> {
        let mut writer = rows::RowWriter::new();
        let mut file = vec![(rows::ENTITY_RUN, rows::RowWriter::header(record).unwrap())];
        for lookup in &record.lookups {
            for row in writer.lookup(lookup).unwrap() {
                file.push((row.entity, row.json));
            }
        }
        file
    }

    #[test]
    fn rows_write_each_sample_once_and_assemble_back() {
        let mut r = record(0.1, Tolerances::default());
        let mut second = r.lookups[0].clone();
        second.seq = 2;
        r.lookups.push(second);
        let file = rows_of(&r);
        let samples = file
            .iter()
            .filter(|(e, _)| *e == rows::ENTITY_SAMPLES)
            .count();
        // The static sample and the two interpolated ones, once for both lookups.
        assert_eq!(samples, 3);
        let back = assemble(file.iter().map(|(e, j)| (*e, j.as_str()))).unwrap();
        assert_eq!(back, r);
    }

    #[test]
    fn a_recording_cut_short_is_read_as_far_as_it_goes() {
        let mut r = record(0.1, Tolerances::default());
        let mut second = r.lookups[0].clone();
        second.seq = 2;
        r.lookups.push(second);
        let mut file = rows_of(&r);
        // Lose the first sample row: both lookups name it.
        let lost = file
            .iter()
            .position(|(e, _)| *e == rows::ENTITY_SAMPLES)
            .unwrap();
        file.remove(lost);
        file.push((rows::ENTITY_LOOKUPS, "{\"seq\": 3, \"que".to_owned()));
        let back = assemble(file.iter().map(|(e, j)| (*e, j.as_str()))).unwrap();
        assert!(back.lookups.is_empty());
        assert_eq!(back.gaps.len(), 3, "{:?}", back.gaps);
        assert!(matches!(
            back.gaps[0],
            EvidenceGap::MissingSample {
                lookup: 0,
                sample: 1
            }
        ));
        assert!(matches!(
            back.gaps[2],
            EvidenceGap::MalformedRow { row: 5, .. }
        ));
        // Without the header there is no record to speak of.
        assert!(matches!(
            assemble(file.iter().skip(1).map(|(e, j)| (*e, j.as_str()))),
            Err(EvidenceError::NoHeader { rows: 5 })
        ));
        let newer = file[0]
            .1
            .replace("\"schema_version\":1", "\"schema_version\":7");
        assert!(matches!(
            assemble([(rows::ENTITY_RUN, newer.as_str())]),
            Err(EvidenceError::UnknownSchema { found: 7 })
        ));
    }
}
