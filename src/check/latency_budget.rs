//! The chain's latency budget: how far the stamp ages along a chain move a known point.
//!
//! A chain evaluated at `query` uses each dynamic edge at its own stamp. An edge stamped
//! `age` before the query shows where its child was `age` ago; moving as it last moved,
//! the child is now elsewhere. Each aged edge is extrapolated to the query at constant
//! linear and angular velocity (from its previous sample) and the point pushed through
//! the chain both ways: a move larger than the known-point tolerance is a finding, with
//! each edge's age and its own share of the move. A robot whose edges are all current (or
//! static) gets none.

use nalgebra::{Quaternion, UnitQuaternion};

use super::{CheckKind, Finding, Severity, Tolerances, compose_chain};
use crate::frame::Stamp;
use crate::transform::{Transform, TransformError};

/// The point the `check` command moves through each chain: the recorder's probe point
/// (0.5, 0.4, 1.0) m in the chain's source frame, the point every lookup recording pushes
/// through its chain.
pub const LATENCY_PROBE_M: [f64; 3] = [0.5, 0.4, 1.0];

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// `edge` (at its stamp) moved on to `query` as it moved from `previous` to it, or `None`
/// when it cannot be (no earlier sample, no rotation, not aged).
fn extrapolated(edge: &Transform, previous: &Transform, query: Stamp) -> Option<Transform> {
    let gap_ns = edge.stamp().nanos_since(previous.stamp());
    let age_ns = query.nanos_since(edge.stamp());
    if gap_ns <= 0 || age_ns <= 0 {
        return None;
    }
    let factor = age_ns as f64 / gap_ns as f64;
    let q = |t: &Transform| {
        t.quat_xyzw()
            .ok()
            .map(|[x, y, z, w]| UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z)))
    };
    let (q0, q1) = (q(previous)?, q(edge)?);
    let rotation = (q1 * q0.inverse()).powf(factor) * q1;
    let (t0, t1) = (previous.translation_m(), edge.translation_m());
    let t = t1 + (t1 - t0) * factor;
    Transform::builder(edge.into_frame(), edge.from_frame())
        .quat_xyzw([rotation.i, rotation.j, rotation.k, rotation.w])
        .translation_m([t.x, t.y, t.z])
        .stamp(query)
        .build()
        .ok()
}

