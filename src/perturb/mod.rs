//! Perturbation and uncertainty: how much each edge on a path, its noise and a latency
//! move one point (the checklist's last steps before trusting a result).
//!
//! - [`sensitivity`]: per edge, in closed form, the derivatives of the landed point with
//!   respect to the edge's translation and rotation, their gains, ranked.
//! - [`monte_carlo`]: every edge perturbed by its noise ([`NoiseModel`]) from one seed;
//!   the mean, the covariance, the 95 % ellipsoid and each edge's share of the variance.
//!   [`Linearized`] is the covariance the closed form predicts.
//! - [`latency`]: each dynamic edge read `L` ms earlier, alone and all together.
//! - [`Perturbation::run`]: all of it from one read of the chain, as the evidence record
//!   keeps it.
//!
//! The perturbation of an edge `parent_from_child = (R, t)` is `(R Exp(dtheta), t + dt)`:
//! `dt` in the parent's coordinates (metres), `dtheta` a rotation vector in the child's
//! (radians). The same convention holds whichever way the path walks the edge.
//!
//! ```
//! use frame_audit::perturb::{self, Draws, EdgeSigma, NoiseModel};
//! use frame_audit::tree::{FrameTree, LookupTime};
//! use frame_audit::Transform;
//!
//! let tree = FrameTree::new();
//! tree.set_static_transform(
//!     &Transform::builder("base_link", "arm").translation_m([0.0, 0.0, 0.5]).build()?,
//! )?;
//! tree.set_static_transform(
//!     &Transform::builder("arm", "tool").translation_m([1.0, 0.0, 0.0]).build()?,
//! )?;
//! // The tool's tip, 0.2 m ahead of the tool frame: 1.2 m from the arm's joint.
//! let sensitivity = perturb::sensitivity(&tree, "base_link", "tool", [0.2, 0.0, 0.0], LookupTime::Latest)?;
//! let dominant = sensitivity.dominant().unwrap();
//! assert_eq!((dominant.parent.as_str(), dominant.child.as_str()), ("base_link", "arm"));
//! assert!((dominant.rotation_gain_m_per_rad - 1.2).abs() < 1e-12);
//!
//! let noise = NoiseModel::new(EdgeSigma::from_mm_deg(1.0, 0.1))?;
//! let run = perturb::monte_carlo(&tree, "base_link", "tool", [0.2, 0.0, 0.0], LookupTime::Latest, &noise, Draws { samples: 10_000, seed: 1 })?;
//! assert!(run.ellipsoid_95_half_axes_m[0] < 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod chain;
mod error;
mod latency;
mod linearized;
mod mat3;
mod monte_carlo;
mod noise;
mod perturbation;
mod recorded;
mod rng;
mod sensitivity;
#[cfg(test)]
mod tests;

pub use error::{PerturbError, SigmaKind, SigmaScope};
pub use latency::{EdgeLatency, Latency};
pub use linearized::Linearized;
pub use monte_carlo::{CHI_SQUARE_3_DOF_95, Draws, MonteCarlo, VarianceShare};
pub use noise::{EdgeNoise, EdgeSigma, NoiseModel};
pub use perturbation::{PerturbRequest, Perturbation};
pub use recorded::{EdgeValue, RecordedHop, UsedSample};
pub use sensitivity::{EdgeSensitivity, Sensitivity};

use crate::frame::FrameRef;
use crate::tree::{FrameTree, LookupTime};
use chain::PathChain;

/// The landed point's sensitivity to every edge on the path `target <- source` at `at`.
///
/// # Errors
///
/// [`PerturbError::Tree`] where the lookup fails (unknown frame, no path, extrapolation),
/// [`PerturbError::NoEdges`] for one frame, [`PerturbError::NonFinitePoint`].
///
/// # Examples
///
/// ```
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::{Stamp, Transform};
/// let tree = FrameTree::new();
/// for (t, x) in [(1.0, 0.0), (2.0, 1.0)] {
///     tree.set_transform(&Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(Stamp::from_secs_f64(t)?).build()?)?;
/// }
/// tree.set_static_transform(&Transform::builder("base_link", "camera").translation_m([0.2, 0.0, 0.5]).build()?)?;
/// let s = frame_audit::perturb::sensitivity(&tree, "odom", "camera", [1.0, 0.0, 0.0], LookupTime::Latest)?;
/// // The camera's point is 1 m from the camera and 1.2 m from the base: the base's edge dominates.
/// assert_eq!(s.dominant().unwrap().child.as_str(), "base_link");
/// assert!((s.edges[0].rotation_gain_m_per_rad - 1.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sensitivity(
    tree: &FrameTree,
    target: impl FrameRef,
    source: impl FrameRef,
    point_m: [f64; 3],
    at: impl Into<LookupTime>,
) -> Result<Sensitivity, PerturbError> {
    let chain = PathChain::read(tree, target, source, point_m, at.into())?;
    Ok(Sensitivity::of(&chain))
}

