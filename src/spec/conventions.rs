//! Findings that only a file can give: an edge between two frames whose declared axis
//! conventions differ must rotate by the fixed rotation between the conventions, and a
//! frame named `*_optical_frame` should be declared optical.

use nalgebra::Matrix3;
use serde::Serialize;

use super::format::{Convention, TreeFile};
use crate::check::{Severity, Tolerances, rotation_angle_rad};
use crate::convention::{body_from_optical, enu_from_ned, flu_from_frd, optical_stem};

/// A finding about a file rather than about one transform: a declared convention, a joint
/// outside its limits, an edge that does not match its `composed_from` provenance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileFinding {
    /// The check that produced it (`declared_convention`, `joint_limit`, ...).
    pub check: &'static str,
    /// How bad it is.
    pub severity: Severity,
    /// The edge's parent, when it concerns an edge.
    pub parent: Option<String>,
    /// The edge's child (or the joint's child link).
    pub child: Option<String>,
    /// The measured value, in the unit the message states.
    pub measured: f64,
    /// The threshold it was compared with.
    pub threshold: f64,
    /// What happened and what to do.
    pub message: String,
}

fn rows(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

/// `a_from_b` between two conventions when they are related by a fixed rotation: body
/// conventions (FLU, optical, FRD) among themselves and world conventions (ENU, NED)
/// among themselves. A body frame has no fixed rotation to a world frame (its heading).
fn fixed_rotation(a: Convention, b: Convention) -> Option<Matrix3<f64>> {
    let flu_from = |c: Convention| match c {
        Convention::Flu => Some(Matrix3::identity()),
        Convention::Optical => Some(rows(body_from_optical())),
        Convention::Frd => Some(rows(flu_from_frd())),
        Convention::Enu | Convention::Ned => None,
    };
    let enu_from = |c: Convention| match c {
        Convention::Enu => Some(Matrix3::identity()),
        Convention::Ned => Some(rows(enu_from_ned())),
        _ => None,
    };
    if let (Some(flu_from_a), Some(flu_from_b)) = (flu_from(a), flu_from(b)) {
        return Some(flu_from_a.transpose() * flu_from_b);
    }
    if let (Some(enu_from_a), Some(enu_from_b)) = (enu_from(a), enu_from(b)) {
        return Some(enu_from_a.transpose() * enu_from_b);
    }
    None
}

/// The declared-convention findings of a file.
///
/// ```
/// use frame_audit::spec::{self, FileFormat};
/// let text = "schema_version: 1\nframes:\n  - {name: cam, convention: flu}\n  - {name: cam_rgb, convention: optical}\nedges:\n  - {parent: cam, child: cam_rgb, static: true, quat_xyzw: [0, 0, 0, 1], translation: [0, 0, 0]}\n";
/// let file = spec::read_str("cam.yaml", text, FileFormat::Yaml)?;
/// let findings = spec::declared_convention_findings(&file, &frame_audit::check::Tolerances::default());
/// assert_eq!(findings.len(), 1);
/// assert!(findings[0].message.contains("flu_from_optical"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn declared_convention_findings(file: &TreeFile, tol: &Tolerances) -> Vec<FileFinding> {
    let declared = |frame: &str| {
        file.frames
            .iter()
            .find(|f| f.name == frame)
            .map(|f| f.convention)
    };
    let mut findings = Vec::new();
    for entry in &file.frames {
        if optical_stem(&entry.name).is_some() && entry.convention != Convention::Optical {
            findings.push(FileFinding {
                check: "declared_convention",
                severity: Severity::Warn,
                parent: None,
                child: Some(entry.name.clone()),
                measured: 0.0,
                threshold: 0.0,
                message: format!(
                    "frame {} is named as an optical frame but declared {}; REP 103 optical \
                     frames are x right, y down, z forward",
                    entry.name,
                    entry.convention.name()
                ),
            });
        }
    }
    for edge in &file.edges {
        let (Some(parent_convention), Some(child_convention)) =
            (declared(&edge.parent), declared(&edge.child))
        else {
            continue;
        };
        if parent_convention == child_convention {
            continue; // any mount rotation is fine between frames of one convention
        }
        let Some(expected) = fixed_rotation(parent_convention, child_convention) else {
            continue;
        };
        let worst = edge
            .samples
            .iter()
            .filter_map(|s| edge.transform(s).ok())
            .map(|t| rotation_angle_rad(&(expected.transpose() * t.linear())))
            .fold(0.0_f64, f64::max);
        if worst > tol.convention_rad {
            findings.push(FileFinding {
                check: "declared_convention",
                severity: Severity::Warn,
                parent: Some(edge.parent.clone()),
                child: Some(edge.child.clone()),
                measured: worst,
                threshold: tol.convention_rad,
                message: format!(
                    "{} is declared {} and {} is declared {}, but the edge's rotation is \
                     {:.2} deg away from the fixed {}_from_{} rotation. Either a declaration \
                     is wrong or the edge mixes a mount rotation into the convention change; \
                     split it into two edges",
                    edge.parent,
                    parent_convention.name(),
                    edge.child,
                    child_convention.name(),
                    worst.to_degrees(),
                    parent_convention.name(),
                    child_convention.name()
                ),
            });
        }
    }
    findings
}
