//! A URDF robot as a tree file: one edge per joint, `parent_link_from_child_link`.
//!
//! - `fixed` joints become static edges with the joint origin as written (`rpy`).
//! - `revolute`, `continuous` and `prismatic` joints become dynamic edges with one sample
//!   at stamp 0: the origin times the joint motion at the joint's value (zero unless
//!   given), the rotation as a quaternion, and the two factors kept as `composed_from`.
//!   Axes are normalised (a negative or oblique axis is fine; a zero axis is an error).
//! - `mimic` joints follow their master: `value = multiplier * master + offset`.
//! - A joint nobody gives a value is at zero, or at the limit nearest zero when zero is
//!   outside its limits (a `joint_default` note, not a warning).
//! - A value the user gave outside a joint's limits is used as given, with a `joint_limit`
//!   warning; a revolute one that reads as degrees (past its limits and a full turn, or
//!   a whole number outside the limits where the same number in degrees fits) gets a
//!   `degrees_as_radians` warning instead.
//! - `floating` and `planar` joints stay at their origin, with a finding.
//!
//! Why not the `urdf-rs` crate: it parses through RustyXML 0.3 (no release since 2017) and
//! reports no line or column; `roxmltree` is maintained, never panics on input, and knows
//! where each element is.

use std::collections::{BTreeMap, HashMap};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::conventions::FileFinding;
use super::error::{Position, SpecError};
use super::format::{EdgeEntry, PoseEntry, Rotation, SampleEntry, StampForm, TreeFile};
use super::joints::JointValues;
use crate::check::Severity;
use crate::frame::{LengthUnit, Stamp};

/// A URDF read into a tree file, with what the reader noticed.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfTree {
    /// The robot's name (`<robot name=..>`).
    pub robot: String,
    /// One edge per joint, in file order.
    pub file: TreeFile,
    /// The joints, in file order, with the value each was evaluated at.
    pub joints: Vec<JointState>,
    /// Values outside limits, joints that cannot move here.
    pub findings: Vec<FileFinding>,
}

/// A joint and the value it was evaluated at.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    /// The joint's name.
    pub name: String,
    /// `fixed`, `revolute`, `continuous`, `prismatic`, `floating` or `planar`.
    pub kind: String,
    /// The parent link.
    pub parent: String,
    /// The child link.
    pub child: String,
    /// Radians or metres (zero for joints that do not move here).
    pub value: f64,
}

struct Joint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    limits: Option<(f64, f64)>,
    mimic: Option<(String, f64, f64)>,
    position: Position,
}

struct Reader<'a> {
    file: &'a str,
    doc: &'a roxmltree::Document<'a>,
}

impl<'a> Reader<'a> {
    fn position(&self, node: roxmltree::Node<'_, '_>) -> Position {
        let at = self.doc.text_pos_at(node.range().start);
        Position {
            line: at.row,
            column: at.col,
        }
    }

    fn error(&self, node: roxmltree::Node<'_, '_>, message: String) -> SpecError {
        SpecError::Syntax {
            file: self.file.to_owned(),
            position: Some(self.position(node)),
            message,
        }
    }

    fn attribute(&self, node: roxmltree::Node<'_, '_>, name: &str) -> Result<String, SpecError> {
        node.attribute(name).map(str::to_owned).ok_or_else(|| {
            self.error(
                node,
                format!(
                    "<{}> has no {name}=\"..\" attribute",
                    node.tag_name().name()
                ),
            )
        })
    }

    fn numbers<const N: usize>(
        &self,
        node: roxmltree::Node<'_, '_>,
        name: &str,
        default: [f64; N],
    ) -> Result<[f64; N], SpecError> {
        let Some(text) = node.attribute(name) else {
            return Ok(default);
        };
        let parsed: Result<Vec<f64>, _> = text.split_whitespace().map(str::parse::<f64>).collect();
        let refused = || {
            self.error(
                node,
                format!(
                    "<{} {name}=\"{text}\">: expected {N} finite numbers separated by spaces",
                    node.tag_name().name()
                ),
            )
        };
        let values = parsed.map_err(|_| refused())?;
        if values.len() != N || values.iter().any(|v| !v.is_finite()) {
            return Err(refused());
        }
        Ok(std::array::from_fn(|i| values[i]))
    }

