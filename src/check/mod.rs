//! The frame checks a careful debugger runs before blaming perception or control.
//!
//! Each check is a small function that returns [`Finding`]s: a failed check is data, not
//! an `Err`. `Err` means the check could not be computed (for example, a chain whose
//! frames do not connect). A correct transform yields no warning: a false alarm is a bug.
//!
//! | check | function | needs |
//! |---|---|---|
//! | finite values | [`finite`] | the transform |
//! | quaternion norm | [`quaternion_norm`] | a transform built from a quaternion |
//! | determinant / handedness | [`determinant`] | the transform |
//! | orthonormality | [`orthonormality`] | the transform |
//! | inverse round trip | [`inverse_round_trip`] | the transform |
//! | distance preservation | [`distance_preservation`] | the transform (probe points) |
//! | unit plausibility | [`unit_plausibility`] | the robot's scale ([`Tolerances`]) |
//! | mixed units | [`mixed_units`] | a chain |
//! | identity | [`identity`], [`published_pair`], [`two_paths`] | an expectation of identity |
//! | nominal value | [`nominal`], [`nominal_chain`] | a nominal value (URDF, CAD) |
//! | timestamps | [`timestamps`] | a query time |
//! | known point | [`known_point`] | one point known in both end frames |
//! | latency budget | [`latency_budget`] | a chain's dynamic edges with their previous samples, a query time |
//! | optical convention | [`optical_convention`]; on an edge [`optical_edge`] | frame names (`*_optical_frame`, and for an edge any non-optical parent) |
//! | what the optical check skips | [`optical_coverage`] | a tree's edges |
//! | agreement | [`agreement`] | a chain (three implementations) |

mod agreement;
mod convention;
mod identity;
mod known_point;
mod latency_budget;
mod optical_coverage;
mod rigidity;
pub(crate) use rigidity::passes_rigidity;
mod timing;
// YAML needs serde-saphyr, which comes with any feature that reads files.
#[cfg(any(feature = "spec", feature = "bag", feature = "rerun"))]
mod tolerances_file;
mod units;

use serde::{Deserialize, Serialize};

use crate::frame::Stamp;
use crate::transform::{Transform, TransformError};

// The vocabulary of findings sits below the observation spine, which carries it; it is
// documented here, at its one public path.
pub use crate::finding::{CheckKind, Finding, Hint, Severity};

pub use agreement::{AgreementReport, agreement};
pub use convention::{optical_convention, optical_edge};
pub use identity::{identity, nominal, nominal_chain, published_pair, two_paths};
pub use known_point::{HopPoint, KnownPointReport, known_point};
pub use latency_budget::{LATENCY_PROBE_M, latency_budget};
pub use optical_coverage::{OpticalCoverage, OpticalSkip, SkippedOptical, optical_coverage};
pub use rigidity::{
    determinant, distance_preservation, finite, inverse_round_trip, orthonormality,
    quaternion_norm, rotation_angle_rad,
};
pub use timing::timestamps;
#[cfg(any(feature = "spec", feature = "bag", feature = "rerun"))]
pub use tolerances_file::{ToleranceFileError, read_tolerances, tolerances_from_str};
pub use units::{mixed_units, unit_plausibility};

