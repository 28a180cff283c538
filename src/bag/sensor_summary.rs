//! The sensor audit per topic and target: counts, waits by nearest-rank percentiles, the
//! smallest wait that makes every message that ever becomes ready ready, and the findings
//! `sensor_unknown_frame`, `sensor_not_transformable` and `sensor_late` (plus
//! `leading_slash` for a `frame_id` tf2 refuses for its `/`), one per topic and target.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use super::finding::{BagCheck, FindingSet};
use super::sensor_readiness::{MessageOutcome, NeverReason, Outcome};
use crate::check::Severity;

/// Percentiles of the waits, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaitPercentiles {
    /// Median, by nearest rank.
    pub p50: f64,
    /// 99th percentile, by nearest rank.
    pub p99: f64,
    /// The largest wait.
    pub max: f64,
}

/// Would tf2 have transformed the messages of one topic into one target frame?
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorReport {
    /// The topic.
    pub topic: String,
    /// Its message type.
    #[serde(rename = "type")]
    pub type_name: String,
    /// The distinct `frame_id`s of its messages, sorted.
    pub frame_ids: Vec<String>,
    /// The target frame (`None`: the messages' frame is in no transform, so it has no
    /// root).
    pub target: Option<String>,
    /// Messages.
    pub messages: u64,
    /// Transformable within the wait (`--wait`) after arrival.
    pub ready: u64,
    /// Transformable, later than the wait.
    pub late: u64,
    /// Never transformable up to the end of the bag, by tf2's reason at the end of the
    /// wait (`unknown_frame`, `no_path`, `extrapolation_past`, `extrapolation_future`,
    /// `no_data`); only reasons that occur.
    pub never: BTreeMap<String, u64>,
    /// The waits of the messages that become transformable; `None` when none does.
    pub wait_ms: Option<WaitPercentiles>,
    /// The smallest wait that makes every message that becomes transformable ready (their
    /// largest wait; 0 when none does).
    pub suggested_wait_ms: f64,
    /// Smallest log time of a late or never message.
    pub first_failure_log_time_ns: Option<i64>,
    /// Largest log time of a late or never message.
    pub last_failure_log_time_ns: Option<i64>,
}

/// Nearest rank: the smallest value with at least `percent` of the values at or below it.
fn nearest_rank(sorted: &[i64], percent: f64) -> i64 {
    let n = sorted.len();
    let rank = ((percent / 100.0) * n as f64).ceil() as usize;
    sorted
        .get(rank.clamp(1, n.max(1)) - 1)
        .copied()
        .unwrap_or(0)
}

fn ms(ns: i64) -> f64 {
    ns as f64 / 1e6
}

/// A wait to suggest: the largest wait rounded up to a whole 10 ms (a whole ms below 10).
fn round_wait_ms(max_ms: f64) -> f64 {
    if max_ms >= 10.0 {
        (max_ms / 10.0).ceil() * 10.0
    } else {
        max_ms.ceil().max(1.0)
    }
}

#[derive(Debug, Default)]
struct Span {
    count: u64,
    first_ns: i64,
    last_ns: i64,
}

impl Span {
    fn add(&mut self, log_ns: i64) {
        if self.count == 0 {
            self.first_ns = log_ns;
            self.last_ns = log_ns;
        }
        self.count += 1;
        self.first_ns = self.first_ns.min(log_ns);
        self.last_ns = self.last_ns.max(log_ns);
    }
}

#[derive(Debug, Default)]
struct Group {
    type_name: String,
    frames: BTreeSet<String>,
    all: Span,
    waits_ns: Vec<i64>,
    max_wait_ns: Option<i64>,
    /// The frame of the message that waited longest.
    slowest_frame: String,
    late: Span,
    never: BTreeMap<NeverReason, u64>,
    not_transformable: Span,
    unknown: Span,
    unknown_frames: BTreeMap<String, u64>,
    failures: Span,
}

/// Groups the outcomes by topic and target.
#[derive(Debug, Default)]
pub(crate) struct SensorSummary {
    groups: BTreeMap<(String, Option<String>), Group>,
}