/// The latency budget of `chain` (composition order, each edge at its stamp) at `query`:
/// `previous[i]` is the sample of `chain[i]`'s edge before it (`None` for a static edge or
/// an edge with one sample). A finding ([`CheckKind::LatencyBudget`], a warning) when the
/// ages move `point_m` (in the chain's source frame) more than `known_point_m`.
///
/// # Errors
///
/// Whatever [`compose_chain`] refuses. (A `previous` shorter than `chain` leaves the
/// edges past its end unextrapolated.)
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Stamp, Transform};
/// let at = |s| Stamp::from_secs_f64(s);
/// // The base drove 1 m/s; its odometry is 100 ms old at the query.
/// let odom = |x: f64, t: f64| Transform::builder("odom", "base_link").translation_m([x, 0.0, 0.0]).stamp(at(t).unwrap()).build();
/// let (before, newest) = (odom(0.0, 0.8)?, odom(0.1, 0.9)?);
/// let findings = check::latency_budget(&[newest], &[Some(before)], at(1.0)?, [0.0; 3], &check::Tolerances::default())?;
/// assert_eq!(findings[0].check, check::CheckKind::LatencyBudget);
/// assert!((findings[0].measured - 0.1).abs() < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn latency_budget(
    chain: &[Transform],
    previous: &[Option<Transform>],
    query: Stamp,
    point_m: [f64; 3],
    tol: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    let composed = compose_chain(chain)?;
    let landed = composed.apply_point(point_m);
    let moved: Vec<(usize, Transform)> = chain
        .iter()
        .enumerate()
        .filter(|(_, edge)| !edge.is_static())
        .filter_map(|(i, edge)| {
            let before = previous.get(i)?.as_ref()?;
            Some((i, extrapolated(edge, before, query)?))
        })
        .collect();
    if moved.is_empty() {
        return Ok(Vec::new());
    }
    let with = |replaced: &[(usize, Transform)]| -> Result<[f64; 3], TransformError> {
        let mut now: Vec<Transform> = chain.to_vec();
        for (i, t) in replaced {
            now[*i] = t.clone();
        }
        Ok(compose_chain(&now)?.apply_point(point_m))
    };
    let all_m = distance(with(&moved)?, landed);
    if all_m <= tol.known_point_m {
        return Ok(Vec::new());
    }
    let mut parts = Vec::new();
    for (i, t) in &moved {
        let alone_m = distance(with(std::slice::from_ref(&(*i, t.clone())))?, landed);
        let age_ms = query.nanos_since(chain[*i].stamp()) as f64 * 1e-6;
        parts.push(format!(
            "{} is {age_ms:.0} ms old and alone moves it {:.3} m",
            chain[*i].label().name(),
            alone_m
        ));
    }
    let message = format!(
        "the stamp ages along {} move the point {:?} m by {all_m:.3} m at {query}, more \
         than the known-point tolerance {} m: {}; look the chain up at the edges' common \
         time, or budget the latency",
        composed.label().name(),
        point_m,
        tol.known_point_m,
        parts.join("; ")
    );
    let mut finding = Finding::new(
        CheckKind::LatencyBudget,
        Severity::Warn,
        &composed,
        all_m,
        tol.known_point_m,
        message,
    );
    finding.stamp = query;
    Ok(vec![finding])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(s: f64) -> Stamp {
        Stamp::from_secs_f64(s).unwrap()
    }

    fn odom(x: f64, yaw: f64, t: f64) -> Transform {
        Transform::builder("odom", "base_link")
            .translation_m([x, 0.0, 0.0])
            .rpy(0.0, 0.0, yaw)
            .stamp(at(t))
            .build()
            .unwrap()
    }

    fn mount() -> Transform {
        Transform::builder("base_link", "camera")
            .translation_m([0.2, 0.0, 0.5])
            .static_edge()
            .build()
            .unwrap()
    }

    #[test]
    fn a_current_chain_has_no_finding_and_a_stale_turning_one_has() {
        let tol = Tolerances::default();
        let point = [2.0, 0.0, 0.0];
        // Stamped at the query: nothing moves.
        let current = latency_budget(
            &[odom(1.0, 0.1, 2.0), mount()],
            &[Some(odom(0.5, 0.0, 1.9)), None],
            at(2.0),
            point,
            &tol,
        )
        .unwrap();
        assert!(current.is_empty());
        // 50 ms old, turning 1 rad/s with the point 2.2 m ahead: about 11 cm.
        let stale = latency_budget(
            &[odom(1.0, 0.1, 2.0), mount()],
            &[Some(odom(1.0, 0.0, 1.9)), None],
            at(2.05),
            point,
            &tol,
        )
        .unwrap();
        assert_eq!(stale.len(), 1);
        let f = &stale[0];
        assert_eq!(f.check, CheckKind::LatencyBudget);
        assert!((f.measured - 0.05 * 2.2).abs() < 0.005, "{}", f.measured);
        assert!(
            f.message.contains("odom_from_base_link is 50 ms old"),
            "{}",
            f.message
        );
        // The same ages within a looser tolerance: no finding.
        let loose = Tolerances {
            known_point_m: 0.2,
            ..Tolerances::default()
        };
        assert!(
            latency_budget(
                &[odom(1.0, 0.1, 2.0), mount()],
                &[Some(odom(1.0, 0.0, 1.9)), None],
                at(2.05),
                point,
                &loose
            )
            .unwrap()
            .is_empty()
        );
    }

    #[test]
    fn a_static_chain_or_one_sample_has_nothing_to_extrapolate() {
        let tol = Tolerances::default();
        assert!(
            latency_budget(&[mount()], &[None], at(5.0), [1.0; 3], &tol)
                .unwrap()
                .is_empty()
        );
        assert!(
            latency_budget(&[odom(1.0, 0.0, 1.0)], &[None], at(5.0), [1.0; 3], &tol)
                .unwrap()
                .is_empty()
        );
        assert!(
            latency_budget(&[mount()], &[], at(5.0), [1.0; 3], &tol)
                .unwrap()
                .is_empty()
        );
        assert!(latency_budget(&[], &[], at(5.0), [1.0; 3], &tol).is_err());
    }
}
