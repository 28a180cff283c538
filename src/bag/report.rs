//! The bag report: what was read, the tree's edges with their statistics, and the grouped
//! findings; as JSON (serde) and as a human report (`Display`).

use std::collections::{BTreeMap, HashSet};
use std::fmt;

use serde::{Deserialize, Serialize};

use super::chain_delay::ChainReport;
use super::edge::EdgeReport;
use super::finding::BagFinding;
use super::sensor_summary::SensorReport;
use crate::check::Severity;

/// What was read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BagSummary {
    /// The bag's path as given.
    pub path: String,
    /// `"mcap"` or `"sqlite3"`.
    pub storage: String,
    /// Log time from the first to the last message, seconds.
    pub duration_s: f64,
    /// Messages read, on every topic.
    pub messages: u64,
    /// Transforms read (every `TransformStamped`, refused ones included).
    pub transforms: u64,
    /// Log time of the first message, nanoseconds (the human report's time origin; not in
    /// the JSON, so 0 in a report read back from it).
    #[serde(skip)]
    pub first_log_time_ns: i64,
}

/// The audit of one bag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BagReport {
    /// What was read.
    pub bag: BagSummary,
    /// Every edge, sorted by parent, child, static.
    pub edges: Vec<EdgeReport>,
    /// Would tf2 have transformed the sensor messages: one entry per topic and target,
    /// sorted by topic, then target (`null` last). Empty when the bag has no sensor topic.
    pub sensors: Vec<SensorReport>,
    /// The grouped findings, most severe first.
    pub findings: Vec<BagFinding>,
    /// The net delay of the chain asked for with [`super::BagOptions::chain`] (absent
    /// from the JSON when none was asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chain: Option<ChainReport>,
}

impl BagReport {
    /// The most severe finding's severity, if there is any finding.
    pub fn worst(&self) -> Option<Severity> {
        self.findings.iter().map(|f| f.severity).max()
    }

    /// Whether any finding reaches warning.
    pub fn has_problems(&self) -> bool {
        self.worst().is_some_and(|s| s >= Severity::Warn)
    }
}

fn opt(value: Option<f64>, scale: f64, unit: &str, digits: usize) -> String {
    value.map_or("-".to_owned(), |v| format!("{:.digits$} {unit}", v * scale))
}

fn write_edge(
    f: &mut fmt::Formatter<'_>,
    depth: usize,
    edge: &EdgeReport,
    start_ns: i64,
) -> fmt::Result {
    let indent = "  ".repeat(depth);
    if edge.is_static {
        writeln!(
            f,
            "{indent}{} [static, {} sample(s) on {}]",
            edge.child, edge.count, edge.topic
        )
    } else {
        writeln!(
            f,
            "{indent}{} [{}, median gap {}, max gap {}, delay mean {} max {}, {} samples on {}, \
             stamps {:+.3} .. {:+.3} s]",
            edge.child,
            opt(edge.rate_hz, 1.0, "Hz", 1),
            opt(edge.median_gap_s, 1e3, "ms", 1),
            opt(edge.max_gap_s, 1e3, "ms", 1),
            opt(edge.delay_mean_s, 1e3, "ms", 2),
            opt(edge.delay_max_s, 1e3, "ms", 2),
            edge.count,
            edge.topic,
            edge.first_stamp_ns.saturating_sub(start_ns) as f64 * 1e-9,
            edge.last_stamp_ns.saturating_sub(start_ns) as f64 * 1e-9
        )
    }
}

/// The chain's net delay, as `tf2_monitor` prints it: the chain, the net delay, each edge.
fn write_chain(f: &mut fmt::Formatter<'_>, chain: &ChainReport) -> fmt::Result {
    let mut frames = vec![chain.source.as_str()];
    for edge in &chain.edges {
        let next = if frames.last() == Some(&edge.child.as_str()) {
            edge.parent.as_str()
        } else {
            edge.child.as_str()
        };
        frames.push(next);
    }
    writeln!(
        f,
        "chain {} -> {}: {}",
        chain.source,
        chain.target,
        frames.join(" -> ")
    )?;
    match (chain.net_delay_avg_ms, chain.net_delay_max_ms) {
        (Some(avg), Some(max)) => writeln!(
            f,
            "  net delay avg {avg:.2} ms, max {max:.2} ms ({} evaluations)",
            chain.evaluations
        )?,
        _ => writeln!(
            f,
            "  net delay: none (no dynamic edge with a sample on each)"
        )?,
    }
    for edge in &chain.edges {
        if edge.is_static {
            writeln!(f, "  {} -> {}: static", edge.parent, edge.child)?;
        } else {
            writeln!(
                f,
                "  {} -> {}: delay avg {}, max {}",
                edge.parent,
                edge.child,
                opt(edge.delay_avg_ms, 1.0, "ms", 2),
                opt(edge.delay_max_ms, 1.0, "ms", 2)
            )?;
        }
    }
    Ok(())
}

