//! Why a perturbation, a Monte Carlo run or a latency could not be computed.

use thiserror::Error;

use crate::frame::{FrameError, FrameId};
use crate::tree::TreeError;

/// Which sigma of a noise model was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum SigmaKind {
    /// The translation sigma (metres, per axis).
    TranslationM,
    /// The rotation sigma (radians, per axis of the rotation vector).
    RotationRad,
}

impl std::fmt::Display for SigmaKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SigmaKind::TranslationM => "translation sigma (m)",
            SigmaKind::RotationRad => "rotation sigma (rad)",
        })
    }
}

/// The edge a sigma belongs to, or every edge (the default), for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SigmaScope(pub Option<(FrameId, FrameId)>);

impl std::fmt::Display for SigmaScope {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some((parent, child)) => write!(f, "edge {parent} -> {child}"),
            None => f.write_str("every edge (the default)"),
        }
    }
}

/// Why a perturbation could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PerturbError {
    /// A frame name was refused.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// The tree has no path between the frames, does not know one, cannot name the latest
    /// common time, or would have to extrapolate at the query time.
    #[error(transparent)]
    Tree(#[from] TreeError),
    /// Target and source are the same frame: the path has no edge to perturb.
    #[error("target and source are the same frame {frame}: the path has no edge to perturb")]
    NoEdges {
        /// The frame.
        frame: FrameId,
    },
    /// The point holds NaN or an infinity.
    #[error("the point is not finite: {point_m:?} m")]
    NonFinitePoint {
        /// The point given (metres, source frame).
        point_m: [f64; 3],
    },
    /// A sigma is negative, NaN or infinite.
    #[error("{kind} for {scope} must be a finite number >= 0, got {value}")]
    BadSigma {
        /// The edge, or every edge.
        scope: SigmaScope,
        /// Which sigma.
        kind: SigmaKind,
        /// The value given.
        value: f64,
    },
    /// A Monte Carlo run was asked for with no sample.
    #[error("a Monte Carlo run needs at least 2 samples, got {samples}")]
    TooFewSamples {
        /// The number asked for.
        samples: usize,
    },
    /// The latency is negative, NaN or infinite, or too long to be a time.
    #[error("latency must be a finite number of milliseconds >= 0, got {latency_ms}")]
    BadLatency {
        /// The latency given (milliseconds).
        latency_ms: f64,
    },
    /// An edge read `latency` earlier falls outside its samples, where a lookup would
    /// refuse to extrapolate.
    #[error(
        "edge {parent} -> {child} read {latency_ms} ms earlier, at {read_at_ns} ns, is outside its samples ({oldest_ns} ns .. {newest_ns} ns): a lookup would refuse to extrapolate"
    )]
    LatencyExtrapolation {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
        /// The latency (milliseconds).
        latency_ms: f64,
        /// The time the edge was read at (ns).
        read_at_ns: i64,
        /// Its oldest sample (ns).
        oldest_ns: i64,
        /// Its newest sample (ns).
        newest_ns: i64,
    },
    /// The tree changed between the lookup and reading an edge's samples.
    #[error("edge {parent} -> {child} changed while the chain was being read; try again")]
    TreeChanged {
        /// Parent of the edge.
        parent: FrameId,
        /// Child of the edge.
        child: FrameId,
    },
}
