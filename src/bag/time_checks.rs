//! Time checks of a dynamic edge: stamps that go backwards or repeat, stamps ahead of the
//! log time, stamps from another clock, the stamp-to-log delay, and publisher stalls.

use super::edge::EdgeState;
use super::finding::{BagCheck, FindingSet};
use super::options::BagOptions;
use crate::check::Severity;

fn secs(ns: i64) -> f64 {
    ns as f64 * 1e-9
}

/// Observes one accepted sample of a dynamic edge.
pub(crate) fn observe(
    edge: &mut EdgeState,
    stamp_ns: i64,
    log_ns: i64,
    options: &BagOptions,
    findings: &mut FindingSet,
) {
    let previous = edge.observe(stamp_ns, log_ns);
    let delay_ns = log_ns.saturating_sub(stamp_ns);
    let other_clock =
        delay_ns.unsigned_abs() > options.tolerances.clock_domain_gap_ns.unsigned_abs();
    if !other_clock {
        edge.observe_delay(delay_ns);
    }
    let (parent, child, topic) = (
        edge.parent.as_str(),
        edge.child.as_str(),
        edge.topic.as_str(),
    );
    if let Some(previous_ns) = previous {
        if stamp_ns < previous_ns {
            let back_s = secs(previous_ns.saturating_sub(stamp_ns));
            findings.add(
                BagCheck::StampBackwards,
                Severity::Warn,
                parent,
                child,
                log_ns,
                back_s,
                || {
                    format!(
                        "{parent} -> {child} on {topic}: stamp {:.6} s is {back_s:.6} s before \
                         the previous stamp {:.6} s; tf2 reads this as time travel and lookups \
                         between them interpolate the wrong way",
                        secs(stamp_ns),
                        secs(previous_ns)
                    )
                },
            );
        } else if stamp_ns == previous_ns {
            findings.add(
                BagCheck::RepeatedStamp,
                Severity::Warn,
                parent,
                child,
                log_ns,
                0.0,
                || {
                    format!(
                        "{parent} -> {child} on {topic}: stamp {:.6} s sent again \
                         (TF_REPEATED_DATA); tf2 ignores the repeat, so a changed value is lost",
                        secs(stamp_ns)
                    )
                },
            );
        }
    }
    if other_clock {
        let apart_days = delay_ns as f64 / 86_400e9;
        findings.add(
            BagCheck::ClockDomain,
            Severity::Error,
            parent,
            child,
            log_ns,
            apart_days.abs(),
            || {
                format!(
                    "{parent} -> {child} on {topic}: stamp {:.3} s and log time {:.3} s are \
                     {:.1} days apart: the stamp comes from another clock (sim time against \
                     wall time, or an unset clock); every lookup at the robot's time will fail",
                    secs(stamp_ns),
                    secs(log_ns),
                    apart_days.abs()
                )
            },
        );
        // A stamp on another clock says nothing about delay or lead.
        return;
    }
    if delay_ns.saturating_neg() > options.max_stamp_lead_ns {
        let lead_s = secs(delay_ns.saturating_neg());
        findings.add(
            BagCheck::StampAheadOfLog,
            Severity::Warn,
            parent,
            child,
            log_ns,
            lead_s,
            || {
                format!(
                    "{parent} -> {child} on {topic}: stamp {:.6} s is {lead_s:.6} s after the \
                     time it was logged ({:.6} s): a stamp from the future (a clock offset \
                     between machines, or a stamp set to a predicted time)",
                    secs(stamp_ns),
                    secs(log_ns)
                )
            },
        );
    }
    if delay_ns > options.tolerances.max_age_ns {
        let delay_s = secs(delay_ns);
        findings.add(
            BagCheck::Delay,
            Severity::Warn,
            parent,
            child,
            log_ns,
            delay_s,
            || {
                format!(
                    "{parent} -> {child} on {topic}: logged {delay_s:.3} s after its stamp \
                     (more than {:.3} s): lookups at the current time extrapolate or fail",
                    secs(options.tolerances.max_age_ns)
                )
            },
        );
    }
}

/// End-of-bag time checks of a dynamic edge: the stalls, judged against the edge's own
/// median period.
pub(crate) fn finish(edge: &EdgeState, options: &BagOptions, findings: &mut FindingSet) {
    let Some(median_ns) = edge.gaps.median_ns() else {
        return;
    };
    let threshold_ns = (median_ns * options.stall_factor).max(options.min_stall_ns as f64);
    let count = edge.gaps.count_above(threshold_ns);
    let stalls: Vec<_> = edge
        .gap_candidates
        .iter()
        .filter(|g| g.gap_ns as f64 > threshold_ns)
        .collect();
    let (Some(first), Some(last)) = (stalls.first(), stalls.last()) else {
        return;
    };
    // The histogram counts by whole bins; the candidates are exact.
    let count = count.max(stalls.len() as u64);
    let worst = stalls
        .iter()
        .map(|g| g.gap_ns)
        .max()
        .unwrap_or(first.gap_ns);
    let worst_at = stalls
        .iter()
        .find(|g| g.gap_ns == worst)
        .map_or(first.end_log_ns, |g| g.end_log_ns);
    let (parent, child, topic) = (&edge.parent, &edge.child, &edge.topic);
    findings.add_many(
        BagCheck::Stall,
        Severity::Warn,
        parent,
        child,
        count,
        (
            first.end_log_ns.saturating_sub(first.gap_ns),
            last.end_log_ns,
        ),
        secs(worst),
        || {
            format!(
                "{parent} -> {child} on {topic}: {count} gap(s) longer than {:.3} s ({} x the \
                 median period {:.4} s); the longest is {:.3} s, ending at log time {:.3} s. \
                 tf2 interpolates across it without a word",
                threshold_ns * 1e-9,
                options.stall_factor,
                median_ns * 1e-9,
                secs(worst),
                secs(worst_at)
            )
        },
    );
}