/// A Monte Carlo run of the point through the path with every edge perturbed by `noise`.
///
/// # Errors
///
/// As [`sensitivity`], and [`PerturbError::TooFewSamples`] under 2 samples,
/// [`PerturbError::BadSigma`] for a model with a negative or non-finite sigma.
///
/// # Examples
///
/// ```
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::{Stamp, Transform};
/// let tree = FrameTree::new();
/// for (t, x) in [(1.0, 0.0), (2.0, 1.0)] {
///     tree.set_transform(&Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(Stamp::from_secs_f64(t)?).build()?)?;
/// }
/// tree.set_static_transform(&Transform::builder("base_link", "camera").translation_m([0.2, 0.0, 0.5]).build()?)?;
/// use frame_audit::perturb::{self, Draws, EdgeSigma, NoiseModel};
/// let noise = NoiseModel::new(EdgeSigma::from_mm_deg(2.0, 0.0))?;
/// let run = perturb::monte_carlo(&tree, "odom", "camera", [0.0; 3], LookupTime::Latest, &noise, Draws { samples: 4000, seed: 7 })?;
/// // Two edges of 2 mm per axis: about 2.8 mm per axis, 95 % within about 7.9 mm.
/// assert!((run.ellipsoid_95_half_axes_m[0] - 0.0079).abs() < 0.001);
/// assert!(perturb::monte_carlo(&tree, "odom", "camera", [0.0; 3], LookupTime::Latest, &noise, Draws { samples: 0, seed: 7 }).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn monte_carlo(
    tree: &FrameTree,
    target: impl FrameRef,
    source: impl FrameRef,
    point_m: [f64; 3],
    at: impl Into<LookupTime>,
    noise: &NoiseModel,
    draws: Draws,
) -> Result<MonteCarlo, PerturbError> {
    noise.validate()?;
    perturbation::check_draws(draws)?;
    let chain = PathChain::read(tree, target, source, point_m, at.into())?;
    Ok(monte_carlo::run(&chain, noise, draws))
}

/// How far the point moves when each dynamic edge on the path is read `latency_ms`
/// earlier than `at`, alone and all together.
///
/// # Errors
///
/// As [`sensitivity`], [`PerturbError::BadLatency`] for a negative or non-finite latency,
/// [`PerturbError::LatencyExtrapolation`] where an edge read earlier falls before its
/// samples.
///
/// # Examples
///
/// ```
/// use frame_audit::tree::{FrameTree, LookupTime};
/// use frame_audit::{Stamp, Transform};
/// let tree = FrameTree::new();
/// for (t, x) in [(1.0, 0.0), (2.0, 1.0)] {
///     tree.set_transform(&Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(Stamp::from_secs_f64(t)?).build()?)?;
/// }
/// tree.set_static_transform(&Transform::builder("base_link", "camera").translation_m([0.2, 0.0, 0.5]).build()?)?;
/// // The base drives 1 m/s: read 30 ms late, the camera's point is 3 cm behind.
/// let late = frame_audit::perturb::latency(&tree, "odom", "camera", [0.0; 3], Stamp::from_secs_f64(1.5)?, 30.0)?;
/// assert!((late.moved_m - 0.03).abs() < 1e-9);
/// assert_eq!(late.per_edge[0].child.as_str(), "base_link");
/// assert!(frame_audit::perturb::latency(&tree, "odom", "camera", [0.0; 3], Stamp::from_secs_f64(1.01)?, 30.0).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn latency(
    tree: &FrameTree,
    target: impl FrameRef,
    source: impl FrameRef,
    point_m: [f64; 3],
    at: impl Into<LookupTime>,
    latency_ms: f64,
) -> Result<Latency, PerturbError> {
    latency::latency_ns(latency_ms)?;
    let mut chain = PathChain::read(tree, target, source, point_m, at.into())?;
    latency::read_late(tree, &mut chain, latency_ms)?;
    latency::compute(&chain, latency_ms)
}