/// Every tolerance the checks use, in one place. The defaults suit f64 data and f32 data
/// converted to f64 (f32 rounding leaves residuals near 1e-7, below every default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Identity check, translation residual (default 1e-6 m).
    pub identity_m: f64,
    /// Identity check, rotation residual (default 1e-6 rad).
    pub identity_rad: f64,
    /// Nominal check, translation difference from the nominal value (default 1e-3 m).
    pub nominal_m: f64,
    /// Nominal check, rotation difference from the nominal value (default 1e-3 rad).
    pub nominal_rad: f64,
    /// `|det(R) - 1|` (default 1e-6).
    pub determinant: f64,
    /// Frobenius norm of `R^T R - I` (default 1e-6).
    pub orthonormality: f64,
    /// Frobenius norm of `T * rigid_inverse(T) - I`, translation in metres (default 1e-6).
    pub inverse_round_trip: f64,
    /// Largest relative change of a distance between probe points (default 1e-6).
    pub distance_relative: f64,
    /// `| |q| - 1 |` of a quaternion at construction (default 1e-3; tf2 refuses
    /// `| |q|^2 - 1 | > 0.01`, about 5e-3 here).
    pub quaternion_norm: f64,
    /// The largest offset between two frames of the robot itself, for unit plausibility
    /// (default 2 m). Edges that touch a world frame are exempt.
    pub robot_extent_m: f64,
    /// A typical mount offset on the robot, used to rank candidate units (default 0.2 m).
    pub typical_offset_m: f64,
    /// Frames a robot moves in, whose edges may be any length (default REP 105's `map`,
    /// `odom`, `earth`, plus `world`).
    pub world_frames: Vec<String>,
    /// Largest age of a dynamic edge at the query time (default 0.5 s).
    pub max_age_ns: i64,
    /// Largest amount an edge may be stamped after the query time (default 0).
    pub max_future_ns: i64,
    /// Largest spread between the stamps of the dynamic edges of one chain (default 0.1 s).
    pub max_skew_ns: i64,
    /// Stamps further apart than this come from different clocks (default 365 days).
    pub clock_domain_gap_ns: i64,
    /// Known point residual (default 0.01 m: a physical measurement, not float noise).
    pub known_point_m: f64,
    /// Rotation between an optical frame and its body frame away from REP 103 (default
    /// 0.01 rad).
    pub convention_rad: f64,
    /// Largest element difference between implementations (default 1e-9).
    pub agreement: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            identity_m: 1e-6,
            identity_rad: 1e-6,
            nominal_m: 1e-3,
            nominal_rad: 1e-3,
            determinant: 1e-6,
            orthonormality: 1e-6,
            inverse_round_trip: 1e-6,
            distance_relative: 1e-6,
            quaternion_norm: 1e-3,
            robot_extent_m: 2.0,
            typical_offset_m: 0.2,
            world_frames: ["map", "odom", "earth", "world"].map(String::from).to_vec(),
            max_age_ns: 500_000_000,
            max_future_ns: 0,
            max_skew_ns: 100_000_000,
            clock_domain_gap_ns: 365 * 24 * 3600 * 1_000_000_000,
            known_point_m: 0.01,
            convention_rad: 0.01,
            agreement: 1e-9,
        }
    }
}

impl Tolerances {
    /// Whether `frame` is one the robot moves in (exempt from the robot-scale check):
    /// one of [`Tolerances::world_frames`], whole or as the last segment of a namespaced
    /// name. A fleet's bag names each robot's odometry `r1/odom`, `robot_2/map`; without
    /// the namespace rule every such edge was a unit mistake.
    ///
    /// ```
    /// use frame_audit::check::Tolerances;
    ///
    /// let tolerances = Tolerances::default();
    /// assert!(tolerances.is_world_frame("odom"));
    /// assert!(tolerances.is_world_frame("r1/odom"));
    /// assert!(tolerances.is_world_frame("/robot_2/map"));
    /// assert!(!tolerances.is_world_frame("r1/base_link"));
    /// assert!(!tolerances.is_world_frame("odometer"));
    /// ```
    pub fn is_world_frame(&self, frame: &str) -> bool {
        let last_segment = frame.rsplit('/').next().unwrap_or(frame);
        self.world_frames
            .iter()
            .any(|w| w == frame || w == last_segment)
    }
}

/// Warn just past the threshold; error when it is exceeded a hundredfold. Used by the
/// checks whose measured value grows with how wrong the transform is.
pub(crate) fn graded(measured: f64, threshold: f64) -> Severity {
    if measured.is_nan() || measured > threshold * 100.0 {
        Severity::Error
    } else {
        Severity::Warn
    }
}

/// Every check that needs nothing but the transform itself (and the robot's scale):
/// finite values, quaternion norm, determinant, orthonormality, inverse round trip,
/// distance preservation, unit plausibility and the optical convention.
///
/// ```
/// use frame_audit::{check, Transform};
/// let mirrored = Transform::builder("base_link", "camera_link")
///     .matrix3_row_major([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
///     .build()?;
/// let findings = check::audit_transform(&mirrored, &check::Tolerances::default());
/// assert!(findings.iter().any(|f| f.check == check::CheckKind::Determinant));
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn audit_transform(transform: &Transform, tolerances: &Tolerances) -> Vec<Finding> {
    crate::observe::check(
        "audit_transform",
        &[std::slice::from_ref(transform)],
        || audit(transform, tolerances, optical_convention),
    )
}

/// [`audit_transform`] for one edge of the tree (`parent_from_child`, or its inverse as a
/// hop of a chain), whose optical check is [`optical_edge`]: an optical frame under any
/// non-optical frame must be the optical rotation from it. A lookup's result is no edge:
/// audit it with [`audit_transform`].
///
/// ```
/// use frame_audit::{check, Transform};
/// let edge = Transform::builder("camera_link", "camera_color_optical_frame").build()?;
/// let tolerances = check::Tolerances::default();
/// let on_the_edge = check::audit_edge(&edge, &tolerances);
/// assert!(on_the_edge.iter().any(|f| f.check == check::CheckKind::OpticalConvention));
/// assert!(check::audit_transform(&edge, &tolerances).is_empty());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn audit_edge(parent_from_child: &Transform, tolerances: &Tolerances) -> Vec<Finding> {
    crate::observe::check(
        "audit_edge",
        &[std::slice::from_ref(parent_from_child)],
        || audit(parent_from_child, tolerances, optical_edge),
    )
}

