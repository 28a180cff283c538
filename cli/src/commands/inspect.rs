//! `frame-audit inspect REC.rrd`: what a recording holds, for a person in a terminal or a
//! program (`--json`), from `frame_audit::inspect`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use frame_audit::check::Severity;
use frame_audit::inspect::{
    self, DiagnosisRow, DiffRow, FailingLookup, FaultBasis, InspectError, LoggedFinding,
    RecordingKind, Report,
};
use serde::Serialize;

use crate::answer::{error_json, to_json};
use crate::output::{Outcome, Output, Status};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Prints the frames and edges the recording holds, the number of lookups, the findings \
grouped by check and edge (a count and the first and last time, never one line per \
repeat) and, for the failing lookups, the first hop where the residual appears. Every \
command's recording reads back: a bag audit's (`bag --rrd`) shows the bag's edges and \
the audit's findings with their log times, a diagnosis (`diagnose --rrd`) the edge and \
the mistake it names and the ranked hypotheses, a diff (`diff --rrd`) its two sides and \
its difference lines. Lookups are numbered #1, #2, ... by \
their place in the recording's evidence record, as `replay` and `compare` number them.

Exit status: 0 when the recording holds no warning or error, 1 when it does (a diagnosis \
counts, and a diff's recording exits as `diff` did: 1 when a difference is a warning or an \
error), 2 when the \
file cannot be used: not a Rerun recording, a recording another program made, unreadable, \
truncated or damaged. A truncated file (or one with damaged messages) still gets the \
summary of what could be read (stdout, with `truncation` or `skipped_messages` set in the \
JSON) and a warning on stderr, but exits 2: the report is incomplete, so it must not pass \
as clean.")]
pub struct Args {
    /// The recording (.rrd) to read.
    recording: PathBuf,
}

/// The `--json` document: the library's report, with the file.
#[derive(Serialize)]
struct Answer<'a> {
    ok: bool,
    file: String,
    #[serde(flatten)]
    report: &'a Report,
    /// A `perturb --rrd` recording's perturbation test, as `perturb --json` prints it.
    #[serde(skip_serializing_if = "Option::is_none")]
    perturbation: Option<serde_json::Value>,
}

fn error_kind(error: &InspectError) -> &'static str {
    match error {
        InspectError::NotRrd { .. } => "not_rrd",
        InspectError::NotFrameAudit { .. } => "not_frame_audit",
        InspectError::Truncated { .. } => "truncated",
        _ => "unreadable",
    }
}

/// Reads a recording with the panic message silenced: the library turns a panic of
/// Rerun's Arrow decoder on a damaged message into a skipped message (and says so), and
/// the default hook's "thread panicked" line would read as a crash of this command.
pub fn read_recording_quietly(path: &std::path::Path) -> Result<inspect::Recording, InspectError> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let recording = inspect::read_recording(path);
    std::panic::set_hook(hook);
    recording
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let recording = match read_recording_quietly(&self.recording) {
            Ok(recording) => recording,
            Err(error) => {
                if out.json {
                    println!("{}", error_json(error_kind(&error), &error.to_string()));
                }
                eprintln!("error: {error}");
                return Ok(Status::Unreadable);
            }
        };
        let report = recording.report();
        let file = self.recording.display().to_string();
        // Only a recorder's recording with an evidence record can hold one; any other
        // answer here means there is none to show.
        let perturbation = recording
            .evidence_record(&self.recording)
            .ok()
            .and_then(|record| record.perturbation);
        if out.json {
            let answer = Answer {
                ok: true,
                file: file.clone(),
                report: &report,
                perturbation: perturbation.as_ref().map(super::perturb::json_of),
            };
            println!("{}", to_json(&answer));
        } else {
            print_text(out, &file, &report);
            if let Some(perturbation) = &perturbation {
                println!(
                    "perturbation test (seed {}, {} samples):",
                    perturbation.monte_carlo.seed, perturbation.monte_carlo.samples
                );
                print!("{}", super::perturb::text_of(perturbation, out));
            }
        }
        if let Some(truncation) = &report.truncation {
            eprintln!(
                "warning: {file} is truncated: {} ({} of {} bytes read); the summary covers \
                 only what was read",
                truncation.reason, truncation.read_bytes, truncation.total_bytes
            );
            return Ok(Status::Unreadable);
        }
        if report.skipped_messages > 0 {
            eprintln!(
                "warning: {file}: {} damaged messages could not be decoded and were skipped \
                 (the first: {}); the summary covers the rest",
                report.skipped_messages,
                recording
                    .first_skip_reason
                    .as_deref()
                    .unwrap_or("no reason given")
            );
            return Ok(Status::Unreadable);
        }
        Ok(if report.has_problems() {
            Status::Findings
        } else {
            Status::Clean
        })
    }
}