impl SensorSummary {
    pub(crate) fn add(&mut self, o: &MessageOutcome<'_>) {
        let key = (o.topic.to_owned(), o.target.map(str::to_owned));
        let group = self.groups.entry(key).or_default();
        if group.all.count == 0 {
            group.type_name = o.type_name.to_owned();
        }
        if !group.frames.contains(o.frame) {
            group.frames.insert(o.frame.to_owned());
        }
        group.all.add(o.log_ns);
        match o.outcome {
            Outcome::Ready { wait_ns, late } => {
                if group.max_wait_ns.is_none_or(|w| wait_ns > w) {
                    group.max_wait_ns = Some(wait_ns);
                    group.slowest_frame = o.frame.to_owned();
                }
                group.waits_ns.push(wait_ns);
                if late {
                    group.late.add(o.log_ns);
                    group.failures.add(o.log_ns);
                }
            }
            Outcome::Never(reason) => {
                *group.never.entry(reason).or_default() += 1;
                group.failures.add(o.log_ns);
                if reason == NeverReason::UnknownFrame {
                    group.unknown.add(o.log_ns);
                    *group.unknown_frames.entry(o.frame.to_owned()).or_default() += 1;
                } else {
                    group.not_transformable.add(o.log_ns);
                }
            }
        }
    }

    /// The report entries (sorted by topic, then target with `None` last) and their
    /// findings.
    pub(crate) fn finish(
        self,
        wait_ns: i64,
        cache_ns: i64,
        findings: &mut FindingSet,
    ) -> Vec<SensorReport> {
        let mut entries: Vec<SensorReport> = Vec::new();
        for ((topic, target), mut group) in self.groups {
            group.waits_ns.sort_unstable();
            let report = entry(&topic, target.as_deref(), &group);
            add_findings(&report, &group, wait_ns, cache_ns, findings);
            entries.push(report);
        }
        entries.sort_by(|a, b| {
            a.topic
                .cmp(&b.topic)
                .then_with(|| match (&a.target, &b.target) {
                    (Some(x), Some(y)) => x.cmp(y),
                    (Some(_), None) => std::cmp::Ordering::Less,
                    (None, Some(_)) => std::cmp::Ordering::Greater,
                    (None, None) => std::cmp::Ordering::Equal,
                })
        });
        entries
    }
}

fn entry(topic: &str, target: Option<&str>, group: &Group) -> SensorReport {
    let waits = &group.waits_ns;
    let max_ns = waits.last().copied();
    let never_total: u64 = group.never.values().sum();
    SensorReport {
        topic: topic.to_owned(),
        type_name: group.type_name.clone(),
        frame_ids: group.frames.iter().cloned().collect(),
        target: target.map(str::to_owned),
        messages: group.all.count,
        ready: group.all.count - group.late.count - never_total,
        late: group.late.count,
        never: group
            .never
            .iter()
            .map(|(reason, count)| (reason.name().to_owned(), *count))
            .collect(),
        wait_ms: max_ns.map(|max_ns| WaitPercentiles {
            p50: ms(nearest_rank(waits, 50.0)),
            p99: ms(nearest_rank(waits, 99.0)),
            max: ms(max_ns),
        }),
        suggested_wait_ms: max_ns.map_or(0.0, ms),
        first_failure_log_time_ns: (group.failures.count > 0).then_some(group.failures.first_ns),
        last_failure_log_time_ns: (group.failures.count > 0).then_some(group.failures.last_ns),
    }
}

/// What to do about each reason a message never transforms.
fn never_hint(reason: NeverReason, frames: &str, target: &str, cache_ns: i64) -> String {
    match reason {
        NeverReason::ExtrapolationFuture => format!(
            "their stamps stay ahead of the newest tf on the path to {target} up to the end \
             of the bag: the tf stops early, or the sensor stamps with a clock that runs ahead"
        ),
        NeverReason::ExtrapolationPast => format!(
            "their stamps are older than tf2 holds (before the path's first tf, or more than \
             the {:.1} s cache before its newest): stamp them when they are measured, or \
             give the buffer a longer cache (--cache)",
            cache_ns as f64 * 1e-9
        ),
        NeverReason::NoPath => format!(
            "{frames} and {target} are in separate trees: publish the transform that joins \
             them"
        ),
        NeverReason::NoData => "an edge on the path holds a single sample at another time (a \
             moving transform published once): publish it on /tf_static if it is fixed, or \
             keep publishing it"
            .to_owned(),
        NeverReason::UnknownFrame => format!("tf2 does not know {frames}"),
    }
}

