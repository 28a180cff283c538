//! `frame-audit check`: every check over every edge and every chain of the robot, findings
//! grouped by edge, the same check on many samples of one edge counted once.

use std::collections::HashMap;

use frame_audit::Transform;
use frame_audit::check::{self, CheckKind, Finding, Severity, Tolerances};
use frame_audit::spec::{self, EdgeEntry, FileFinding, TreeFile};
use serde::Serialize;
use serde_json::json;

use crate::input::{InputArgs, ToleranceArgs};
use crate::output::{Outcome, Output, Status};
use crate::recording;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum FailOn {
    /// Exit 1 on a warning or an error.
    Warn,
    /// Exit 1 on an error only.
    Error,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    judged: ToleranceArgs,
    /// The least severity that makes the exit status 1.
    #[arg(long, value_enum, default_value = "warn")]
    fail_on: FailOn,
}

/// What a finding is about.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum Subject {
    /// The file as a whole, or one frame of it.
    File { frame: Option<String> },
    /// One edge, `parent -> child`.
    Edge { parent: String, child: String },
    /// The chain `root_from_leaf`.
    Chain { target: String, source: String },
}

impl Subject {
    fn title(&self) -> String {
        match self {
            Subject::File { frame: None } => "file".to_owned(),
            Subject::File { frame: Some(frame) } => format!("frame {frame}"),
            Subject::Edge { parent, child } => format!("edge {parent} -> {child}"),
            Subject::Chain { target, source } => format!("chain {target}_from_{source}"),
        }
    }
}

/// One line of the report: a check on a subject, with how many samples it fired on.
#[derive(Debug, Clone, Serialize)]
struct Row {
    subject: Subject,
    check: String,
    severity: Severity,
    message: String,
    measured: f64,
    threshold: f64,
    /// How many samples (or chains) gave this finding; the message is the worst one's.
    count: usize,
}

#[derive(Default)]
struct Report {
    rows: Vec<Row>,
    // (subject, check, severity) -> index in rows
    index: HashMap<(Subject, String, Severity), usize>,
}

impl Report {
    fn add(
        &mut self,
        subject: Subject,
        check: &str,
        severity: Severity,
        message: String,
        measured: f64,
        threshold: f64,
    ) {
        let key = (subject.clone(), check.to_owned(), severity);
        match self.index.get(&key) {
            Some(&i) => {
                let row = &mut self.rows[i];
                row.count += 1;
                if measured > row.measured {
                    row.measured = measured;
                    row.message = message;
                }
            }
            None => {
                self.index.insert(key, self.rows.len());
                self.rows.push(Row {
                    subject,
                    check: check.to_owned(),
                    severity,
                    message,
                    measured,
                    threshold,
                    count: 1,
                });
            }
        }
    }

    fn finding(&mut self, subject: Subject, finding: &Finding) {
        self.add(
            subject,
            finding.check.name(),
            finding.severity,
            finding.message.clone(),
            finding.measured,
            finding.threshold,
        );
    }

    /// A finding `check` computes itself, outside the recorder and with no numbers: into
    /// the report and into the recording's findings panel, so that `inspect` of the
    /// recording sees what the report says.
    fn add_recorded(
        &mut self,
        recorder: &recording::Recorder,
        subject: Subject,
        check: &'static str,
        severity: Severity,
        message: String,
    ) {
        let (parent, child) = match &subject {
            Subject::File { frame } => (None, frame.clone()),
            Subject::Edge { parent, child } => (Some(parent.clone()), Some(child.clone())),
            Subject::Chain { target, source } => (Some(target.clone()), Some(source.clone())),
        };
        let finding = FileFinding {
            check,
            severity,
            parent,
            child,
            measured: 0.0,
            threshold: 0.0,
            message: message.clone(),
        };
        recording::file_findings(recorder, std::slice::from_ref(&finding));
        self.add(subject, check, severity, message, 0.0, 0.0);
    }

    fn file_finding(&mut self, finding: &FileFinding) {
        let subject = match (&finding.parent, &finding.child) {
            (Some(parent), Some(child)) => Subject::Edge {
                parent: parent.clone(),
                child: child.clone(),
            },
            (_, frame) => Subject::File {
                frame: frame.clone(),
            },
        };
        self.add(
            subject,
            finding.check,
            finding.severity,
            finding.message.clone(),
            finding.measured,
            finding.threshold,
        );
    }
}

fn edge_subject(edge: &EdgeEntry) -> Subject {
    Subject::Edge {
        parent: edge.parent.clone(),
        child: edge.child.clone(),
    }
}

