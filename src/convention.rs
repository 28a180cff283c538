//! Axis conventions (ROS REP 103) and the fixed rotations between them.
//!
//! - Body frames: x forward, y left, z up (FLU).
//! - Camera optical frames (`*_optical_frame`, OpenCV): x right, y down, z forward.
//! - Aerospace body frames: x forward, y right, z down (FRD).
//! - World frames: ENU (x east, y north, z up, REP 103) or NED (x north, y east, z down).
//!
//! Each helper returns the rotation as row-major rows, and a `*_transform` variant returns
//! a [`Transform`] between two named frames, so a conversion is always an explicit edge and
//! never a silent reinterpretation of the same numbers.

use crate::frame::FrameRef;
use crate::transform::{Transform, TransformError};

/// Rows of `body_from_optical`: columns are the optical axes in body coordinates
/// (optical +x right -> body -y, +y down -> body -z, +z forward -> body +x).
///
/// ```
/// use frame_audit::convention::body_from_optical;
/// let r = body_from_optical();
/// let forward_optical = [0.0, 0.0, 1.0];
/// let forward_body: Vec<f64> = r.iter().map(|row| row.iter().zip(forward_optical).map(|(a, b)| a * b).sum()).collect();
/// assert_eq!(forward_body, vec![1.0, 0.0, 0.0]);
/// ```
pub const fn body_from_optical() -> [[f64; 3]; 3] {
    [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
}

/// Rows of `optical_from_body`, the transpose of [`body_from_optical`].
pub const fn optical_from_body() -> [[f64; 3]; 3] {
    transpose(body_from_optical())
}

/// Rows of `flu_from_frd` (x forward, y left, z up from x forward, y right, z down). It is
/// its own inverse.
pub const fn flu_from_frd() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]
}

/// Rows of `frd_from_flu`; equal to [`flu_from_frd`].
pub const fn frd_from_flu() -> [[f64; 3]; 3] {
    flu_from_frd()
}

/// Rows of `enu_from_ned` (east, north, up from north, east, down). It is its own inverse.
pub const fn enu_from_ned() -> [[f64; 3]; 3] {
    [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
}

/// Rows of `ned_from_enu`; equal to [`enu_from_ned`].
pub const fn ned_from_enu() -> [[f64; 3]; 3] {
    enu_from_ned()
}

const fn transpose(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// The edge `body_from_optical` between a camera's body frame and its optical frame
/// (zero translation, as REP 103 camera drivers publish it).
///
/// # Errors
///
/// [`TransformError::Frame`] when a name is refused (empty, or with surrounding
/// whitespace); [`TransformError::SameFrame`] when both name the same frame.
///
/// # Examples
///
/// ```
/// use frame_audit::convention::body_from_optical_transform;
/// let t = body_from_optical_transform("camera_link", "camera_optical_frame")?;
/// assert_eq!(t.apply_vector([0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]);
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn body_from_optical_transform(
    body: impl FrameRef,
    optical: impl FrameRef,
) -> Result<Transform, TransformError> {
    Transform::builder(body, optical)
        .matrix3_row_major(body_from_optical())
        .static_edge()
        .build()
}

/// The edge `flu_from_frd` between a REP 103 body frame and an aerospace body frame.
///
/// # Errors
///
/// [`TransformError::Frame`] when a name is refused (empty, or with surrounding
/// whitespace); [`TransformError::SameFrame`] when both name the same frame.
///
/// # Examples
///
/// ```
/// use frame_audit::convention::flu_from_frd_transform;
/// // Forward stays forward; the aerospace frame's right is REP 103's -left.
/// let t = flu_from_frd_transform("base_link", "base_link_frd")?;
/// assert_eq!(t.apply_vector([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]);
/// assert_eq!(t.apply_vector([0.0, 1.0, 0.0]), [0.0, -1.0, 0.0]);
/// assert!(flu_from_frd_transform("base_link", "base_link").is_err());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn flu_from_frd_transform(
    flu: impl FrameRef,
    frd: impl FrameRef,
) -> Result<Transform, TransformError> {
    Transform::builder(flu, frd)
        .matrix3_row_major(flu_from_frd())
        .static_edge()
        .build()
}

/// The edge `enu_from_ned` between an ENU world frame and an NED world frame.
///
/// # Errors
///
/// [`TransformError::Frame`] when a name is refused (empty, or with surrounding
/// whitespace); [`TransformError::SameFrame`] when both name the same frame.
///
/// # Examples
///
/// ```
/// use frame_audit::convention::enu_from_ned_transform;
/// // North (NED's x) is ENU's y; down (NED's z) is ENU's -z.
/// let t = enu_from_ned_transform("map", "map_ned")?;
/// assert_eq!(t.apply_vector([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
/// assert_eq!(t.apply_vector([0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]);
/// assert!(enu_from_ned_transform("", "map_ned").is_err());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn enu_from_ned_transform(
    enu: impl FrameRef,
    ned: impl FrameRef,
) -> Result<Transform, TransformError> {
    Transform::builder(enu, ned)
        .matrix3_row_major(enu_from_ned())
        .static_edge()
        .build()
}

