//! A sample's numbers checked before they touch the tree: finite, rigid, a quaternion tf2
//! would take (normalised here), a translation below [`MAX_TRANSLATION_M`].

use std::sync::OnceLock;

use super::Pose;
use super::{EdgeSample, TreeError};
use crate::check::{self, Tolerances};
use crate::frame::{FrameId, LengthUnit, Stamp};
use crate::transform::Transform;

/// tf2's `QUATERNION_NORMALIZATION_TOLERANCE`, on the squared norm.
const QUATERNION_SQUARED_NORM_TOLERANCE: f64 = 0.01;

/// The largest translation component an edge may hold, in metres (0.1 light-year). With
/// unit quaternions, a chain of even 2^32 such edges stays below 1e25 m, so no lookup,
/// composition or interpolation of stored samples can overflow to infinity.
pub const MAX_TRANSLATION_M: f64 = 1e15;

/// Validates and normalises a sample's numbers into a pose in metres.
#[inline]
pub(super) fn validated_pose(
    parent: FrameId,
    child: FrameId,
    stamp: Stamp,
    rotation_xyzw: [f64; 4],
    translation: [f64; 3],
    unit: LengthUnit,
) -> Result<Pose, TreeError> {
    if rotation_xyzw.iter().any(|v| !v.is_finite()) {
        return Err(TreeError::NonFinite {
            parent,
            child,
            stamp,
            field: "rotation",
            values: rotation_xyzw.to_vec(),
        });
    }
    if translation.iter().any(|v| !v.is_finite()) {
        return Err(TreeError::NonFinite {
            parent,
            child,
            stamp,
            field: "translation",
            values: translation.to_vec(),
        });
    }
    let [x, y, z, w] = rotation_xyzw;
    let squared_norm = x * x + y * y + z * z + w * w;
    // A squared norm that overflowed is infinite, and refused here too.
    if (squared_norm - 1.0).abs() > QUATERNION_SQUARED_NORM_TOLERANCE {
        return Err(TreeError::DenormalizedQuaternion {
            parent,
            child,
            stamp,
            norm: squared_norm.sqrt(),
        });
    }
    // Skip the square root for quaternions that are already unit to rounding.
    let rotation_xyzw = if (squared_norm - 1.0).abs() <= 4.0 * f64::EPSILON {
        rotation_xyzw
    } else {
        let norm = squared_norm.sqrt();
        rotation_xyzw.map(|v| v / norm)
    };
    let translation_m = match unit {
        LengthUnit::Meter => translation,
        other => translation.map(|v| other.to_meters(v)),
    };
    if translation_m.iter().any(|v| v.abs() > MAX_TRANSLATION_M) {
        return Err(TreeError::TranslationTooLarge {
            parent,
            child,
            stamp,
            translation_m,
            limit_m: MAX_TRANSLATION_M,
        });
    }
    Ok(Pose {
        rotation_xyzw,
        translation_m,
    })
}

/// The first finding of the rigidity checks, as the error refusing `t`.
#[cold]
#[inline(never)]
fn not_rigid(t: &Transform, rigidity: &Tolerances) -> Option<TreeError> {
    let mut findings = check::finite(t);
    findings.extend(check::determinant(t, rigidity));
    findings.extend(check::orthonormality(t, rigidity));
    findings
        .into_iter()
        .next()
        .map(|finding| TreeError::NotRigid {
            parent: t.into_frame(),
            child: t.from_frame(),
            finding: Box::new(finding),
        })
}

/// The sample a rigid transform contributes to its edge, or why it cannot be one: a
/// linear part that is not a rotation (with the check's finding), or a quaternion that tf2
/// would refuse.
#[inline]
pub(super) fn rigid_sample(t: &Transform) -> Result<EdgeSample, TreeError> {
    let (parent, child) = (t.into_frame(), t.from_frame());
    // The default tolerances own heap data: build them once, not per insert.
    static RIGIDITY: OnceLock<Tolerances> = OnceLock::new();
    let rigidity = RIGIDITY.get_or_init(Tolerances::default);
    // The checks themselves (and their findings) only for a transform that fails them.
    if !check::passes_rigidity(t, rigidity)
        && let Some(error) = not_rigid(t, rigidity)
    {
        return Err(error);
    }
    if let Some(norm) = t.quaternion_norm()
        && (norm * norm - 1.0).abs() > QUATERNION_SQUARED_NORM_TOLERANCE
    {
        return Err(TreeError::DenormalizedQuaternion {
            parent,
            child,
            stamp: t.stamp(),
            norm,
        });
    }
    // Re-derive the quaternion from the (rigid) matrix: exact to rounding.
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*t.linear()),
    );
    Ok(EdgeSample {
        stamp: t.stamp(),
        rotation_xyzw: [q.i, q.j, q.k, q.w],
        translation: t.translation_given(),
    })
}