    fn number(
        &self,
        node: roxmltree::Node<'_, '_>,
        name: &str,
        default: f64,
    ) -> Result<f64, SpecError> {
        let [value] = self.numbers::<1>(node, name, [default])?;
        Ok(value)
    }

    fn child<'n>(
        &self,
        node: roxmltree::Node<'n, 'n>,
        tag: &str,
    ) -> Option<roxmltree::Node<'n, 'n>> {
        node.children().find(|c| c.has_tag_name(tag))
    }

    fn joint(&self, node: roxmltree::Node<'_, '_>) -> Result<Joint, SpecError> {
        let name = self.attribute(node, "name")?;
        let kind = self.attribute(node, "type")?;
        if ![
            "fixed",
            "revolute",
            "continuous",
            "prismatic",
            "floating",
            "planar",
        ]
        .contains(&kind.as_str())
        {
            return Err(self.error(
                node,
                format!(
                    "joint {name} has type {kind:?}; expected fixed, revolute, continuous, \
                     prismatic, floating or planar"
                ),
            ));
        }
        let link_of = |tag: &str| {
            let element = self.child(node, tag).ok_or_else(|| {
                self.error(node, format!("joint {name} has no <{tag} link=\"..\"/>"))
            })?;
            self.attribute(element, "link")
        };
        let parent = link_of("parent")?;
        let child = link_of("child")?;
        let (xyz, rpy) = match self.child(node, "origin") {
            Some(origin) => (
                self.numbers(origin, "xyz", [0.0; 3])?,
                self.numbers(origin, "rpy", [0.0; 3])?,
            ),
            None => ([0.0; 3], [0.0; 3]),
        };
        let axis = match self.child(node, "axis") {
            Some(axis) => self.numbers(axis, "xyz", [1.0, 0.0, 0.0])?,
            None => [1.0, 0.0, 0.0],
        };
        let moves = ["revolute", "continuous", "prismatic"].contains(&kind.as_str());
        if moves && axis.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-12 {
            let at = self.child(node, "axis").unwrap_or(node);
            return Err(self.error(
                at,
                format!("joint {name} has a zero axis; it defines no motion"),
            ));
        }
        let limits = match self.child(node, "limit") {
            Some(limit) if kind == "revolute" || kind == "prismatic" => Some((
                self.number(limit, "lower", 0.0)?,
                self.number(limit, "upper", 0.0)?,
            )),
            _ => None,
        };
        let mimic = match self.child(node, "mimic") {
            Some(mimic) => Some((
                self.attribute(mimic, "joint")?,
                self.number(mimic, "multiplier", 1.0)?,
                self.number(mimic, "offset", 0.0)?,
            )),
            None => None,
        };
        Ok(Joint {
            name,
            kind,
            parent,
            child,
            xyz,
            rpy,
            axis,
            limits,
            mimic,
            position: self.position(node),
        })
    }
}

/// Reads a URDF file from disk. See [`read_urdf_str`].
///
/// # Errors
///
/// As [`read_urdf_str`], and [`SpecError::Io`] when the file cannot be read.
///
/// # Examples
///
/// ```
/// use frame_audit::spec::{JointValues, SpecError, urdf};
/// let path = std::env::temp_dir().join(format!("urdf-doc-{}.urdf", std::process::id()));
/// std::fs::write(&path, r#"<robot name="r"><link name="base"/><link name="laser"/>
///   <joint name="mount" type="fixed"><parent link="base"/><child link="laser"/>
///   <origin xyz="0.2 0 0.1"/></joint></robot>"#)?;
/// let robot = urdf::read_urdf_path(&path, &JointValues::default())?;
/// assert_eq!(robot.file.edges[0].child, "laser");
/// # std::fs::remove_file(&path)?;
/// let missing = urdf::read_urdf_path(std::path::Path::new("/no/such.urdf"), &JointValues::default());
/// assert!(matches!(missing, Err(SpecError::Io { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_urdf_path(path: &std::path::Path, values: &JointValues) -> Result<UrdfTree, SpecError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    read_urdf_str(&file, &text, values)
}

