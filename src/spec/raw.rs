//! The file's fields exactly as written, for serde, and their validation into the typed
//! values of [`super::format`]. Validation happens while the parser is still inside the
//! value, so its errors carry the parser's line and column.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::format::{
    EdgeEntry, FrameEntry, PoseEntry, Rotation, SCHEMA_VERSION, SampleEntry, StampForm, TreeFile,
    Uncertainty,
};
use crate::frame::{LengthUnit, Stamp};

/// Number lists are written on one line (`[0.0, 0.0, 1.0]`) in YAML; JSON ignores the hint.
fn flow<S: Serializer, T: Serialize>(value: &Option<T>, serializer: S) -> Result<S::Ok, S::Error> {
    match value {
        Some(value) => serde_saphyr::FlowSeq(value).serialize(serializer),
        None => serializer.serialize_none(),
    }
}

fn flow_array<S: Serializer>(value: &[f64; 3], serializer: S) -> Result<S::Ok, S::Error> {
    serde_saphyr::FlowSeq(value).serialize(serializer)
}

const ROTATION_FORMS: &str = "quat_xyzw, quat_wxyz, rpy, rpy_deg, axis_angle, matrix";

/// `schema_version`, refused at its own line when it is not one this library reads.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SchemaVersion;

impl<'de> Deserialize<'de> for SchemaVersion {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let given = u64::deserialize(deserializer)?;
        if given == u64::from(SCHEMA_VERSION) {
            Ok(SchemaVersion)
        } else {
            Err(serde::de::Error::custom(format!(
                "unknown schema_version {given}; this frame-audit reads schema_version \
                 {SCHEMA_VERSION}"
            )))
        }
    }
}

impl Serialize for SchemaVersion {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u32(SCHEMA_VERSION)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTreeFile {
    schema_version: SchemaVersion,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    frames: Vec<FrameEntry>,
    #[serde(default)]
    edges: Vec<EdgeEntry>,
}

impl From<RawTreeFile> for TreeFile {
    fn from(raw: RawTreeFile) -> TreeFile {
        TreeFile {
            frames: raw.frames,
            edges: raw.edges,
        }
    }
}

impl From<TreeFile> for RawTreeFile {
    fn from(file: TreeFile) -> RawTreeFile {
        RawTreeFile {
            schema_version: SchemaVersion,
            frames: file.frames,
            edges: file.edges,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAxisAngle {
    #[serde(serialize_with = "flow_array")]
    axis: [f64; 3],
    angle: f64,
}

/// A rotation and translation as written: at most one rotation field may be present.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPose {
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    quat_xyzw: Option<[f64; 4]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    quat_wxyz: Option<[f64; 4]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    rpy: Option<[f64; 3]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    rpy_deg: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis_angle: Option<RawAxisAngle>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    matrix: Option<Vec<Vec<f64>>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    translation: Option<[f64; 3]>,
}

impl RawPose {
    fn is_empty(&self) -> bool {
        self.quat_xyzw.is_none()
            && self.quat_wxyz.is_none()
            && self.rpy.is_none()
            && self.rpy_deg.is_none()
            && self.axis_angle.is_none()
            && self.matrix.is_none()
            && self.translation.is_none()
    }
}

fn finite(field: &str, values: &[f64]) -> Result<(), String> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(format!(
            "{field} holds a value that is not finite: {values:?}; every number must be finite"
        ))
    }
}

fn matrix_rotation(rows: &[Vec<f64>]) -> Result<Rotation, String> {
    let shape: Vec<usize> = rows.iter().map(Vec::len).collect();
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    finite("matrix", &flat)?;
    match shape.as_slice() {
        [3, 3, 3] => Ok(Rotation::Matrix3(std::array::from_fn(|r| {
            std::array::from_fn(|c| flat[r * 3 + c])
        }))),
        [4, 4, 4, 4] => Ok(Rotation::Matrix4(std::array::from_fn(|r| {
            std::array::from_fn(|c| flat[r * 4 + c])
        }))),
        _ => Err(format!(
            "matrix has rows of lengths {shape:?}; expected 3 rows of 3 or 4 rows of 4 \
             (row-major)"
        )),
    }
}

impl TryFrom<RawPose> for PoseEntry {
    type Error = String;