/// If `name` follows the optical naming convention (`*_optical_frame` or `*_optical`),
/// the sensor's stem: `camera_color_optical_frame` gives `camera_color`.
pub fn optical_stem(name: &str) -> Option<&str> {
    name.strip_suffix("_optical_frame")
        .or_else(|| name.strip_suffix("_optical"))
        .filter(|stem| !stem.is_empty())
}

/// Whether `body` is the body frame of the sensor whose optical frame has `stem`:
/// `camera`, `camera_link` or `camera_frame` for the stem `camera`.
pub fn is_body_frame_of(body: &str, stem: &str) -> bool {
    body == stem
        || body
            .strip_prefix(stem)
            .is_some_and(|rest| rest == "_link" || rest == "_frame")
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn m(rows: [[f64; 3]; 3]) -> Matrix3<f64> {
        Matrix3::from_fn(|r, c| rows[r][c])
    }

    #[test]
    fn conversions_are_proper_rotations_and_inverse_pairs() {
        for (a, b) in [
            (body_from_optical(), optical_from_body()),
            (flu_from_frd(), frd_from_flu()),
            (enu_from_ned(), ned_from_enu()),
        ] {
            assert_eq!(m(a).determinant(), 1.0);
            assert_eq!(m(a) * m(b), Matrix3::identity());
        }
    }

    #[test]
    fn optical_axes_land_on_body_axes() {
        let r = m(body_from_optical());
        // right -> -y (right of a body frame whose y is left), down -> -z.
        assert_eq!(r * nalgebra::Vector3::x(), -nalgebra::Vector3::y());
        assert_eq!(r * nalgebra::Vector3::y(), -nalgebra::Vector3::z());
        assert_eq!(r * nalgebra::Vector3::z(), nalgebra::Vector3::x());
    }

    #[test]
    fn ned_north_is_enu_north() {
        let r = m(enu_from_ned());
        assert_eq!(r * nalgebra::Vector3::x(), nalgebra::Vector3::y());
        assert_eq!(r * nalgebra::Vector3::z(), -nalgebra::Vector3::z());
    }

    #[test]
    fn optical_names_are_recognised() {
        assert_eq!(optical_stem("camera_optical_frame"), Some("camera"));
        assert_eq!(optical_stem("head_cam_optical"), Some("head_cam"));
        assert_eq!(optical_stem("camera_link"), None);
        assert_eq!(optical_stem("_optical_frame"), None);
        assert!(is_body_frame_of("camera_link", "camera"));
        assert!(is_body_frame_of("camera_color_frame", "camera_color"));
        assert!(!is_body_frame_of("base_link", "camera"));
        assert!(!is_body_frame_of("camera_linkage", "camera"));
    }
}