/// Reads URDF text into a tree file, evaluating movable joints at `values` (zero where
/// none is given).
///
/// ```
/// use frame_audit::spec::{self, JointValues, urdf};
/// let text = r#"<robot name="arm">
///   <link name="base"/><link name="upper"/>
///   <joint name="shoulder" type="revolute">
///     <parent link="base"/><child link="upper"/>
///     <origin xyz="0 0 0.5"/><axis xyz="0 0 -2"/>
///     <limit lower="-1" upper="1" effort="1" velocity="1"/>
///   </joint>
/// </robot>"#;
/// let mut values = JointValues::default();
/// values.set_assignment("shoulder=1.5")?;
/// let robot = urdf::read_urdf_str("arm.urdf", text, &values)?;
/// assert_eq!(robot.findings.len(), 1); // 1.5 rad is past the upper limit of 1 rad
/// let tree = spec::to_tree(&robot.file, "arm.urdf")?;
/// let p = tree.lookup("base", "upper", frame_audit::tree::LookupTime::Latest)?.apply_point([1.0, 0.0, 0.0]);
/// // A negative axis turns the other way: +1.5 rad about -z.
/// assert!((p[0] - 1.5f64.cos()).abs() < 1e-12 && (p[1] + 1.5f64.sin()).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// [`SpecError::Syntax`] with line and column for text that is not XML, a root that is
/// not `<robot>`, a missing attribute, a number list of the wrong length, an unknown joint
/// type, a zero axis, a joint naming an undeclared link, two joints for one child link, a
/// cycle or a mimic loop; [`SpecError::Joint`] for a value given for a joint that does not
/// exist, is fixed, or mimics another.
pub fn read_urdf_str(file: &str, text: &str, values: &JointValues) -> Result<UrdfTree, SpecError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| SpecError::Syntax {
        file: file.to_owned(),
        position: Some(Position {
            line: e.pos().row,
            column: e.pos().col,
        }),
        message: format!("not a URDF (XML): {e}"),
    })?;
    let reader = Reader { file, doc: &doc };
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(reader.error(
            root,
            format!(
                "the root element is <{}>; a URDF's is <robot>",
                root.tag_name().name()
            ),
        ));
    }
    let robot = root.attribute("name").unwrap_or("").to_owned();
    let mut links: HashMap<String, Position> = HashMap::new();
    let mut joints: Vec<Joint> = Vec::new();
    for node in root.children().filter(roxmltree::Node::is_element) {
        if node.has_tag_name("link") {
            let name = reader.attribute(node, "name")?;
            if links.insert(name.clone(), reader.position(node)).is_some() {
                return Err(reader.error(node, format!("link {name} is declared twice")));
            }
        } else if node.has_tag_name("joint") {
            let joint = reader.joint(node)?;
            if joints.iter().any(|j| j.name == joint.name) {
                return Err(reader.error(node, format!("joint {} is declared twice", joint.name)));
            }
            joints.push(joint);
        }
    }
    check_structure(file, &links, &joints)?;
    let evaluated = joint_values(file, &joints, values)?;
    let mut findings = Vec::new();
    let mut edges = Vec::new();
    let mut states = Vec::new();
    for (joint, (value, source)) in joints.iter().zip(&evaluated) {
        let value = *value;
        findings.extend(value_finding(joint, value, source));
        if joint.kind == "floating" || joint.kind == "planar" {
            findings.push(FileFinding {
                check: "joint_limit",
                severity: Severity::Info,
                parent: Some(joint.parent.clone()),
                child: Some(joint.child.clone()),
                measured: 0.0,
                threshold: 0.0,
                message: format!(
                    "joint {} is {}; it is taken at its origin (give the child's pose as a \
                     tree-file edge to place it)",
                    joint.name, joint.kind
                ),
            });
        }
        edges.push(edge_of(file, joint, value));
        states.push(JointState {
            name: joint.name.clone(),
            kind: joint.kind.clone(),
            parent: joint.parent.clone(),
            child: joint.child.clone(),
            value,
        });
    }
    Ok(UrdfTree {
        robot,
        file: TreeFile {
            frames: Vec::new(),
            edges,
        },
        joints: states,
        findings,
    })
}

