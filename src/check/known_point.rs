//! One known physical point, replayed through the exact chain of the failing timestep.

use serde::Serialize;

use super::{CheckKind, Finding, Severity, Tolerances, compose_chain};
use crate::frame::FrameId;
use crate::transform::{EdgeLabel, Transform, TransformError};

/// The point after one hop of a replay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopPoint {
    /// The index of the applied edge in the chain as given (composition order).
    pub hop: usize,
    /// The edge applied at this hop.
    pub edge: EdgeLabel,
    /// The frame the point is expressed in after this hop.
    pub frame: FrameId,
    /// The point, in metres, in `frame`.
    pub point_m: [f64; 3],
    /// The same point pushed through the reference chain, if one was given.
    pub reference_m: Option<[f64; 3]>,
    /// Distance between the two, in metres.
    pub residual_m: Option<f64>,
}

/// What a known-point replay found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KnownPointReport {
    /// The point in the chain's source frame (the from-frame of the last edge).
    pub start_m: [f64; 3],
    /// The point after each hop, in the order the edges are applied (source side first).
    pub hops: Vec<HopPoint>,
    /// Where the point landed in the target frame.
    pub landed_m: [f64; 3],
    /// Where it is known to be.
    pub expected_m: [f64; 3],
    /// Distance between the two, in metres.
    pub residual_m: f64,
    /// With a reference chain: the first hop at which the two replays part by more than
    /// the tolerance (index into the chain as given).
    pub first_divergent_hop: Option<usize>,
    /// The findings (empty when the point lands where it should).
    pub findings: Vec<Finding>,
}