    fn try_from(raw: RawPose) -> Result<PoseEntry, String> {
        let mut forms: Vec<(&str, Rotation)> = Vec::new();
        if let Some(q) = raw.quat_xyzw {
            finite("quat_xyzw", &q)?;
            forms.push(("quat_xyzw", Rotation::QuatXyzw(q)));
        }
        if let Some(q) = raw.quat_wxyz {
            finite("quat_wxyz", &q)?;
            forms.push(("quat_wxyz", Rotation::QuatWxyz(q)));
        }
        if let Some(rpy) = raw.rpy {
            finite("rpy", &rpy)?;
            forms.push(("rpy", Rotation::Rpy(rpy)));
        }
        if let Some(rpy) = raw.rpy_deg {
            finite("rpy_deg", &rpy)?;
            forms.push(("rpy_deg", Rotation::RpyDeg(rpy)));
        }
        if let Some(aa) = &raw.axis_angle {
            finite(
                "axis_angle",
                &[aa.axis[0], aa.axis[1], aa.axis[2], aa.angle],
            )?;
            forms.push((
                "axis_angle",
                Rotation::AxisAngle {
                    axis: aa.axis,
                    angle: aa.angle,
                },
            ));
        }
        if let Some(rows) = &raw.matrix {
            forms.push(("matrix", matrix_rotation(rows)?));
        }
        let rotation = match forms.as_slice() {
            [] => {
                return Err(format!("no rotation: give exactly one of {ROTATION_FORMS}"));
            }
            [(_, rotation)] => *rotation,
            [(first, _), (second, _), ..] => {
                return Err(format!(
                    "two rotations ({first} and {second}): give exactly one of {ROTATION_FORMS}"
                ));
            }
        };
        let translation = match (rotation, raw.translation) {
            (Rotation::Matrix4(rows), None) => [rows[0][3], rows[1][3], rows[2][3]],
            (Rotation::Matrix4(_), Some(_)) => {
                return Err(
                    "a 4x4 matrix holds the translation in its last column; remove translation"
                        .to_owned(),
                );
            }
            (_, Some(t)) => {
                finite("translation", &t)?;
                t
            }
            (_, None) => {
                return Err("missing translation: [x, y, z] in the edge's unit".to_owned());
            }
        };
        Ok(PoseEntry {
            rotation,
            translation,
        })
    }
}

impl From<PoseEntry> for RawPose {
    fn from(pose: PoseEntry) -> RawPose {
        let mut raw = RawPose {
            translation: Some(pose.translation),
            ..RawPose::default()
        };
        match pose.rotation {
            Rotation::QuatXyzw(q) => raw.quat_xyzw = Some(q),
            Rotation::QuatWxyz(q) => raw.quat_wxyz = Some(q),
            Rotation::Rpy(r) => raw.rpy = Some(r),
            Rotation::RpyDeg(r) => raw.rpy_deg = Some(r),
            Rotation::AxisAngle { axis, angle } => {
                raw.axis_angle = Some(RawAxisAngle { axis, angle })
            }
            Rotation::Matrix3(rows) => raw.matrix = Some(rows.iter().map(|r| r.to_vec()).collect()),
            Rotation::Matrix4(rows) => {
                raw.matrix = Some(rows.iter().map(|r| r.to_vec()).collect());
                raw.translation = None;
            }
        }
        raw
    }
}

/// Largest |seconds| whose nanoseconds fit an `i64`.
const MAX_STAMP_S: f64 = 9.2e9;

fn stamp_of(stamp_ns: Option<i64>, stamp_s: Option<f64>) -> Result<(Stamp, StampForm), String> {
    match (stamp_ns, stamp_s) {
        (Some(_), Some(_)) => {
            Err("both stamp_ns and stamp: give one (nanoseconds or seconds)".to_owned())
        }
        (Some(ns), None) => Ok((Stamp::from_nanos(ns), StampForm::Nanoseconds)),
        (None, Some(s)) => match Stamp::from_secs_f64(s) {
            Ok(stamp) if s.abs() <= MAX_STAMP_S => Ok((stamp, StampForm::Seconds)),
            _ => Err(format!(
                "stamp {s} s is not a finite time within +-{MAX_STAMP_S:e} s"
            )),
        },
        (None, None) => Ok((Stamp::ZERO, StampForm::Absent)),
    }
}

/// Seconds as the shortest decimal a person would write (`1.2`, not `1.2000000000000002`).
fn seconds_of(stamp: Stamp) -> f64 {
    stamp.nanos() as f64 / 1e9
}

/// Writes a stamp the way it was given when that is exact, else in nanoseconds.
fn stamp_fields(stamp: Stamp, form: StampForm) -> (Option<i64>, Option<f64>) {
    match form {
        StampForm::Absent if stamp == Stamp::ZERO => (None, None),
        StampForm::Seconds if Stamp::from_secs_f64(seconds_of(stamp)) == Ok(stamp) => {
            (None, Some(seconds_of(stamp)))
        }
        _ => (Some(stamp.nanos()), None),
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSample {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stamp_ns: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stamp: Option<f64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    quat_xyzw: Option<[f64; 4]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    quat_wxyz: Option<[f64; 4]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    rpy: Option<[f64; 3]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    rpy_deg: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis_angle: Option<RawAxisAngle>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    matrix: Option<Vec<Vec<f64>>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    translation: Option<[f64; 3]>,
}

impl TryFrom<RawSample> for SampleEntry {
    type Error = String;

    fn try_from(raw: RawSample) -> Result<SampleEntry, String> {
        let (stamp, stamp_given_in) = stamp_of(raw.stamp_ns, raw.stamp)?;
        let pose = PoseEntry::try_from(RawPose {
            quat_xyzw: raw.quat_xyzw,
            quat_wxyz: raw.quat_wxyz,
            rpy: raw.rpy,
            rpy_deg: raw.rpy_deg,
            axis_angle: raw.axis_angle,
            matrix: raw.matrix,
            translation: raw.translation,
        })?;
        Ok(SampleEntry {
            stamp,
            stamp_given_in,
            pose,
        })
    }
}

impl<'de> Deserialize<'de> for SampleEntry {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let raw = RawSample::deserialize(deserializer)?;
        SampleEntry::try_from(raw).map_err(serde::de::Error::custom)
    }
}

impl Serialize for SampleEntry {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // One sample per line in YAML.
        serde_saphyr::FlowMap(raw_sample(self)).serialize(serializer)
    }
}

fn raw_sample(sample: &SampleEntry) -> RawSample {
    let pose = RawPose::from(sample.pose.clone());
    let (stamp_ns, stamp) = stamp_fields(sample.stamp, sample.stamp_given_in);
    RawSample {
        stamp_ns,
        stamp,
        quat_xyzw: pose.quat_xyzw,
        quat_wxyz: pose.quat_wxyz,
        rpy: pose.rpy,
        rpy_deg: pose.rpy_deg,
        axis_angle: pose.axis_angle,
        matrix: pose.matrix,
        translation: pose.translation,
    }
}

fn is_false(value: &bool) -> bool {
    !*value
}

fn is_meter(unit: &LengthUnit) -> bool {
    *unit == LengthUnit::Meter
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEdge {
    parent: String,
    child: String,
    #[serde(rename = "static", default, skip_serializing_if = "is_false")]
    is_static: bool,
    #[serde(default, skip_serializing_if = "is_meter")]
    unit: LengthUnit,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    authority: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stamp_ns: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stamp: Option<f64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    quat_xyzw: Option<[f64; 4]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    quat_wxyz: Option<[f64; 4]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    rpy: Option<[f64; 3]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    rpy_deg: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis_angle: Option<RawAxisAngle>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    matrix: Option<Vec<Vec<f64>>>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow"
    )]
    translation: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    samples: Option<Vec<SampleEntry>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    composed_from: Option<[PoseEntry; 2]>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "flow_uncertainty"
    )]
    uncertainty: Option<Uncertainty>,
}