/// What a joint's value is worth saying: a value the user gave that reads as degrees, a
/// value the user gave outside the limits (a warning: the user can fix it), or a default
/// moved off zero to the nearest limit (a note: nobody did anything wrong).
fn value_finding(joint: &Joint, value: f64, source: &ValueSource) -> Option<FileFinding> {
    let unit = if joint.kind == "prismatic" {
        "m"
    } else {
        "rad"
    };
    let within = |v: f64| {
        joint
            .limits
            .is_none_or(|(lower, upper)| (lower..=upper).contains(&v))
    };
    let limits_text = joint
        .limits
        .map(|(lower, upper)| format!(" [{lower}, {upper}]"))
        .unwrap_or_default();
    let finding = |check: &'static str, severity: Severity, threshold: f64, message: String| {
        Some(FileFinding {
            check,
            severity,
            parent: Some(joint.parent.clone()),
            child: Some(joint.child.clone()),
            measured: value,
            threshold,
            message,
        })
    };
    let given_by = match source {
        ValueSource::Given(origin) => format!("given by {origin}"),
        ValueSource::Mimics(master, origin) => {
            format!("from {master}'s value given by {origin} (it mimics {master})")
        }
        ValueSource::Default => {
            let (lower, upper) = joint.limits?;
            if let Some((master, _, _)) = &joint.mimic {
                // A mimic follows its master's default; the URDF's own offset put it here.
                return (!within(value)).then(|| FileFinding {
                    check: "joint_default",
                    severity: Severity::Info,
                    parent: Some(joint.parent.clone()),
                    child: Some(joint.child.clone()),
                    measured: value,
                    threshold: if value < lower { lower } else { upper },
                    message: format!(
                        "joint {} mimics {master}, which was not given a value; it is at \
                         {value} {unit}, outside its limits [{lower}, {upper}]",
                        joint.name
                    ),
                });
            }
            if value == 0.0 {
                return None;
            }
            return finding(
                "joint_default",
                Severity::Info,
                value,
                format!(
                    "joint {} was not given a value and 0 {unit} is outside its limits \
                     [{lower}, {upper}]; it is taken at {value} {unit}, the limit nearest 0 \
                     (give --joint {}=VALUE to choose)",
                    joint.name, joint.name
                ),
            );
        }
    };
    // Degrees read as radians: past its limits and beyond a full turn (`elbow=90`), or a
    // whole number outside the limits where the same number in degrees is within them
    // (`elbow=5` on a +-1.7 rad joint). A fraction just past a limit (3.3 on +-3.14, 6.284
    // on +-6.283) is a value past its limit: any small number read as degrees fits, so
    // that alone says nothing. A continuous joint (a wheel) turns any number of times, so
    // a large angle on it is no sign. A mimic's value is its master's, which is judged on
    // the master itself.
    let revolves = joint.kind == "revolute" && matches!(source, ValueSource::Given(_));
    let full_turn = std::f64::consts::TAU;
    let as_radians = value.to_radians();
    // A full turn written rounded (`6.2832`) is still a full turn.
    let beyond_turn = value.abs() > full_turn + 0.01 && !within(value);
    let round_degrees = value.fract() == 0.0 && value.abs() >= 2.0;
    let degrees_fit = round_degrees && !within(value) && within(as_radians);
    if revolves && (beyond_turn || degrees_fit) {
        let why = if beyond_turn {
            "more than a full turn".to_owned()
        } else {
            format!("outside its limits{limits_text}")
        };
        let fits = if joint.limits.is_some() && within(as_radians) {
            format!(", which is within its limits{limits_text}")
        } else {
            String::new()
        };
        return finding(
            "degrees_as_radians",
            Severity::Warn,
            full_turn,
            format!(
                "joint {} is at {value} rad ({given_by}): degrees? That is {why}; {value} deg \
                 is {as_radians:.6} rad{fits}. Joint values are radians",
                joint.name
            ),
        );
    }
    let (lower, upper) = joint.limits?;
    if within(value) {
        return None;
    }
    let (past, threshold) = if value < lower {
        (lower - value, lower)
    } else {
        (value - upper, upper)
    };
    finding(
        "joint_limit",
        Severity::Warn,
        threshold,
        format!(
            "joint {} is at {value} {unit} ({given_by}), {past:.6} past its limits [{lower}, \
             {upper}]; the value is used as given",
            joint.name
        ),
    )
}