fn write_sensor(f: &mut fmt::Formatter<'_>, s: &SensorReport) -> fmt::Result {
    let target = s.target.as_deref().unwrap_or("(no tree)");
    write!(
        f,
        "  {} [{}] {} -> {}: {} messages, {} ready, {} late",
        s.topic,
        s.type_name,
        s.frame_ids
            .iter()
            .map(|f| if f.is_empty() { "\"\"" } else { f.as_str() })
            .collect::<Vec<_>>()
            .join(", "),
        target,
        s.messages,
        s.ready,
        s.late
    )?;
    if !s.never.is_empty() {
        let never: Vec<String> = s.never.iter().map(|(r, c)| format!("{c} {r}")).collect();
        write!(f, ", never: {}", never.join(", "))?;
    }
    if let Some(w) = s.wait_ms {
        write!(
            f,
            "; wait p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
            w.p50, w.p99, w.max
        )?;
    }
    writeln!(f)
}

impl fmt::Display for BagReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = &self.bag;
        writeln!(
            f,
            "bag {} ({}): {:.3} s from log time {:.3} s, {} messages, {} transforms, {} edges",
            b.path,
            b.storage,
            b.duration_s,
            b.first_log_time_ns as f64 * 1e-9,
            b.messages,
            b.transforms,
            self.edges.len()
        )?;
        let mut children: BTreeMap<&str, Vec<&EdgeReport>> = BTreeMap::new();
        for edge in &self.edges {
            children.entry(&edge.parent).or_default().push(edge);
        }
        let has_parent: HashSet<&str> = self.edges.iter().map(|e| e.child.as_str()).collect();
        let mut roots: Vec<&str> = children
            .keys()
            .copied()
            .filter(|p| !has_parent.contains(p))
            .collect();
        // A tree that is all cycle has no root: start it anywhere.
        let mut shown: HashSet<&str> = HashSet::new();
        let mut pending: Vec<&str> = children.keys().copied().collect();
        pending.retain(|p| !roots.contains(p));
        roots.extend(pending);
        for root in roots {
            if shown.contains(root) {
                continue;
            }
            writeln!(f, "{root}")?;
            shown.insert(root);
            let mut stack: Vec<(usize, &EdgeReport)> = children
                .get(root)
                .map(|v| v.iter().rev().map(|e| (1, *e)).collect())
                .unwrap_or_default();
            while let Some((depth, edge)) = stack.pop() {
                write_edge(f, depth, edge, b.first_log_time_ns)?;
                if !shown.insert(edge.child.as_str()) {
                    continue; // a second parent or a cycle: list the frame once
                }
                if let Some(grand) = children.get(edge.child.as_str()) {
                    stack.extend(grand.iter().rev().map(|e| (depth + 1, *e)));
                }
            }
        }
        if let Some(chain) = &self.chain {
            write_chain(f, chain)?;
        }
        if !self.sensors.is_empty() {
            writeln!(
                f,
                "sensor messages against the tree (would tf2 transform them):"
            )?;
            for sensor in &self.sensors {
                write_sensor(f, sensor)?;
            }
        }
        if self.findings.is_empty() {
            writeln!(f, "no findings")?;
        } else {
            writeln!(f, "{} finding(s), most severe first:", self.findings.len())?;
            for finding in &self.findings {
                f.write_str("  ")?;
                finding.write_relative(f, b.first_log_time_ns)?;
                writeln!(f)?;
            }
        }
        Ok(())
    }
}

/// One finding of a fleet report, with the bag it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetFinding {
    /// The bag's path.
    pub bag: String,
    /// The finding.
    #[serde(flatten)]
    pub finding: BagFinding,
}

/// A bag that could not be read, in a fleet report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetError {
    /// The bag's path.
    pub bag: String,
    /// Why it could not be read.
    pub error: String,
}