fn seconds(ns: i64) -> String {
    format!("{:.6} s", ns as f64 * 1e-9)
}

fn severity(name: &str) -> Severity {
    match name {
        "error" => Severity::Error,
        "warn" => Severity::Warn,
        _ => Severity::Info,
    }
}

fn print_text(out: &Output, file: &str, report: &Report) {
    println!("{} ({} bytes)", out.bold(file), report.total_bytes);
    if let Some(t) = &report.truncation {
        println!(
            "TRUNCATED: {} ({} of {} bytes read); what follows is what was read",
            t.reason, t.read_bytes, t.total_bytes
        );
    }
    if let Some(diff) = &report.diff {
        print_diff(out, diff);
        return;
    }
    println!(
        "frames ({}): {}",
        report.frames.len(),
        report.frames.join(", ")
    );
    println!("edges ({}):", report.edges.len());
    for e in &report.edges {
        let stamps = match (e.first_stamp_ns, e.last_stamp_ns) {
            (Some(a), Some(b)) if a != b => format!("stamps {} .. {}", seconds(a), seconds(b)),
            (Some(a), _) => format!("stamp {}", seconds(a)),
            _ => String::new(),
        };
        // A bag audit looks nothing up: its edges have samples, not hops.
        let uses = if report.kind == RecordingKind::BagAudit {
            format!("samples {}", e.inserts)
        } else {
            format!("inserts {}, used in {} hops", e.inserts, e.hop_uses)
        };
        println!(
            "  {} -> {}  [{}] {} {}  {uses}  {stamps}",
            e.parent,
            e.child,
            e.unit.as_deref().unwrap_or("?"),
            e.kind.as_deref().unwrap_or("?"),
            e.authority
                .as_deref()
                .map(|a| format!("from {a}"))
                .unwrap_or_default(),
        );
    }
    if report.kind == RecordingKind::BagAudit {
        print_bag_findings(out, &report.bag_findings);
        return;
    }
    println!("lookups: {} (tree calls: {})", report.lookups, report.calls);
    if let Some(diagnosis) = &report.diagnosis {
        print_diagnosis(out, diagnosis);
    }
    print_program_lines(out, &report.program_lines);
    println!(
        "findings: {} rows in {} groups (by check and edge)",
        report.finding_rows,
        report.findings.len()
    );
    if !report.findings.is_empty() {
        println!(
            "  {:<8} {:<22} {:<40} {:>6} {:>7}  first (lookup, stamp)  last (lookup, stamp)",
            "severity", "check", "edge", "count", "lookups"
        );
    }
    for g in &report.findings {
        println!(
            "  {} {:<22} {:<40} {:>6} {:>7}  #{} at {}  #{} at {}",
            out.severity(severity(&g.severity), &format!("{:<8}", g.severity)),
            g.check,
            g.order,
            g.count,
            g.lookups,
            g.first.lookup,
            seconds(g.first.stamp_ns),
            g.last.lookup,
            seconds(g.last.stamp_ns)
        );
        println!("           first: {}", g.message);
    }
    print_failing(out, report);
    if report.evidence_rows > 0 {
        println!("evidence rows: {}", report.evidence_rows);
    }
}

/// A bag audit's findings as the audit grouped them: one line each, with the count and the
/// first and last log time.
fn print_bag_findings(out: &Output, findings: &[LoggedFinding]) {
    println!(
        "a bag audit's recording: no lookups; findings: {} (by check and edge)",
        findings.len()
    );
    for f in findings {
        let times = match (f.first_log_time_ns, f.last_log_time_ns) {
            (Some(a), Some(b)) if a != b => format!("log time {} .. {}", seconds(a), seconds(b)),
            (Some(a), _) => format!("log time {}", seconds(a)),
            _ => String::new(),
        };
        println!(
            "  {} {:<26} {:<40} x{:<5} {times}",
            out.severity(severity(&f.severity), &format!("{:<8}", f.severity)),
            f.check,
            f.edge(),
            f.count,
        );
        println!("           {}", f.message);
    }
}