fn audit(
    transform: &Transform,
    tolerances: &Tolerances,
    optical: fn(&Transform, &Tolerances) -> Vec<Finding>,
) -> Vec<Finding> {
    let mut findings = finite(transform);
    if !findings.is_empty() {
        // Nothing else means anything once a value is NaN.
        return findings;
    }
    findings.extend(quaternion_norm(transform, tolerances));
    findings.extend(determinant(transform, tolerances));
    findings.extend(orthonormality(transform, tolerances));
    findings.extend(inverse_round_trip(transform, tolerances));
    findings.extend(distance_preservation(transform, tolerances));
    findings.extend(unit_plausibility(transform, tolerances));
    findings.extend(optical(transform, tolerances));
    findings
}

/// [`audit_edge`] on every edge of a chain (findings carry the edge's index), plus
/// the chain-level checks: mixed units, and, given a query time, the timestamps.
/// The chain is in composition order: `chain[0] * chain[1] * ...`.
///
/// # Errors
///
/// Whatever [`compose_chain`] refuses: [`TransformError::EmptyChain`] for an empty chain,
/// [`TransformError::FrameMismatch`] when two neighbours' inner frames differ,
/// [`TransformError::Overflow`] when the product leaves f64. The per-edge problems are
/// findings, not errors.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, LengthUnit, Transform};
/// let base_from_arm = Transform::builder("base", "arm").translation_m([0.0, 0.0, 0.3]).build()?;
/// let arm_from_tool = Transform::builder("arm", "tool")
///     .translation([0.0, 0.0, 150.0], LengthUnit::Millimeter)
///     .build()?;
/// let findings = check::audit_chain(&[base_from_arm, arm_from_tool], None, &check::Tolerances::default())?;
/// assert!(findings.iter().any(|f| f.check == check::CheckKind::MixedUnits));
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn audit_chain(
    chain: &[Transform],
    query: Option<Stamp>,
    tolerances: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check("audit_chain", &[chain], || {
        compose_chain(chain)?;
        let mut findings = Vec::new();
        for (hop, edge) in chain.iter().enumerate() {
            findings.extend(
                audit_edge(edge, tolerances)
                    .into_iter()
                    .map(|f| f.at_hop(hop)),
            );
        }
        findings.extend(mixed_units(chain)?);
        if let Some(query) = query {
            findings.extend(timestamps(chain, query, tolerances)?);
        }
        Ok(findings)
    })
}

/// Composes a chain given in composition order (`chain[0] * chain[1] * ...`), checking
/// that each pair of inner frames matches.
///
/// # Errors
///
/// [`TransformError::EmptyChain`] for an empty chain; [`TransformError::FrameMismatch`]
/// when one edge's from-frame is not the next edge's into-frame;
/// [`TransformError::Overflow`] when the product leaves f64.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Transform, TransformError};
/// let a_from_b = Transform::builder("a", "b").translation_m([1.0, 0.0, 0.0]).build()?;
/// let b_from_c = Transform::builder("b", "c").translation_m([0.0, 1.0, 0.0]).build()?;
/// let a_from_c = check::compose_chain(&[a_from_b.clone(), b_from_c.clone()])?;
/// assert_eq!(a_from_c.apply_point([0.0; 3]), [1.0, 1.0, 0.0]);
/// assert!(matches!(check::compose_chain(&[b_from_c, a_from_b]), Err(TransformError::FrameMismatch { .. })));
/// assert_eq!(check::compose_chain(&[]), Err(TransformError::EmptyChain));
/// # Ok::<(), TransformError>(())
/// ```
pub fn compose_chain(chain: &[Transform]) -> Result<Transform, TransformError> {
    // One report for the chain, not one per pair: while it is heard, the pairs compose
    // quiet.
    let listening = crate::observe::listening();
    let quiet = listening.then(crate::observe::Quiet::enter);
    let composed = chain
        .split_first()
        .ok_or(TransformError::EmptyChain)
        .and_then(|(first, rest)| {
            rest.iter()
                .try_fold(first.clone(), |acc, next| acc.compose(next))
        });
    drop(quiet);
    if listening {
        let factors: Vec<&Transform> = chain.iter().collect();
        crate::observe::composed(&factors, &composed);
    }
    composed
}
