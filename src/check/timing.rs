//! Timestamps: stale edges, edges from the future, skew within a chain, and stamps from
//! different clocks (simulation time against wall-clock time).

use super::{CheckKind, Finding, Severity, Tolerances, compose_chain};
use crate::frame::Stamp;
use crate::transform::{Transform, TransformError};

fn secs(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

/// Checks the stamps of a chain (composition order) against the query time. Static edges
/// hold at every time and are skipped.
///
/// - age: a dynamic edge stamped more than `max_age_ns` before the query;
/// - future: an edge stamped more than `max_future_ns` after the query;
/// - skew: the dynamic edges' stamps spread over more than `max_skew_ns`;
/// - clock domain: a stamp more than `clock_domain_gap_ns` from the query (or from another
///   edge) is on another clock, an error; such an edge gets no age or future finding, since
///   those numbers would be meaningless.
///
/// # Errors
///
/// Whatever [`compose_chain`] refuses: [`TransformError::EmptyChain`] for an empty chain,
/// [`TransformError::FrameMismatch`] when two neighbours' inner frames differ,
/// [`TransformError::Overflow`] when the product leaves f64.
///
/// # Examples
///
/// ```
/// use frame_audit::{check, Stamp, Transform};
/// let odom_from_base = Transform::builder("odom", "base")
///     .stamp(Stamp::from_secs_f64(10.0)?)
///     .build()?;
/// // Asked about two seconds later: the edge is stale.
/// let findings = check::timestamps(&[odom_from_base], Stamp::from_secs_f64(12.0)?, &check::Tolerances::default())?;
/// assert_eq!(findings[0].check, check::CheckKind::StampAge);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn timestamps(
    chain: &[Transform],
    query: Stamp,
    tol: &Tolerances,
) -> Result<Vec<Finding>, TransformError> {
    crate::observe::check("timestamps", &[chain], || {
        let composed = compose_chain(chain)?;
        let mut findings = Vec::new();
        let dynamic: Vec<(usize, &Transform)> = chain
            .iter()
            .enumerate()
            .filter(|(_, t)| !t.is_static())
            .collect();
        for &(hop, edge) in &dynamic {
            let name = edge.label().name();
            let age_ns = query.nanos_since(edge.stamp());
            // Saturated at i64::MIN for a stamp far in the future: negate without overflow.
            let ahead_ns = age_ns.saturating_neg();
            if age_ns.unsigned_abs() > tol.clock_domain_gap_ns.unsigned_abs() {
                let mut finding = Finding::new(
                    CheckKind::ClockDomain,
                    Severity::Error,
                    edge,
                    secs(age_ns),
                    secs(tol.clock_domain_gap_ns),
                    format!(
                        "{name} is stamped {} but the query is at {query}, {:.3e} s apart: they \
                         come from different clocks (simulation time against wall-clock time?)",
                        edge.stamp(),
                        secs(age_ns)
                    ),
                );
                finding.stamp = query;
                findings.push(finding.at_hop(hop));
            } else if age_ns > tol.max_age_ns {
                findings.push(
                    Finding::new(
                        CheckKind::StampAge,
                        Severity::Warn,
                        edge,
                        secs(age_ns),
                        secs(tol.max_age_ns),
                        format!(
                            "{name} is {:.3} s old at the query time {query} (stamped {}, limit \
                             {:.3} s): it is stale; is its publisher still running?",
                            secs(age_ns),
                            edge.stamp(),
                            secs(tol.max_age_ns)
                        ),
                    )
                    .at_hop(hop),
                );
            } else if ahead_ns > tol.max_future_ns {
                findings.push(
                    Finding::new(
                        CheckKind::StampFuture,
                        Severity::Warn,
                        edge,
                        secs(ahead_ns),
                        secs(tol.max_future_ns),
                        format!(
                            "{name} is stamped {}, {:.3} s after the query time {query}: data \
                             from the future was used for an earlier event",
                            edge.stamp(),
                            secs(ahead_ns)
                        ),
                    )
                    .at_hop(hop),
                );
            }
        }
        let same_clock: Vec<&(usize, &Transform)> = dynamic
            .iter()
            .filter(|(_, t)| {
                query.nanos_since(t.stamp()).unsigned_abs()
                    <= tol.clock_domain_gap_ns.unsigned_abs()
            })
            .collect();
        let oldest = same_clock.iter().min_by_key(|(_, t)| t.stamp());
        let newest = same_clock.iter().max_by_key(|(_, t)| t.stamp());
        if let (Some(&&(oldest_hop, oldest)), Some(&&(_, newest))) = (oldest, newest) {
            let skew_ns = newest.stamp().nanos_since(oldest.stamp());
            if skew_ns > tol.max_skew_ns {
                let mut finding = Finding::new(
                    CheckKind::StampSkew,
                    Severity::Warn,
                    &composed,
                    secs(skew_ns),
                    secs(tol.max_skew_ns),
                    format!(
                        "the edges of {} were stamped {:.3} s apart (oldest {} at {}, newest {} \
                         at {}); they do not describe one instant",
                        composed.label().name(),
                        secs(skew_ns),
                        oldest.label().name(),
                        oldest.stamp(),
                        newest.label().name(),
                        newest.stamp()
                    ),
                );
                finding.hop = Some(oldest_hop);
                finding.stamp = query;
                findings.push(finding);
            }
        }
        Ok(findings)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(into: &str, from: &str, stamp_ns: i64) -> Transform {
        Transform::builder(into, from)
            .stamp(Stamp::from_nanos(stamp_ns))
            .build()
            .unwrap()
    }

    #[test]
    fn fresh_chain_is_silent() {
        let chain = [edge("a", "b", 1_000_000_000), edge("b", "c", 1_010_000_000)];
        let findings = timestamps(
            &chain,
            Stamp::from_nanos(1_020_000_000),
            &Tolerances::default(),
        )
        .unwrap();
        assert!(findings.is_empty(), "{findings:?}");
    }

    #[test]
    fn stale_edge_is_named() {
        let chain = [edge("a", "b", 1_000_000_000), edge("b", "c", 3_000_000_000)];
        let findings = timestamps(
            &chain,
            Stamp::from_nanos(3_000_000_000),
            &Tolerances::default(),
        )
        .unwrap();
        let age = findings
            .iter()
            .find(|f| f.check == CheckKind::StampAge)
            .unwrap();
        assert_eq!(age.hop, Some(0));
        assert!((age.measured - 2.0).abs() < 1e-12);
        assert!(findings.iter().any(|f| f.check == CheckKind::StampSkew));
    }

    #[test]
    fn simulation_time_against_wall_clock_is_an_error() {
        let wall = 1_765_000_000_000_000_000;
        let chain = [edge("a", "b", wall), edge("b", "c", 12_000_000_000)];
        let findings = timestamps(&chain, Stamp::from_nanos(wall), &Tolerances::default()).unwrap();
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert_eq!(findings[0].check, CheckKind::ClockDomain);
        assert_eq!(findings[0].hop, Some(1));
        assert_eq!(findings[0].severity, Severity::Error);
    }

    #[test]
    fn static_edges_and_future_stamps() {
        let chain = [
            edge("a", "b", 0).with_static(true),
            edge("b", "c", 2_000_000_000),
        ];
        let findings = timestamps(
            &chain,
            Stamp::from_nanos(1_900_000_000),
            &Tolerances::default(),
        )
        .unwrap();
        assert_eq!(findings.len(), 1);
        assert_eq!(findings[0].check, CheckKind::StampFuture);
        assert_eq!(findings[0].hop, Some(1));
    }
}
