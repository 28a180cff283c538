//! REP 103 conventions: an optical frame must relate to its sensor's body frame by the
//! fixed optical rotation.

use nalgebra::Matrix3;

use super::{CheckKind, Finding, Severity, Tolerances, rotation_angle_rad};
use crate::convention::{body_from_optical, is_body_frame_of, optical_stem};
use crate::transform::Transform;

/// An edge between a sensor's body frame (`camera`, `camera_link`, `camera_frame`) and its
/// optical frame (`camera_optical_frame`, `camera_optical`), in either direction, must
/// rotate by exactly [`body_from_optical`]. Reports the angle of the rotation that is left
/// over. Edges whose names do not pair a body frame with its optical frame are not judged.
///
/// The classic failure is an optical frame read as a body frame: the edge is the identity
/// (or whatever the mount rotation is), and a point straight ahead of the camera
/// (optical +z) ends up above the robot.
pub fn optical_convention(t: &Transform, tol: &Tolerances) -> Vec<Finding> {
    crate::observe::check("optical_convention", &[std::slice::from_ref(t)], || {
        judge(t, tol, is_body_frame_of)
    })
}

/// [`optical_convention`] for a tree edge (`parent_from_child`, or its inverse as a hop of
/// a chain): an optical frame under any frame that is not optical is the optical rotation
/// from it, whatever the names. Real drivers hang `camera_color_optical_frame` under
/// `camera_link`, which the name pairing of [`optical_convention`] does not match (16 of
/// the 116 optical joints in the 97 URDF files tried, copies among them, hang under such
/// a parent, all with the REP 103 rotation). Only for edges: a lookup's
/// `map_from_camera_optical_frame` rotates by whatever the robot's pose is.
///
/// ```
/// use frame_audit::{check, Transform};
///
/// // The identity under a body frame of another name: the optical frame read as a body.
/// let edge = Transform::builder("camera_link", "camera_color_optical_frame").build()?;
/// let tolerances = check::Tolerances::default();
/// assert_eq!(check::optical_edge(&edge, &tolerances).len(), 1);
/// assert!(check::optical_convention(&edge, &tolerances).is_empty());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn optical_edge(parent_from_child: &Transform, tol: &Tolerances) -> Vec<Finding> {
    let t = parent_from_child;
    crate::observe::check("optical_edge", &[std::slice::from_ref(t)], || {
        judge(t, tol, |partner, _stem| optical_stem(partner).is_none())
    })
}

/// The optical rotation check of `t` when one side is an optical frame and the other is
/// its body as `is_body_of(other, stem)` decides.
fn judge(t: &Transform, tol: &Tolerances, is_body_of: fn(&str, &str) -> bool) -> Vec<Finding> {
    let into = t.into_frame().as_str();
    let from = t.from_frame().as_str();
    let body_from_optical = Matrix3::from_fn(|r, c| body_from_optical()[r][c]);
    let expected = match (optical_stem(from), optical_stem(into)) {
        (Some(stem), _) if is_body_of(into, stem) => body_from_optical,
        (_, Some(stem)) if is_body_of(from, stem) => body_from_optical.transpose(),
        _ => return Vec::new(),
    };
    let left_over = expected.transpose() * t.linear();
    let angle = rotation_angle_rad(&left_over);
    if angle <= tol.convention_rad {
        return Vec::new();
    }
    let identity_angle = rotation_angle_rad(t.linear());
    let diagnosis = if identity_angle <= tol.convention_rad {
        " The edge is (nearly) the identity: the optical frame was read as a body frame.".to_owned()
    } else {
        String::new()
    };
    vec![Finding::new(
        CheckKind::OpticalConvention,
        Severity::Error,
        t,
        angle,
        tol.convention_rad,
        format!(
            "{} is {:.2} deg away from the REP 103 optical rotation (optical x right, y down, z \
             forward into body x forward, y left, z up).{diagnosis} Insert the fixed \
             body_from_optical rotation instead of reinterpreting the numbers",
            t.label().name(),
            angle.to_degrees()
        ),
    )]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convention::body_from_optical_transform;

    #[test]
    fn the_rep_103_edge_passes_both_ways() {
        let tol = Tolerances::default();
        let edge = body_from_optical_transform("camera_link", "camera_optical_frame").unwrap();
        assert!(optical_convention(&edge, &tol).is_empty());
        assert!(optical_convention(&edge.inverse().unwrap(), &tol).is_empty());
    }

    #[test]
    fn an_identity_optical_edge_is_an_error() {
        let edge = Transform::builder("camera_link", "camera_optical_frame")
            .build()
            .unwrap();
        let findings = optical_convention(&edge, &Tolerances::default());
        assert_eq!(findings.len(), 1);
        assert!((findings[0].measured.to_degrees() - 120.0).abs() < 1e-9);
        assert!(findings[0].message.contains("read as a body frame"));
    }

    #[test]
    fn an_optical_frame_under_any_body_frame_is_judged_on_an_edge() {
        let tol = Tolerances::default();
        // The identity under a body frame the name pairing misses: an error on the edge.
        let read_as_body = Transform::builder("camera_link", "camera_color_optical_frame")
            .build()
            .unwrap();
        assert_eq!(optical_edge(&read_as_body, &tol).len(), 1);
        assert_eq!(
            optical_edge(&read_as_body.inverse().unwrap(), &tol).len(),
            1
        );
        assert!(optical_convention(&read_as_body, &tol).is_empty());
        // The REP 103 rotation passes, and an optical frame under an optical frame is not
        // judged.
        let rep_103 =
            body_from_optical_transform("zed_left_camera_frame", "zed_left_camera_optical_frame")
                .unwrap();
        assert!(optical_edge(&rep_103, &tol).is_empty());
        let optical_under_optical =
            Transform::builder("camera_optical_frame", "camera_depth_optical_frame")
                .build()
                .unwrap();
        assert!(optical_edge(&optical_under_optical, &tol).is_empty());
    }

    #[test]
    fn unrelated_names_are_not_judged() {
        let edge = Transform::builder("base_link", "camera_optical_frame")
            .build()
            .unwrap();
        assert!(optical_convention(&edge, &Tolerances::default()).is_empty());
    }
}