/// The value `composed_from[0] * composed_from[1]` says the edge should have.
fn composed_value(edge: &EdgeEntry) -> Option<Result<Transform, frame_audit::TransformError>> {
    let [first, second] = edge.composed_from.as_ref()?;
    let matrix = |pose: &spec::PoseEntry| {
        pose.transform(
            &edge.parent,
            &edge.child,
            edge.unit,
            frame_audit::Stamp::ZERO,
            edge.is_static,
            None,
        )
        .map(|t| t.to_matrix4())
    };
    Some(matrix(first).and_then(|a| {
        let b = matrix(second)?;
        Transform::builder(edge.parent.as_str(), edge.child.as_str())
            .matrix4(&(a * b))
            .unit(edge.unit)
            .build()
    }))
}

/// The chains from each root to each leaf, as the file's edges in composition order.
fn leaf_chains(file: &TreeFile) -> Vec<Vec<&EdgeEntry>> {
    let parent_edge: HashMap<&str, &EdgeEntry> =
        file.edges.iter().map(|e| (e.child.as_str(), e)).collect();
    let is_parent = |frame: &str| file.edges.iter().any(|e| e.parent == frame);
    let mut chains = Vec::new();
    for leaf in file.edges.iter().filter(|e| !is_parent(&e.child)) {
        let mut chain = vec![leaf];
        let mut frame = leaf.parent.as_str();
        // The file has no cycle (it was validated), so this ends within edges.len() steps.
        for _ in 0..file.edges.len() {
            let Some(up) = parent_edge.get(frame) else {
                break;
            };
            chain.push(up);
            frame = up.parent.as_str();
        }
        chain.reverse();
        chains.push(chain);
    }
    chains
}

const CHAIN_CHECKS: [CheckKind; 5] = [
    CheckKind::MixedUnits,
    CheckKind::StampAge,
    CheckKind::StampFuture,
    CheckKind::StampSkew,
    CheckKind::ClockDomain,
];

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let tolerances = self.judged.tolerances()?;
        let loaded = self.input.load_lenient()?;
        let recorder = recording::open_judged(out, &loaded, &tolerances)?;
        let mut report = Report::default();
        // `recording::open` recorded the findings of reading the file; these are computed
        // here, so they go into the recording here.
        for finding in &loaded.findings {
            report.file_finding(finding);
        }
        let mut file_findings = spec::declared_convention_findings(&loaded.file, &tolerances);
        file_findings.extend(spec::degrees_as_radians_findings(
            &loaded.file,
            &loaded.name,
        ));
        recording::file_findings(&recorder, &file_findings);
        for finding in &file_findings {
            report.file_finding(finding);
        }
        for refused in &loaded.refused {
            let subject = match refused {
                spec::SpecError::Edge { parent, child, .. } => Subject::Edge {
                    parent: parent.clone(),
                    child: child.clone(),
                },
                spec::SpecError::Sample { index, .. } => loaded
                    .file
                    .edges
                    .get(*index)
                    .map_or(Subject::File { frame: None }, edge_subject),
                _ => Subject::File { frame: None },
            };
            report.add_recorded(
                &recorder,
                subject,
                "tree_insert",
                Severity::Error,
                refused.to_string(),
            );
        }
        let samples: usize = loaded.file.edges.iter().map(|e| e.samples.len()).sum();
        let bar = out.progress_bar(samples, "checking samples");
        for edge in &loaded.file.edges {
            let subject = edge_subject(edge);
            let nominal = composed_value(edge);
            if let Some(Err(e)) = &nominal {
                report.add_recorded(
                    &recorder,
                    subject.clone(),
                    "composed_from",
                    Severity::Error,
                    format!("composed_from cannot be composed: {e}"),
                );
            }
            for sample in &edge.samples {
                bar.inc(1);
                let transform = match edge.transform(sample) {
                    Ok(t) => t,
                    Err(e) => {
                        report.add_recorded(
                            &recorder,
                            subject.clone(),
                            "finite",
                            Severity::Error,
                            e.to_string(),
                        );
                        continue;
                    }
                };
                recording::check(&recorder, &transform);
                for finding in check::audit_edge(&transform, &tolerances) {
                    report.finding(subject.clone(), &finding);
                }
                if let Some(Ok(composed)) = &nominal
                    && let Ok(findings) = check::nominal(&transform, composed, &tolerances)
                {
                    let findings: Vec<_> = findings
                        .into_iter()
                        .map(|mut finding| {
                            finding.message = format!(
                                "{} (its composed_from product is the nominal value)",
                                finding.message
                            );
                            finding
                        })
                        .collect();
                    for finding in &findings {
                        report.finding(subject.clone(), finding);
                    }
                    // Computed here, not by the recorder: without this the findings panel
                    // would miss what the report says.
                    recording::findings(&recorder, &findings);
                }
            }
        }
        bar.finish_and_clear();
        for chain in leaf_chains(&loaded.file) {
            self.check_chain(&chain, &tolerances, &mut report, &recorder);
        }
        recording::finish(&recorder, out)?;
        let worst = report.rows.iter().map(|r| r.severity).max();
        let fails = match self.fail_on {
            FailOn::Warn => worst >= Some(Severity::Warn),
            FailOn::Error => worst >= Some(Severity::Error),
        };
        let status = if fails {
            Status::Findings
        } else {
            Status::Clean
        };
        let optical = check::optical_coverage(
            loaded
                .file
                .edges
                .iter()
                .map(|e| (e.parent.as_str(), e.child.as_str())),
        );
        print_report(out, &loaded.name, &report, &optical, status);
        Ok(status)
    }

    /// Mixed units and timestamps along one root-to-leaf chain, each edge at its newest
    /// sample, against the newest stamp of the chain.
    fn check_chain(
        &self,
        chain: &[&EdgeEntry],
        tolerances: &Tolerances,
        report: &mut Report,
        recorder: &recording::Recorder,
    ) {
        if chain.len() < 2 {
            return;
        }
        let transforms: Option<Vec<Transform>> = chain
            .iter()
            .map(|edge| {
                let newest = edge.samples.iter().max_by_key(|s| s.stamp)?;
                edge.transform(newest).ok()
            })
            .collect();
        let Some(transforms) = transforms else {
            return; // an edge that cannot be built is reported on its own
        };
        let query = chain
            .iter()
            .filter(|e| !e.is_static)
            .filter_map(|e| e.stamp_range())
            .map(|(_, newest)| newest)
            .max();
        let (Some(first), Some(last)) = (chain.first(), chain.last()) else {
            return;
        };
        let subject = Subject::Chain {
            target: first.parent.clone(),
            source: last.child.clone(),
        };
        recording::chain(recorder, &transforms, query);
        match check::audit_chain(&transforms, query, tolerances) {
            Ok(findings) => {
                for finding in findings.iter().filter(|f| CHAIN_CHECKS.contains(&f.check)) {
                    report.finding(subject.clone(), finding);
                }
            }
            Err(e) => {
                report.add_recorded(recorder, subject, "chain", Severity::Error, e.to_string())
            }
        }
        // The chain's latency budget: each edge's sample before its newest, to move the
        // aged edges on to the query time.
        if let Some(query) = query {
            let previous: Vec<Option<Transform>> = chain
                .iter()
                .map(|edge| {
                    let mut stamps: Vec<_> = edge.samples.iter().collect();
                    stamps.sort_by_key(|s| s.stamp);
                    let before = stamps.len().checked_sub(2).and_then(|i| stamps.get(i))?;
                    edge.transform(before).ok()
                })
                .collect();
            if let Ok(findings) = check::latency_budget(
                &transforms,
                &previous,
                query,
                check::LATENCY_PROBE_M,
                tolerances,
            ) {
                // Computed here, not by the recorder: the findings panel needs them too.
                recording::findings(recorder, &findings);
                for finding in &findings {
                    report.finding(
                        Subject::Chain {
                            target: first.parent.clone(),
                            source: last.child.clone(),
                        },
                        finding,
                    );
                }
            }
        }
    }
}