/// The audit of many bags: each bag's own report, the bags that could not be read, and
/// every finding with its bag, most severe first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetReport {
    /// Each readable bag's report, in the order given.
    pub bags: Vec<BagReport>,
    /// Bags that could not be read.
    pub errors: Vec<FleetError>,
    /// Every finding of every bag, most severe first.
    pub findings: Vec<FleetFinding>,
}

impl FleetReport {
    /// Combines the audits of many bags, in the order given: each readable bag's report,
    /// each unreadable bag with why, and every finding with its bag, most severe first
    /// (then by bag, then by first log time). The one combining of the crate: [`super::audit_bags`]
    /// uses it on the bags it audited, and a distributed audit (the Python package's
    /// fleet) on reports its workers sent back.
    pub fn from_results(
        results: impl IntoIterator<Item = (String, Result<BagReport, String>)>,
    ) -> FleetReport {
        let mut fleet = FleetReport {
            bags: Vec::new(),
            errors: Vec::new(),
            findings: Vec::new(),
        };
        for (bag, result) in results {
            match result {
                Ok(report) => {
                    fleet
                        .findings
                        .extend(report.findings.iter().map(|f| FleetFinding {
                            bag: bag.clone(),
                            finding: f.clone(),
                        }));
                    fleet.bags.push(report);
                }
                Err(error) => fleet.errors.push(FleetError { bag, error }),
            }
        }
        // Stable: findings of one bag keep their report's order where these tie.
        fleet.findings.sort_by(|a, b| {
            b.finding
                .severity
                .cmp(&a.finding.severity)
                .then(a.bag.cmp(&b.bag))
                .then(
                    a.finding
                        .first_log_time_ns
                        .cmp(&b.finding.first_log_time_ns),
                )
        });
        fleet
    }
}

impl fmt::Display for FleetReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for bag in &self.bags {
            writeln!(f, "{bag}")?;
        }
        for error in &self.errors {
            writeln!(f, "unreadable: {}: {}", error.bag, error.error)?;
        }
        writeln!(
            f,
            "fleet: {} bag(s) read, {} unreadable, {} finding(s):",
            self.bags.len(),
            self.errors.len(),
            self.findings.len()
        )?;
        for finding in &self.findings {
            writeln!(f, "  {}: {}", finding.bag, finding.finding)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::{BagOptions, audit_bag, audit_bags, expand_bag_paths};

    /// The combined report built from reports sent as JSON (a distributed audit's
    /// workers) is the one `audit_bags` builds from the reports themselves: every field of
    /// every check's report survives the round trip, unreadable bags included.
    #[test]
    fn from_results_on_reports_read_back_from_json_is_audit_bags() {
        let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bags");
        let paths = expand_bag_paths(&folder).expect("the test bags");
        let options = BagOptions::default();
        let direct = audit_bags(&paths, &options);
        assert!(!direct.errors.is_empty(), "the folder has unreadable bags");
        let sent: Vec<(String, Result<BagReport, String>)> = paths
            .iter()
            .map(|p| {
                let result = audit_bag(p, &options)
                    .map(|report| {
                        let text = serde_json::to_string(&report).expect("serialise");
                        serde_json::from_str::<BagReport>(&text).expect("read back")
                    })
                    .map_err(|e| e.to_string());
                (p.display().to_string(), result)
            })
            .collect();
        let rebuilt = FleetReport::from_results(sent);
        assert_eq!(
            serde_json::to_value(&rebuilt).expect("json"),
            serde_json::to_value(&direct).expect("json")
        );
        assert!(
            rebuilt.findings.len() > 20,
            "every fault bag's findings are there"
        );
    }

    #[test]
    fn every_check_name_reads_back_as_its_check() {
        let finding_of = |name: &str| {
            format!(
                r#"{{"check":"{name}","severity":"warn","parent":"a","child":"b","count":1,"first_log_time_ns":0,"last_log_time_ns":0,"message":""}}"#
            )
        };
        for name in [
            "stall",
            "determinant",
            "clock_domain",
            "sensor_late",
            "unit_plausibility",
        ] {
            let finding: BagFinding = serde_json::from_str(&finding_of(name)).expect(name);
            assert_eq!(finding.check.name(), name);
        }
        assert!(serde_json::from_str::<BagFinding>(&finding_of("no_such_check")).is_err());
    }
}