fn add_findings(
    report: &SensorReport,
    group: &Group,
    wait_ns: i64,
    cache_ns: i64,
    findings: &mut FindingSet,
) {
    let topic = report.topic.as_str();
    let target = report.target.as_deref().unwrap_or("");
    let n = report.messages;
    let frames = report.frame_ids.join(", ");
    if group.late.count > 0 {
        let max_ms = report.suggested_wait_ms;
        let span_s = group.all.last_ns.saturating_sub(group.all.first_ns) as f64 * 1e-9;
        let rate_hz =
            (group.all.count > 1 && span_s > 0.0).then(|| (group.all.count - 1) as f64 / span_s);
        let queue = rate_hz.map_or(String::new(), |hz| {
            // The slowest message plus those that arrive while it waits.
            let depth = 1 + (max_ms * 1e-3 * hz).floor() as u64;
            format!(", or a queue of {depth} at {hz:.0} Hz")
        });
        let within = if wait_ns == 0 {
            "on arrival".to_owned()
        } else {
            format!("within the {:.0} ms wait", ms(wait_ns))
        };
        // At the default wait (a lookup on arrival) a late message is advice; past a wait
        // the user gave, it is a message their code drops.
        let severity = if wait_ns == 0 {
            Severity::Info
        } else {
            Severity::Warn
        };
        let slowest = group.slowest_frame.as_str();
        findings.add_many(
            BagCheck::SensorLate,
            severity,
            target,
            topic,
            group.late.count,
            (group.late.first_ns, group.late.last_ns),
            max_ms,
            || {
                format!(
                    "tf for {slowest} -> {target} arrives up to {max_ms:.1} ms after the \
                     {topic} messages ({} of {n} not transformable {within}): wait {:.0} ms{queue}",
                    group.late.count,
                    round_wait_ms(max_ms)
                )
            },
        );
    }
    if group.not_transformable.count > 0 {
        let reasons: Vec<String> = group
            .never
            .iter()
            .filter(|(r, _)| **r != NeverReason::UnknownFrame)
            .map(|(r, c)| format!("{c} {}", r.name()))
            .collect();
        let main = group
            .never
            .iter()
            .filter(|(r, _)| **r != NeverReason::UnknownFrame)
            .max_by_key(|(_, c)| **c)
            .map_or(NeverReason::NoData, |(r, _)| *r);
        let count = group.not_transformable.count;
        findings.add_many(
            BagCheck::SensorNotTransformable,
            Severity::Warn,
            target,
            topic,
            count,
            (
                group.not_transformable.first_ns,
                group.not_transformable.last_ns,
            ),
            count as f64,
            || {
                format!(
                    "{count} of {n} messages on {topic} (frame {frames}) never transform into \
                     {target} ({}): {}",
                    reasons.join(", "),
                    never_hint(main, &frames, target, cache_ns)
                )
            },
        );
    }
    if group.unknown.count > 0 {
        add_unknown(report, group, findings);
    }
}

