//! Why a diagnosis could not be computed (a chain that no hypothesis explains is not an
//! error: it is a [`super::Diagnosis`] with `explained: false`).

use thiserror::Error;

use crate::frame::FrameError;
use crate::tree::TreeError;

/// Why a diagnosis could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DiagnoseError {
    /// A frame name was refused.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// The tree has no path between the frames, does not know one, or cannot name the
    /// latest common time.
    #[error(transparent)]
    Tree(#[from] TreeError),
    /// No known point was given: a diagnosis needs at least one.
    #[error(
        "no known point given; a diagnosis needs at least one point with its expected position"
    )]
    NoPoints,
    /// A known point holds NaN or an infinity.
    #[error("known point {index}: {field} is not finite: {values:?}")]
    NonFinitePoint {
        /// Which point (0-based, in the order given).
        index: usize,
        /// `"source"`, `"expected"` or `"observed"`.
        field: &'static str,
        /// The values given.
        values: [f64; 3],
    },
    /// The tolerance is not a positive finite number of metres.
    #[error("tolerance must be a positive number of metres, got {tolerance_m}")]
    BadTolerance {
        /// The tolerance given.
        tolerance_m: f64,
    },
    /// The tree changed between finding the path and reading its edges.
    #[error("the tree changed while the chain was being read; try again")]
    TreeChanged,
}
