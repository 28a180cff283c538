//! [`TransformError`]: why a transform could not be built, composed or converted.

use thiserror::Error;

use crate::frame::{FrameError, FrameId};

/// Why a transform could not be built, composed or converted.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TransformError {
    /// A frame name was refused.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// A transform from raw data maps a frame into itself.
    #[error(
        "transform maps frame \"{frame}\" into itself; a transform relates two different frames"
    )]
    SameFrame {
        /// The frame named twice.
        frame: FrameId,
    },
    /// A number was NaN or infinite.
    #[error("{field} of {into}_from_{from} is not finite: {values:?}")]
    NonFinite {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// Which input held the value (`"rotation"`, `"translation"`, ...).
        field: &'static str,
        /// The values given for that input.
        values: Vec<f64>,
    },
    /// A quaternion (or rotation axis) of zero length defines no rotation.
    #[error("{field} of {into}_from_{from} has length {norm:e}; it defines no rotation")]
    ZeroRotation {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// `"quaternion"` or `"axis"`.
        field: &'static str,
        /// The length that was given.
        norm: f64,
    },
    /// The linear part cannot be inverted.
    #[error("linear part of {into}_from_{from} is singular (det = {determinant:e})")]
    Singular {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// Its determinant.
        determinant: f64,
    },
    /// A 4x4 matrix whose last row is not `[0, 0, 0, 1]` is a projection, not a pose.
    #[error(
        "4x4 matrix for {into}_from_{from} has bottom row {bottom_row:?}, expected [0, 0, 0, 1]"
    )]
    NotAffine {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// The bottom row that was given.
        bottom_row: [f64; 4],
    },
    /// `compose(a_from_b, c_from_d)` with `b != c`.
    #[error(
        "cannot compose {left_into}_from_{left_from} with {right_into}_from_{right_from}: \
         the inner frames \"{left_from}\" and \"{right_into}\" differ"
    )]
    FrameMismatch {
        /// Into-frame of the left operand.
        left_into: FrameId,
        /// From-frame of the left operand (should equal `right_into`).
        left_from: FrameId,
        /// Into-frame of the right operand.
        right_into: FrameId,
        /// From-frame of the right operand.
        right_from: FrameId,
    },
    /// A rigid-only conversion was asked of a linear part that is not a rotation.
    #[error(
        "{into}_from_{from} is not rigid (det = {determinant}, |R^T R - I| = {orthonormality_error:e}); \
         it has no quaternion or isometry"
    )]
    NotRigid {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// Determinant of the linear part.
        determinant: f64,
        /// Frobenius norm of `R^T R - I`.
        orthonormality_error: f64,
    },
    /// Finite inputs whose result does not fit in an f64 (a determinant, an inverse or a
    /// product that overflows to infinity or NaN): refused rather than returned as `Ok`.
    #[error(
        "{operation} of {into}_from_{from} overflows f64 (got {value}); the numbers are too \
         large to be a pose (a unit mix-up or an uninitialised value?)"
    )]
    Overflow {
        /// The frame the transform maps into.
        into: FrameId,
        /// The frame the transform maps from.
        from: FrameId,
        /// What overflowed: `"determinant"`, `"inverse"`, `"composition"`, `"quaternion norm"`...
        operation: &'static str,
        /// The first value that is not finite.
        value: f64,
    },
    /// A chain with no transforms has no frames to compose.
    #[error("an empty chain has no frames")]
    EmptyChain,
}

impl TransformError {
    /// [`TransformError::NonFinite`] for `field` of `into_from_from`.
    pub(super) fn non_finite(
        into: FrameId,
        from: FrameId,
        field: &'static str,
        values: &[f64],
    ) -> TransformError {
        TransformError::NonFinite {
            into,
            from,
            field,
            values: values.to_vec(),
        }
    }
}