/// `uncertainty: {translation_mm: 1.0, rotation_deg: 0.1}` on one line in YAML.
fn flow_uncertainty<S: Serializer>(
    value: &Option<Uncertainty>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    match value {
        Some(value) => serde_saphyr::FlowMap(value).serialize(serializer),
        None => serializer.serialize_none(),
    }
}

/// A standard deviation is a finite number, not negative.
fn checked_uncertainty(edge: &str, uncertainty: Uncertainty) -> Result<Uncertainty, String> {
    for (field, value) in [
        ("translation_mm", uncertainty.translation_mm),
        ("rotation_deg", uncertainty.rotation_deg),
    ] {
        if !value.is_finite() || value < 0.0 {
            return Err(format!(
                "{edge}: uncertainty.{field} is {value}; a standard deviation must be a finite \
                 number >= 0"
            ));
        }
    }
    Ok(uncertainty)
}

impl TryFrom<RawEdge> for EdgeEntry {
    type Error = String;

    fn try_from(raw: RawEdge) -> Result<EdgeEntry, String> {
        let edge = format!("edge {} -> {}", raw.parent, raw.child);
        let uncertainty = raw
            .uncertainty
            .map(|u| checked_uncertainty(&edge, u))
            .transpose()?;
        let inline = RawPose {
            quat_xyzw: raw.quat_xyzw,
            quat_wxyz: raw.quat_wxyz,
            rpy: raw.rpy,
            rpy_deg: raw.rpy_deg,
            axis_angle: raw.axis_angle,
            matrix: raw.matrix,
            translation: raw.translation,
        };
        let samples = match raw.samples {
            Some(_) if raw.is_static => {
                return Err(format!(
                    "{edge} is static and has samples; a static edge holds one value: write \
                     its rotation and translation on the edge itself"
                ));
            }
            Some(_) if !inline.is_empty() || raw.stamp_ns.is_some() || raw.stamp.is_some() => {
                return Err(format!(
                    "{edge} has both samples and a value of its own; give one or the other"
                ));
            }
            Some(samples) if samples.is_empty() => {
                return Err(format!(
                    "{edge} has an empty samples list; a dynamic edge needs at least one sample"
                ));
            }
            Some(samples) => samples,
            None => {
                let (stamp, stamp_given_in) =
                    stamp_of(raw.stamp_ns, raw.stamp).map_err(|e| format!("{edge}: {e}"))?;
                let pose = PoseEntry::try_from(inline).map_err(|e| format!("{edge}: {e}"))?;
                vec![SampleEntry {
                    stamp,
                    stamp_given_in,
                    pose,
                }]
            }
        };
        Ok(EdgeEntry {
            parent: raw.parent,
            child: raw.child,
            is_static: raw.is_static,
            unit: raw.unit,
            authority: raw.authority,
            samples,
            composed_from: raw.composed_from,
            uncertainty,
        })
    }
}

impl From<EdgeEntry> for RawEdge {
    fn from(edge: EdgeEntry) -> RawEdge {
        let mut raw = RawEdge {
            parent: edge.parent,
            child: edge.child,
            is_static: edge.is_static,
            unit: edge.unit,
            authority: edge.authority,
            stamp_ns: None,
            stamp: None,
            quat_xyzw: None,
            quat_wxyz: None,
            rpy: None,
            rpy_deg: None,
            axis_angle: None,
            matrix: None,
            translation: None,
            samples: None,
            composed_from: edge.composed_from,
            uncertainty: edge.uncertainty,
        };
        match edge.samples.as_slice() {
            [only] if edge.is_static => {
                let sample = raw_sample(only);
                raw.stamp_ns = sample.stamp_ns;
                raw.stamp = sample.stamp;
                raw.quat_xyzw = sample.quat_xyzw;
                raw.quat_wxyz = sample.quat_wxyz;
                raw.rpy = sample.rpy;
                raw.rpy_deg = sample.rpy_deg;
                raw.axis_angle = sample.axis_angle;
                raw.matrix = sample.matrix;
                raw.translation = sample.translation;
            }
            _ => raw.samples = Some(edge.samples),
        }
        raw
    }
}