/// Every joint names declared links, no link has two parent joints, no joint names one
/// link twice, and the joints form no cycle.
fn check_structure(
    file: &str,
    links: &HashMap<String, Position>,
    joints: &[Joint],
) -> Result<(), SpecError> {
    let error = |joint: &Joint, message: String| SpecError::Syntax {
        file: file.to_owned(),
        position: Some(joint.position),
        message,
    };
    let mut parent_joint: HashMap<&str, &Joint> = HashMap::new();
    for joint in joints {
        for link in [&joint.parent, &joint.child] {
            if !links.contains_key(link) {
                return Err(error(
                    joint,
                    format!(
                        "joint {} names link {link}, which is not declared",
                        joint.name
                    ),
                ));
            }
        }
        if joint.parent == joint.child {
            return Err(error(
                joint,
                format!(
                    "joint {} connects link {} to itself",
                    joint.name, joint.child
                ),
            ));
        }
        if let Some(first) = parent_joint.insert(&joint.child, joint) {
            return Err(error(
                joint,
                format!(
                    "link {} is the child of two joints, {} and {}; a link has one parent",
                    joint.child, first.name, joint.name
                ),
            ));
        }
    }
    for joint in joints {
        let mut link = joint.parent.as_str();
        for _ in 0..=joints.len() {
            let Some(up) = parent_joint.get(link) else {
                break;
            };
            if up.parent == joint.child {
                return Err(error(
                    joint,
                    format!(
                        "joint {} closes a cycle through link {}",
                        joint.name, joint.child
                    ),
                ));
            }
            link = &up.parent;
        }
    }
    Ok(())
}

/// Where a joint's value came from.
#[derive(Debug, Clone, PartialEq)]
enum ValueSource {
    /// The user gave it (a joints file or `--joint`, named here).
    Given(String),
    /// It follows a mimic master whose value the user gave (`(master, origin)`).
    Mimics(String, String),
    /// Nobody gave it: zero, or the limit nearest zero when zero is outside the limits.
    Default,
}

/// The value of a joint nobody set: zero, or the limit nearest zero when zero is outside
/// the limits (Panda's elbow is limited to [-3.07, -0.07]; a value the robot cannot reach
/// would be a false alarm blamed on the user).
fn default_value(joint: &Joint) -> f64 {
    match joint.limits {
        Some((lower, upper)) if lower <= upper => 0.0_f64.clamp(lower, upper),
        _ => 0.0,
    }
}