fn counts(report: &Report) -> [usize; 3] {
    let count = |s: Severity| report.rows.iter().filter(|r| r.severity == s).count();
    [
        count(Severity::Error),
        count(Severity::Warn),
        count(Severity::Info),
    ]
}

fn print_report(
    out: &Output,
    name: &str,
    report: &Report,
    optical: &check::OpticalCoverage,
    status: Status,
) {
    let [errors, warnings, infos] = counts(report);
    if out.json {
        let document = json!({
            "file": name,
            "ok": status == Status::Clean,
            "counts": {"error": errors, "warn": warnings, "info": infos},
            "findings": report.rows,
            "optical_frames": optical,
        });
        println!("{document}");
        return;
    }
    let mut order: Vec<&Subject> = Vec::new();
    for row in &report.rows {
        if !order.contains(&&row.subject) {
            order.push(&row.subject);
        }
    }
    for subject in order {
        println!("{}", out.bold(&subject.title()));
        for row in report.rows.iter().filter(|r| &r.subject == subject) {
            let times = if row.count > 1 {
                format!(" (x{}, worst shown)", row.count)
            } else {
                String::new()
            };
            println!(
                "  {} {:<20} {}{times}",
                out.severity(row.severity, &format!("{:<5}", row.severity.to_string())),
                row.check,
                row.message
            );
        }
    }
    print_optical(optical);
    println!(
        "{name}: {errors} error{}, {warnings} warning{}, {infos} info",
        if errors == 1 { "" } else { "s" },
        if warnings == 1 { "" } else { "s" }
    );
}

/// What the REP 103 optical check judged: a line when the tree has optical frames, and one
/// per frame it did not judge, with the reason.
fn print_optical(optical: &check::OpticalCoverage) {
    if optical.judged.is_empty() && optical.skipped.is_empty() {
        return;
    }
    println!(
        "optical frames: {} judged against the REP 103 optical rotation, {} not judged",
        optical.judged.len(),
        optical.skipped.len()
    );
    for skipped in &optical.skipped {
        println!(
            "  not judged ({}): {}",
            skipped.reason.name(),
            skipped.message
        );
    }
}
