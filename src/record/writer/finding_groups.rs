//! Findings grouped for the text log: a line when a finding first appears, when it
//! changes (another severity, or a measured value that moved by half or more), and when it
//! clears (a later lookup of the same chain no longer has it), each with a running count;
//! never one line per lookup. The per-lookup table keeps every row.

use std::collections::HashMap;

use crate::check::{Finding, Severity};
use crate::frame::FrameId;

/// The lookups of one chain (its target and source, whichever lookup form asked), or
/// `None` for findings that belong to no chain (refused inserts, findings the program
/// logged).
pub(crate) type Scope = Option<(FrameId, FrameId)>;

/// What identifies a finding across lookups: its scope, check and edge.
type Key = (Scope, &'static str, FrameId, FrameId);

/// One finding as the grouping sees it.
pub(crate) struct Seen<'a> {
    pub(crate) check: &'static str,
    pub(crate) into: FrameId,
    pub(crate) from: FrameId,
    pub(crate) severity: Severity,
    pub(crate) measured: f64,
    pub(crate) text: &'a str,
}

impl<'a> Seen<'a> {
    /// A finding as the groups see it, with the text line it was logged as.
    pub(crate) fn of(finding: &Finding, text: &'a str) -> Seen<'a> {
        Seen {
            check: finding.check.name(),
            into: finding.subject.into,
            from: finding.subject.from,
            severity: finding.severity,
            measured: finding.measured,
            text,
        }
    }
}

/// A line for the text log.
pub(crate) struct Line {
    pub(crate) severity: Severity,
    pub(crate) text: String,
}

struct Group {
    /// Lookups (or occurrences, out of a chain) that had it.
    count: u64,
    first_lookup: i64,
    last_lookup: i64,
    logged_severity: Severity,
    logged_measured: f64,
    /// Whether its appearance was logged: one left unsaid (another chain said it) is not
    /// said to clear either.
    announced: bool,
    text: String,
}

#[derive(Default)]
pub(crate) struct FindingGroups {
    groups: HashMap<Key, Group>,
    /// Lookups per chain, for "n of m".
    lookups: HashMap<Scope, u64>,
    /// Whether any lookup ever had a finding (a cleared one included).
    ever: bool,
}

fn materially_changed(before: f64, now: f64) -> bool {
    match (before.is_finite(), now.is_finite()) {
        (true, true) => (now - before).abs() > 0.5 * before.abs().max(f64::MIN_POSITIVE),
        (false, false) => false,
        _ => true,
    }
}

impl FindingGroups {
    /// One lookup of `scope` (or one occurrence outside a chain) with its findings; the
    /// lines to log. A lookup that could not be evaluated (it failed before producing a
    /// chain) does not clear what it did not see: `can_clear` false.
    pub(crate) fn observe(
        &mut self,
        scope: Scope,
        lookup: i64,
        findings: &[Seen<'_>],
        can_clear: bool,
    ) -> Vec<Line> {
        let mut lines = Vec::new();
        let lookups = self.lookups.entry(scope).or_default();
        *lookups += 1;
        self.ever |= !findings.is_empty();
        let mut present: Vec<Key> = Vec::with_capacity(findings.len());
        for seen in findings {
            let key = (scope, seen.check, seen.into, seen.from);
            if present.contains(&key) {
                continue;
            }
            present.push(key);
            // The same finding on the same edge, with about the same number, already logged
            // for another chain: `check` audits every root-to-leaf chain, and a PR2's torso
            // edge is on fifty of them; one line says it, the end's line counts the chains.
            // Another number (a chain's own stamp age) is said.
            let elsewhere = self.groups.iter().any(|(k, g)| {
                k.0 != scope
                    && (k.1, k.2, k.3) == (key.1, key.2, key.3)
                    && g.logged_severity == seen.severity
                    && g.announced
                    && !materially_changed(g.logged_measured, seen.measured)
            });
            match self.groups.get_mut(&key) {
                None => {
                    let when = if scope.is_some() {
                        format!("first seen at lookup {lookup}")
                    } else {
                        "first time".to_owned()
                    };
                    if !elsewhere {
                        lines.push(Line {
                            severity: seen.severity,
                            text: format!("{} ({when})", seen.text),
                        });
                    }
                    self.groups.insert(
                        key,
                        Group {
                            count: 1,
                            first_lookup: lookup,
                            last_lookup: lookup,
                            logged_severity: seen.severity,
                            logged_measured: seen.measured,
                            announced: !elsewhere,
                            text: seen.text.to_owned(),
                        },
                    );
                }
                Some(group) => {
                    group.count += 1;
                    group.last_lookup = lookup;
                    group.text.clear();
                    group.text.push_str(seen.text);
                    if group.logged_severity != seen.severity
                        || materially_changed(group.logged_measured, seen.measured)
                    {
                        let when = if scope.is_some() {
                            format!(
                                "changed at lookup {lookup}; {} lookups with it since lookup {}",
                                group.count, group.first_lookup
                            )
                        } else {
                            format!("changed; {} times so far", group.count)
                        };
                        lines.push(Line {
                            severity: seen.severity,
                            text: format!("{} ({when})", seen.text),
                        });
                        group.logged_severity = seen.severity;
                        group.logged_measured = seen.measured;
                        group.announced = true;
                    }
                }
            }
        }
        // Out of a chain nothing clears: there is no later lookup that could show it gone.
        if scope.is_some() && can_clear {
            let cleared: Vec<Key> = self
                .groups
                .keys()
                .filter(|k| k.0 == scope && !present.contains(k))
                .copied()
                .collect();
            for key in cleared {
                if let Some(group) = self.groups.remove(&key)
                    && group.announced
                {
                    lines.push(Line {
                        severity: Severity::Info,
                        text: format!(
                            "[cleared] {} on {}_from_{} at lookup {lookup}, after {} lookups (lookups {} to {})",
                            key.1, key.2, key.3, group.count, group.first_lookup, group.last_lookup
                        ),
                    });
                }
            }
        }
        lines
    }

    /// The lookups of chains seen, when none of them ever had a finding: the end's "no
    /// findings" line says how many passed. `None` once any had one, or before any lookup.
    pub(crate) fn all_clean(&self) -> Option<u64> {
        let lookups: u64 = self
            .lookups
            .iter()
            .filter(|(scope, _)| scope.is_some())
            .map(|(_, n)| n)
            .sum();
        (!self.ever && lookups > 0).then_some(lookups)
    }

    /// For the end of a recording: every finding still present, with its count; one line
    /// for a finding on one edge that several chains have.
    pub(crate) fn still_present(&self) -> Vec<Line> {
        let mut groups: Vec<(&Key, &Group)> = self.groups.iter().collect();
        groups.sort_by_key(|(_, g)| (g.first_lookup, std::cmp::Reverse(g.logged_severity)));
        let mut lines = Vec::new();
        let mut done: Vec<(&'static str, FrameId, FrameId, Severity)> = Vec::new();
        for (key, group) in &groups {
            let edge = (key.1, key.2, key.3, group.logged_severity);
            if done.contains(&edge) {
                continue;
            }
            let same: Vec<&(&Key, &Group)> = groups
                .iter()
                .filter(|(k, g)| (k.1, k.2, k.3, g.logged_severity) == edge)
                .collect();
            if same.len() < 2 {
                continue;
            }
            done.push(edge);
            let lookups: u64 = same.iter().map(|(_, g)| g.count).sum();
            let first = same.iter().map(|(_, g)| g.first_lookup).min().unwrap_or(0);
            let last = same.iter().map(|(_, g)| g.last_lookup).max().unwrap_or(0);
            lines.push(Line {
                severity: group.logged_severity,
                text: format!(
                    "{} (still present at the end: in {lookups} lookups of {} chains, lookups \
                     {first} to {last})",
                    group.text,
                    same.len()
                ),
            });
        }
        lines.extend(
            groups
                .into_iter()
                .filter(|(key, group)| {
                    !done.contains(&(key.1, key.2, key.3, group.logged_severity))
                })
                .map(|(key, group)| {
                    let count = match key.0 {
                        Some((target, source)) => format!(
                            "in {} of {} lookups of {target} <- {source}, lookups {} to {}",
                            group.count,
                            self.lookups.get(&key.0).copied().unwrap_or(group.count),
                            group.first_lookup,
                            group.last_lookup
                        ),
                        None => format!("{} times", group.count),
                    };
                    Line {
                        severity: group.logged_severity,
                        text: format!("{} (still present at the end: {count})", group.text),
                    }
                }),
        );
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(name: &str) -> FrameId {
        FrameId::new(name).unwrap()
    }

    fn seen(measured: f64, severity: Severity) -> Seen<'static> {
        Seen {
            check: "mixed_units",
            into: frame("base_link"),
            from: frame("camera_link"),
            severity,
            measured,
            text: "[warn] mixed_units on base_link_from_camera_link",
        }
    }

    #[test]
    fn a_repeated_finding_is_one_line_until_it_changes_or_clears() {
        let scope: Scope = Some((frame("odom"), frame("camera_link")));
        let mut groups = FindingGroups::default();
        let mut lines = Vec::new();
        for lookup in 1..=100 {
            lines.extend(groups.observe(scope, lookup, &[seen(1000.0, Severity::Warn)], true));
        }
        assert_eq!(lines.len(), 1, "one line for 100 identical lookups");
        assert!(lines[0].text.contains("first seen at lookup 1"));
        let changed = groups.observe(scope, 101, &[seen(1000.0, Severity::Error)], true);
        assert_eq!(changed.len(), 1);
        assert!(
            changed[0].text.contains("101 lookups with it"),
            "{}",
            changed[0].text
        );
        // A small drift of the measured value is not a change.
        assert!(
            groups
                .observe(scope, 102, &[seen(1100.0, Severity::Error)], true)
                .is_empty()
        );
        let end = groups.still_present();
        assert_eq!(end.len(), 1);
        assert!(
            end[0].text.contains("in 102 of 102 lookups"),
            "{}",
            end[0].text
        );
        // A lookup that failed before producing a chain does not clear it.
        assert!(groups.observe(scope, 103, &[], false).is_empty());
        let cleared = groups.observe(scope, 104, &[], true);
        assert_eq!(cleared.len(), 1);
        assert!(
            cleared[0].text.contains("after 102 lookups"),
            "{}",
            cleared[0].text
        );
        assert_eq!(cleared[0].severity, Severity::Info);
        assert!(groups.still_present().is_empty());
    }

    #[test]
    fn one_edge_finding_on_many_chains_is_one_line() {
        let mut groups = FindingGroups::default();
        let mut lines = Vec::new();
        for (lookup, leaf) in ["l_gripper", "r_gripper", "head"].into_iter().enumerate() {
            let scope: Scope = Some((frame("base_footprint"), frame(leaf)));
            lines.extend(groups.observe(
                scope,
                lookup as i64 + 1,
                &[seen(5.7, Severity::Warn)],
                true,
            ));
        }
        assert_eq!(lines.len(), 1, "one line for one edge on three chains");
        let end = groups.still_present();
        assert_eq!(end.len(), 1);
        assert!(
            end[0].text.contains("in 3 lookups of 3 chains"),
            "{}",
            end[0].text
        );
        // Another severity is another finding, and says so.
        let other: Scope = Some((frame("base_footprint"), frame("laser")));
        assert_eq!(
            groups
                .observe(other, 4, &[seen(5.7, Severity::Error)], true)
                .len(),
            1
        );
        // Another number on another chain is said too.
        let far: Scope = Some((frame("base_footprint"), frame("torso")));
        assert_eq!(
            groups
                .observe(far, 5, &[seen(57.0, Severity::Warn)], true)
                .len(),
            1
        );
    }

    #[test]
    fn a_finding_left_unsaid_is_not_said_to_clear() {
        let mut groups = FindingGroups::default();
        let left: Scope = Some((frame("base_footprint"), frame("l_gripper")));
        let right: Scope = Some((frame("base_footprint"), frame("r_gripper")));
        assert_eq!(
            groups
                .observe(left, 1, &[seen(5.7, Severity::Warn)], true)
                .len(),
            1
        );
        // Said on the left chain already: nothing on the right.
        assert!(
            groups
                .observe(right, 2, &[seen(5.7, Severity::Warn)], true)
                .is_empty()
        );
        // Gone from the right chain: it was never announced there, so no "[cleared]".
        assert!(groups.observe(right, 3, &[], true).is_empty());
        // Gone from the left chain, where it was said: its clearing is said.
        let cleared = groups.observe(left, 4, &[], true);
        assert_eq!(cleared.len(), 1);
        assert!(
            cleared[0].text.starts_with("[cleared]"),
            "{}",
            cleared[0].text
        );
    }

    #[test]
    fn clean_only_while_no_lookup_had_a_finding() {
        let scope: Scope = Some((frame("odom"), frame("camera_link")));
        let mut groups = FindingGroups::default();
        assert_eq!(groups.all_clean(), None, "no lookup yet");
        groups.observe(scope, 1, &[], true);
        groups.observe(scope, 2, &[], true);
        assert_eq!(groups.all_clean(), Some(2));
        groups.observe(scope, 3, &[seen(2.0, Severity::Warn)], true);
        groups.observe(scope, 4, &[], true);
        // Cleared since, but it was there.
        assert_eq!(groups.all_clean(), None);
    }

    #[test]
    fn another_chain_does_not_clear_a_finding() {
        let a: Scope = Some((frame("odom"), frame("camera_link")));
        let b: Scope = Some((frame("odom"), frame("base_link")));
        let mut groups = FindingGroups::default();
        assert_eq!(
            groups
                .observe(a, 1, &[seen(2.0, Severity::Warn)], true)
                .len(),
            1
        );
        assert!(groups.observe(b, 2, &[], true).is_empty());
        assert!(
            groups
                .observe(a, 3, &[seen(2.0, Severity::Warn)], true)
                .is_empty()
        );
    }
}