/// Each joint's value and where it came from: given, mimicked or the default. Values given
/// for unknown, fixed or mimic joints are refused.
fn joint_values(
    file: &str,
    joints: &[Joint],
    values: &JointValues,
) -> Result<Vec<(f64, ValueSource)>, SpecError> {
    let index: BTreeMap<&str, &Joint> = joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let movable: Vec<&str> = joints
        .iter()
        .filter(|j| ["revolute", "continuous", "prismatic"].contains(&j.kind.as_str()))
        .filter(|j| j.mimic.is_none())
        .map(|j| j.name.as_str())
        .collect();
    for (name, (_, origin)) in &values.values {
        let refused = |message: String| SpecError::Joint {
            file: origin.clone(),
            joint: name.clone(),
            message,
        };
        match index.get(name.as_str()) {
            None => {
                return Err(refused(format!(
                    "unknown joint {name}; the URDF's movable joints are: {}",
                    movable.join(", ")
                )));
            }
            Some(joint) if joint.mimic.is_some() => {
                let master = joint.mimic.as_ref().map_or("", |m| m.0.as_str());
                return Err(refused(format!(
                    "joint {name} mimics {master}; set {master} instead"
                )));
            }
            Some(joint) if !movable.contains(&name.as_str()) => {
                return Err(refused(format!(
                    "joint {name} is {}; only revolute, continuous and prismatic joints take a \
                     value",
                    joint.kind
                )));
            }
            Some(_) => {}
        }
    }
    joints
        .iter()
        .map(|joint| {
            let mut current = joint;
            let (mut scale, mut shift) = (1.0, 0.0);
            for _ in 0..=joints.len() {
                let Some((master, multiplier, offset)) = &current.mimic else {
                    let (own, source) = match values.values.get(&current.name) {
                        Some((value, origin)) if std::ptr::eq(current, joint) => {
                            (*value, ValueSource::Given(origin.clone()))
                        }
                        Some((value, origin)) => (
                            *value,
                            ValueSource::Mimics(current.name.clone(), origin.clone()),
                        ),
                        None => (default_value(current), ValueSource::Default),
                    };
                    return Ok((scale * own + shift, source));
                };
                let Some(next) = index.get(master.as_str()) else {
                    return Err(SpecError::Syntax {
                        file: file.to_owned(),
                        position: Some(current.position),
                        message: format!(
                            "joint {} mimics {master}, which is not a joint of this URDF",
                            current.name
                        ),
                    });
                };
                // value = multiplier * master + offset, applied from the outside in.
                shift += scale * offset;
                scale *= multiplier;
                current = next;
            }
            Err(SpecError::Syntax {
                file: file.to_owned(),
                position: Some(joint.position),
                message: format!("joint {} is part of a mimic loop", joint.name),
            })
        })
        .collect()
}

fn isometry(rotation: UnitQuaternion<f64>, translation: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(Vector3::from(translation)), rotation)
}

fn edge_of(file: &str, joint: &Joint, value: f64) -> EdgeEntry {
    let [roll, pitch, yaw] = joint.rpy;
    let origin_pose = PoseEntry {
        rotation: Rotation::Rpy(joint.rpy),
        translation: joint.xyz,
    };
    let moves = ["revolute", "continuous", "prismatic"].contains(&joint.kind.as_str());
    let authority = if moves {
        format!("{file}: joint {} ({}) at {value}", joint.name, joint.kind)
    } else {
        format!("{file}: joint {} ({})", joint.name, joint.kind)
    };
    let base = EdgeEntry {
        parent: joint.parent.clone(),
        child: joint.child.clone(),
        is_static: !moves,
        unit: LengthUnit::Meter,
        authority: Some(authority),
        samples: Vec::new(),
        composed_from: None,
        uncertainty: None,
    };
    if !moves {
        return EdgeEntry {
            samples: vec![SampleEntry {
                stamp: Stamp::ZERO,
                stamp_given_in: StampForm::Absent,
                pose: origin_pose,
            }],
            ..base
        };
    }
    let axis = Unit::new_normalize(Vector3::from(joint.axis));
    let (motion_pose, motion) = if joint.kind == "prismatic" {
        let t = (axis.into_inner() * value).into();
        (
            PoseEntry::quat_xyzw([0.0, 0.0, 0.0, 1.0], t),
            isometry(UnitQuaternion::identity(), t),
        )
    } else {
        (
            PoseEntry {
                rotation: Rotation::AxisAngle {
                    axis: axis.into_inner().into(),
                    angle: value,
                },
                translation: [0.0; 3],
            },
            isometry(UnitQuaternion::from_axis_angle(&axis, value), [0.0; 3]),
        )
    };
    // The library's roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) is URDF's.
    let origin = isometry(
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        joint.xyz,
    );
    let parent_from_child = origin * motion;
    let q = parent_from_child.rotation;
    let t = parent_from_child.translation.vector;
    EdgeEntry {
        samples: vec![SampleEntry {
            stamp: Stamp::ZERO,
            stamp_given_in: StampForm::Absent,
            pose: PoseEntry::quat_xyzw([q.i, q.j, q.k, q.w], [t.x, t.y, t.z]),
        }],
        composed_from: Some([origin_pose, motion_pose]),
        ..base
    }
}