// What the observation spine reports of this check: its findings.
impl AsRef<[Finding]> for KnownPointReport {
    fn as_ref(&self) -> &[Finding] {
        &self.findings
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Replays `point_in_source_m` through `chain` (composition order, so the last edge is
/// applied first) and compares where it lands with `expected_in_target_m`.
///
/// With a `reference` chain (nominal values, the same chain at an earlier time, or a
/// second implementation) with the same frames, the point is pushed through both and the
/// first hop where they part names the faulty edge. Without one, a wrong landing point is
/// reported for the chain as a whole, with the point after each hop.
///
/// # Errors
///
/// [`TransformError::EmptyChain`], [`TransformError::FrameMismatch`] or
/// [`TransformError::Overflow`] when `chain` or `reference` does not compose (see
/// [`compose_chain`]); [`TransformError::FrameMismatch`] when `reference` does not have
/// the same frames, edge for edge, as `chain`.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Transform};
/// let base_from_camera = Transform::builder("base_link", "camera_link")
///     .translation_m([0.1, 0.0, 0.5])
///     .build()?;
/// let report = check::known_point(
///     std::slice::from_ref(&base_from_camera),
///     [1.0, 0.0, 0.0],
///     [1.1, 0.0, 0.5],
///     None,
///     &check::Tolerances::default(),
/// )?;
/// assert!(report.residual_m < 1e-12 && report.findings.is_empty());
/// # Ok::<(), frame_audit::TransformError>(())
/// ```
pub fn known_point(
    chain: &[Transform],
    point_in_source_m: [f64; 3],
    expected_in_target_m: [f64; 3],
    reference: Option<&[Transform]>,
    tol: &Tolerances,
) -> Result<KnownPointReport, TransformError> {
    crate::observe::check("known_point", &[chain], || {
        let composed = compose_chain(chain)?;
        if let Some(reference) = reference {
            compose_chain(reference)?;
            let same_frames = reference.len() == chain.len()
                && reference.iter().zip(chain).all(|(r, c)| {
                    r.into_frame() == c.into_frame() && r.from_frame() == c.from_frame()
                });
            if !same_frames {
                let reference = compose_chain(reference)?;
                return Err(TransformError::FrameMismatch {
                    left_into: composed.into_frame(),
                    left_from: composed.from_frame(),
                    right_into: reference.into_frame(),
                    right_from: reference.from_frame(),
                });
            }
        }
        let mut point = point_in_source_m;
        let mut reference_point = reference.map(|_| point_in_source_m);
        let mut hops = Vec::with_capacity(chain.len());
        let mut first_divergent_hop = None;
        for hop in (0..chain.len()).rev() {
            let edge = &chain[hop];
            point = edge.apply_point(point);
            if let (Some(r), Some(reference)) = (reference_point.as_mut(), reference) {
                *r = reference[hop].apply_point(*r);
            }
            let residual_m = reference_point.map(|r| distance(point, r));
            if first_divergent_hop.is_none() && residual_m.is_some_and(|d| d > tol.known_point_m) {
                first_divergent_hop = Some(hop);
            }
            hops.push(HopPoint {
                hop,
                edge: edge.label(),
                frame: edge.into_frame(),
                point_m: point,
                reference_m: reference_point,
                residual_m,
            });
        }
        let residual_m = distance(point, expected_in_target_m);
        let mut findings = Vec::new();
        let lands_wrong = residual_m.is_nan() || residual_m > tol.known_point_m;
        if lands_wrong || first_divergent_hop.is_some() {
            let trail: Vec<String> = hops
                .iter()
                .map(|h| {
                    format!(
                        "{}: [{:.4}, {:.4}, {:.4}]",
                        h.frame, h.point_m[0], h.point_m[1], h.point_m[2]
                    )
                })
                .collect();
            let landing = format!(
                "the known point [{:.4}, {:.4}, {:.4}] m in {} lands at [{:.4}, {:.4}, {:.4}] m in \
                 {}, {residual_m:.4} m from where it is known to be ([{:.4}, {:.4}, {:.4}])",
                point_in_source_m[0],
                point_in_source_m[1],
                point_in_source_m[2],
                composed.from_frame(),
                point[0],
                point[1],
                point[2],
                composed.into_frame(),
                expected_in_target_m[0],
                expected_in_target_m[1],
                expected_in_target_m[2],
            );
            let finding = match first_divergent_hop {
                Some(hop) => {
                    let departed = hops
                        .iter()
                        .find(|h| h.hop == hop)
                        .and_then(|h| h.residual_m)
                        .unwrap_or(f64::NAN);
                    let mut f = Finding::new(
                        CheckKind::KnownPoint,
                        Severity::Error,
                        &chain[hop],
                        departed,
                        tol.known_point_m,
                        format!(
                            "{landing}; it parts from the reference at edge {} by {departed:.4} m. \
                             Trail: {}",
                            chain[hop].label().name(),
                            trail.join(" -> ")
                        ),
                    )
                    .at_hop(hop);
                    f.stamp = chain[hop].stamp();
                    f
                }
                None => Finding::new(
                    CheckKind::KnownPoint,
                    Severity::Error,
                    &composed,
                    residual_m,
                    tol.known_point_m,
                    format!("{landing}. Trail: {}", trail.join(" -> ")),
                ),
            };
            findings.push(finding);
        }
        Ok(KnownPointReport {
            start_m: point_in_source_m,
            hops,
            landed_m: point,
            expected_m: expected_in_target_m,
            residual_m,
            first_divergent_hop,
            findings,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(mount_yaw: f64) -> Vec<Transform> {
        vec![
            Transform::builder("odom", "base_link")
                .translation_m([2.0, 0.0, 0.0])
                .build()
                .unwrap(),
            Transform::builder("base_link", "camera_link")
                .rpy(0.0, 0.0, mount_yaw)
                .translation_m([0.1, 0.0, 0.4])
                .build()
                .unwrap(),
            Transform::builder("camera_link", "tool")
                .translation_m([0.5, 0.0, 0.0])
                .build()
                .unwrap(),
        ]
    }

    #[test]
    fn reference_names_the_hop_where_the_chains_part() {
        let tol = Tolerances::default();
        let nominal = chain(0.0);
        let faulty = chain(0.3);
        let report = known_point(&faulty, [0.0; 3], [2.6, 0.0, 0.4], Some(&nominal), &tol).unwrap();
        assert_eq!(report.first_divergent_hop, Some(1));
        assert_eq!(report.findings[0].hop, Some(1));
        assert_eq!(report.findings[0].subject.from.as_str(), "camera_link");
        // Before the faulty edge the two replays agree.
        assert_eq!(report.hops[0].residual_m, Some(0.0));
        assert!(report.hops[1].residual_m.unwrap() > 0.1);
    }

    #[test]
    fn a_correct_chain_lands_on_the_point() {
        let report = known_point(
            &chain(0.0),
            [0.0; 3],
            [2.6, 0.0, 0.4],
            None,
            &Tolerances::default(),
        )
        .unwrap();
        assert!(report.findings.is_empty());
        assert_eq!(report.hops.len(), 3);
        assert_eq!(report.hops[0].frame.as_str(), "camera_link");
    }
}