fn add_unknown(report: &SensorReport, group: &Group, findings: &mut FindingSet) {
    let topic = report.topic.as_str();
    let target = report.target.as_deref().unwrap_or("");
    let n = report.messages;
    let count = group.unknown.count;
    let mut why: Vec<String> = Vec::new();
    let mut only_empty = true;
    for (frame, c) in &group.unknown_frames {
        if frame.is_empty() {
            why.push(format!(
                "{c} have an empty frame_id, which tf2 refuses to look up"
            ));
            continue;
        }
        only_empty = false;
        if let Some(bare) = frame.strip_prefix('/') {
            why.push(format!(
                "{c} are in \"{frame}\": tf2's BufferCore refuses a frame_id that starts \
                 with '/' (a MessageFilter strips one '/' and would take it as \"{bare}\")"
            ));
            findings.add_many(
                BagCheck::LeadingSlash,
                Severity::Warn,
                frame,
                bare,
                *c,
                (group.unknown.first_ns, group.unknown.last_ns),
                0.0,
                || {
                    format!(
                        "{c} message(s) on {topic} are in frame \"{frame}\": tf2's BufferCore \
                         refuses a frame_id with a leading '/', so no lookup of them succeeds; \
                         a MessageFilter, which strips one '/', would accept them as \
                         \"{bare}\". Drop the leading '/'"
                    )
                },
            );
        } else if report.target.is_none() {
            why.push(format!(
                "{c} are in \"{frame}\", which no transform in the bag names"
            ));
        } else {
            why.push(format!(
                "{c} are in \"{frame}\", which tf2 does not know at their arrival and \
                 after (or the tree has a loop)"
            ));
        }
    }
    // Data nobody transforms (joint states) often has an empty frame_id: say so, quietly.
    let severity = if only_empty {
        Severity::Info
    } else {
        Severity::Warn
    };
    findings.add_many(
        BagCheck::SensorUnknownFrame,
        severity,
        target,
        topic,
        count,
        (group.unknown.first_ns, group.unknown.last_ns),
        count as f64,
        || {
            format!(
                "{count} of {n} messages on {topic} cannot be looked up: {}",
                why.join("; ")
            )
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome<'a>(frame: &'a str, log_ns: i64, outcome: Outcome) -> MessageOutcome<'a> {
        MessageOutcome {
            topic: "/camera/image_raw",
            type_name: "sensor_msgs/msg/Image",
            frame,
            target: Some("map"),
            log_ns,
            stamp_ns: log_ns,
            outcome,
        }
    }

    #[test]
    fn percentiles_are_nearest_rank_and_counts_add_up() {
        let mut summary = SensorSummary::default();
        let ms = 1_000_000;
        for (i, wait) in [0, 0, 10, 20, 48].iter().enumerate() {
            let late = *wait > 0;
            summary.add(&outcome(
                "camera_optical_frame",
                i as i64 * 33 * ms,
                Outcome::Ready {
                    wait_ns: wait * ms,
                    late,
                },
            ));
        }
        summary.add(&outcome(
            "camera_optical_frame",
            200 * ms,
            Outcome::Never(NeverReason::ExtrapolationFuture),
        ));
        let mut findings = FindingSet::default();
        let entries = summary.finish(0, 10_000 * ms, &mut findings);
        let e = &entries[0];
        assert_eq!((e.messages, e.ready, e.late), (6, 2, 3));
        assert_eq!(e.never.get("extrapolation_future"), Some(&1));
        let w = e.wait_ms.expect("waits");
        // 5 waits: p50 is the 3rd (10 ms), p99 the 5th (48 ms).
        assert_eq!((w.p50, w.p99, w.max), (10.0, 48.0, 48.0));
        assert_eq!(e.suggested_wait_ms, 48.0);
        assert_eq!(e.first_failure_log_time_ns, Some(66 * ms));
        assert_eq!(e.last_failure_log_time_ns, Some(200 * ms));
        let found = findings.into_sorted();
        let late = found
            .iter()
            .find(|f| f.check == BagCheck::SensorLate)
            .expect("late");
        assert_eq!(late.severity, Severity::Info);
        assert!(
            late.message.contains("up to 48.0 ms") && late.message.contains("wait 50 ms"),
            "{}",
            late.message
        );
        // 6 messages over 200 ms: 25 Hz; 48 ms at 25 Hz is the slowest plus one more.
        assert!(
            late.message.contains("a queue of 2 at 25 Hz"),
            "{}",
            late.message
        );
        assert!(
            found
                .iter()
                .any(|f| f.check == BagCheck::SensorNotTransformable)
        );
    }

    #[test]
    fn a_slashed_frame_is_unknown_and_says_a_message_filter_would_take_it() {
        let mut summary = SensorSummary::default();
        summary.add(&outcome(
            "/camera_optical_frame",
            5,
            Outcome::Never(NeverReason::UnknownFrame),
        ));
        let mut findings = FindingSet::default();
        let entries = summary.finish(0, 1, &mut findings);
        assert_eq!(entries[0].wait_ms, None);
        assert_eq!(entries[0].suggested_wait_ms, 0.0);
        let found = findings.into_sorted();
        let checks: Vec<&str> = found.iter().map(|f| f.check.name()).collect();
        assert!(checks.contains(&"leading_slash"), "{checks:?}");
        assert!(checks.contains(&"sensor_unknown_frame"), "{checks:?}");
        let slash = found
            .iter()
            .find(|f| f.check == BagCheck::LeadingSlash)
            .unwrap();
        assert!(slash.message.contains("MessageFilter"), "{}", slash.message);
    }
}