/// A diff's recording: its two sides and its difference lines, most consequential first.
fn print_diff(out: &Output, diff: &DiffRow) {
    println!(
        "a diff's recording: {} ({}) -> {} ({})",
        diff.left.path, diff.left.kind, diff.right.path, diff.right.kind
    );
    if diff.differences.is_empty() {
        println!("differences: none (equal within the tolerances)");
        return;
    }
    println!("differences: {}", diff.differences.len());
    for d in &diff.differences {
        println!(
            "  {} {}: {}",
            out.severity(severity(&d.severity), &format!("{:<8}", d.severity)),
            out.bold(&d.kind),
            d.message
        );
    }
}

/// The program's own warnings and errors (a command's findings about its input file);
/// its info lines are in the recording for the viewer.
fn print_program_lines(out: &Output, lines: &[frame_audit::inspect::ProgramLine]) {
    let problems: Vec<_> = lines.iter().filter(|l| l.is_problem()).collect();
    if problems.is_empty() {
        return;
    }
    println!("the program's own findings: {}", problems.len());
    for line in problems {
        println!(
            "  {} {}",
            out.severity(severity(&line.severity), &format!("{:<8}", line.severity)),
            line.text
        );
    }
}

/// The diagnosis: its line, the edge and mistake it names, and the ranked hypotheses.
fn print_diagnosis(out: &Output, diagnosis: &DiagnosisRow) {
    println!(
        "diagnosis: {} {}",
        out.severity(severity(&diagnosis.severity), &diagnosis.severity),
        diagnosis.line
    );
    if let Some(named) = diagnosis.named() {
        println!(
            "  the edge: {} -> {}, the mistake: {}",
            named.parent, named.child, named.mistake
        );
    }
    for h in &diagnosis.hypotheses {
        println!("  {}. {}", h.rank, h.headline());
    }
}

/// Failing lookups that fail the same way are one line: the query, the faulty hop, the
/// checks, and the first and last lookup.
fn print_failing(out: &Output, report: &Report) {
    println!("failing lookups: {}", report.failing_lookups.len());
    let mut groups: BTreeMap<String, Vec<&FailingLookup>> = BTreeMap::new();
    for failing in &report.failing_lookups {
        let hop = match &failing.faulty_hop {
            Some(h) => format!(
                "first faulty hop {}: {} -> {} ({})",
                h.hop, h.parent, h.child, h.order
            ),
            None => "no faulty hop found".to_owned(),
        };
        let key = format!(
            "{} <- {}: {hop}; {}",
            failing.target,
            failing.source,
            if failing.checks.is_empty() {
                failing.error.clone().unwrap_or_default()
            } else {
                failing.checks.join(", ")
            }
        );
        groups.entry(key).or_default().push(failing);
    }
    let mut groups: Vec<(String, Vec<&FailingLookup>)> = groups.into_iter().collect();
    groups.sort_by_key(|(_, lookups)| lookups.first().map(|l| l.lookup));
    for (line, lookups) in groups {
        let (Some(first), Some(last)) = (lookups.first(), lookups.last()) else {
            continue;
        };
        let worst = lookups
            .iter()
            .map(|l| severity(&l.worst))
            .max()
            .unwrap_or(Severity::Error);
        println!(
            "  {} {} lookups (#{} at {} .. #{} at {}) {line}",
            out.severity(worst, &format!("{worst}")),
            lookups.len(),
            first.lookup,
            seconds(first.query_ns),
            last.lookup,
            seconds(last.query_ns)
        );
        if let Some(h) = &first.faulty_hop {
            let residual = |r: Option<f64>| r.map_or("-".to_owned(), |r| format!("{r:.6} m"));
            let basis = match h.basis {
                FaultBasis::Recorded => "as the recorder judged it",
                FaultBasis::Residual => "the first hop whose residual exceeds the tolerance",
                FaultBasis::Finding => "no reference: the first hop a finding names",
                _ => "",
            };
            println!(
                "      at lookup #{}: residual {} before the hop, {} after ({basis})",
                first.lookup,
                residual(h.residual_before_m),
                residual(h.residual_m),
            );
        }
    }
}
