//! `frame-audit compare A B`: were two runs made on the same inputs and configuration, and
//! how do their outputs and findings differ (`EvidenceRecord::compare`). Each side is an
//! evidence JSON file or a recording (.rrd) that carries the evidence rows.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use frame_audit::evidence::{
    Comparison, Difference, EdgeChange, EdgeSide, EvidenceRecord, LookupEvidence, LookupPair,
    QueryTime,
};
use serde::Serialize;

use super::evidence_file;
use crate::answer::to_json;
use crate::output::{Outcome, Output, Status};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
A and B are each an evidence record (.json, as written with the recorder's evidence_json \
option) or a recording (.rrd) made by a frame-audit that writes the evidence rows. \
Lookups are paired by what they asked (kind, target, source, time), not by position, and \
named by their numbers: a lookup's 1-based position in its record, in recorded order (#1 is \
the first), as `inspect` and `replay` number them. Differences are grouped by kind \
(configuration, lookups on one side only, inputs, outputs, findings), with the lookups \
concerned and the edges whose values differ.

Exit status: 0 when the two records are equal, 1 when they differ, 2 on bad input (a \
file that cannot be read or is not evidence, or a record that is incomplete: a truncated \
or damaged recording, evidence rows that do not resolve; the comparison of what was read \
is still printed).")]
pub struct Args {
    /// The first record (.json or .rrd).
    left: PathBuf,
    /// The second record (.json or .rrd).
    right: PathBuf,
}

#[derive(Serialize)]
struct Answer<'a> {
    ok: bool,
    left: String,
    right: String,
    left_lookups: usize,
    right_lookups: usize,
    equal: bool,
    same_inputs_and_configuration: bool,
    incomplete: Vec<String>,
    differences: &'a [Difference],
    /// The lookups paired by query (target, source, time, kind), by their numbers.
    pairs: &'a [LookupPair],
    /// Numbers of the left record's lookups the right one never asked.
    left_only: &'a [usize],
    /// Numbers of the right record's lookups the left one never asked.
    right_only: &'a [usize],
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let left = evidence_file::read(&self.left)?;
        let right = evidence_file::read(&self.right)?;
        let comparison = left.record.compare(&right.record);
        let incomplete: Vec<String> = [&left, &right]
            .iter()
            .flat_map(|s| s.incomplete.iter().cloned())
            .collect();
        let (left_name, right_name) = (
            self.left.display().to_string(),
            self.right.display().to_string(),
        );
        if out.json {
            println!(
                "{}",
                to_json(&Answer {
                    ok: true,
                    left: left_name,
                    right: right_name,
                    left_lookups: left.record.lookups.len(),
                    right_lookups: right.record.lookups.len(),
                    equal: comparison.is_equal(),
                    same_inputs_and_configuration: comparison.same_inputs_and_configuration(),
                    incomplete: incomplete.clone(),
                    differences: &comparison.differences,
                    pairs: &comparison.pairs,
                    left_only: &comparison.left_only,
                    right_only: &comparison.right_only,
                })
            );
        } else {
            print_text(
                out,
                (&left_name, &left.record),
                (&right_name, &right.record),
                &comparison,
            );
        }
        for why in &incomplete {
            eprintln!("warning: {why}; compared what was read");
        }
        Ok(if !incomplete.is_empty() {
            Status::Unreadable
        } else if comparison.is_equal() {
            Status::Clean
        } else {
            Status::Findings
        })
    }
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// How many lookup lines each kind of difference prints before it summarises.
const SHOWN_PER_KIND: usize = 3;

/// `lookup #a` or `n lookups, #a .. #b` for lookup numbers.
fn span(numbers: &[usize]) -> String {
    match (numbers.first(), numbers.last()) {
        (Some(a), Some(_)) if numbers.len() == 1 => format!("lookup #{a}"),
        (Some(a), Some(b)) => format!("{} lookups, #{a} .. #{b}", numbers.len()),
        _ => String::new(),
    }
}

/// `odom <- camera_link at 1.500000000 s (lookup)`.
fn query_text(lookup: &LookupEvidence) -> String {
    let q = &lookup.query;
    let time = match q.time {
        QueryTime::Latest => "latest".to_owned(),
        QueryTime::At(ns) => format!("{:.9} s", ns as f64 * 1e-9),
    };
    format!("{} <- {} at {time} ({})", q.target, q.source, q.kind)
}

/// `#3` when both sides number the lookup alike, `#3 (right #5)` when they do not.
fn pair_text(left: usize, right: usize) -> String {
    if left == right {
        format!("#{left}")
    } else {
        format!("#{left} (right #{right})")
    }
}

/// The edges that differ across a list of paired lookups, each once: its fields, the
/// largest distances between its two values, and in how many lookups it differs.
#[derive(Default)]
struct EdgeSummary {
    fields: BTreeSet<&'static str>,
    translation_m: Option<f64>,
    rotation_rad: Option<f64>,
    lookups: usize,
}

fn larger(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// `edge base_link -> camera_link differs in 30 lookups: parent_from_child, source (up to
/// 0.010000 m, 0.000 deg apart)`, one line per edge.
fn edge_lines(list: &[(usize, usize, &Vec<EdgeChange>)]) -> Vec<String> {
    let mut edges: BTreeMap<(&str, &str, &'static str), EdgeSummary> = BTreeMap::new();
    for (_, _, changes) in list {
        for e in changes.iter() {
            let side = match e.side {
                EdgeSide::Both => "both",
                EdgeSide::LeftOnly => "only in the left chain",
                EdgeSide::RightOnly => "only in the right chain",
            };
            let summary = edges
                .entry((e.parent.as_str(), e.child.as_str(), side))
                .or_default();
            summary.fields.extend(e.fields.iter().copied());
            summary.translation_m = larger(summary.translation_m, e.translation_apart_m);
            summary.rotation_rad = larger(summary.rotation_rad, e.rotation_apart_rad);
            summary.lookups += 1;
        }
    }
    edges
        .into_iter()
        .map(|((parent, child, side), e)| {
            let what = if side == "both" {
                let fields: Vec<&str> = e.fields.into_iter().collect();
                let apart = match (e.translation_m, e.rotation_rad) {
                    (Some(t), Some(r)) => {
                        format!(" (up to {t:.6} m, {:.3} deg apart)", r.to_degrees())
                    }
                    _ => String::new(),
                };
                format!("{}{apart}", fields.join(", "))
            } else {
                side.to_owned()
            };
            format!(
                "edge {parent} -> {child} differs in {}: {what}",
                if e.lookups == 1 {
                    "1 lookup".to_owned()
                } else {
                    format!("{} lookups", e.lookups)
                }
            )
        })
        .collect()
}

fn print_text(
    out: &Output,
    (left_name, left): (&str, &EvidenceRecord),
    (right_name, right): (&str, &EvidenceRecord),
    comparison: &Comparison,
) {
    println!(
        "left:  {left_name} ({} lookups, frame-audit {})",
        left.lookups.len(),
        left.frame_audit_version
    );
    println!(
        "right: {right_name} ({} lookups, frame-audit {})",
        right.lookups.len(),
        right.frame_audit_version
    );
    println!(
        "paired by query: {} lookups; only left: {}; only right: {}",
        comparison.pairs.len(),
        comparison.left_only.len(),
        comparison.right_only.len()
    );
    println!(
        "same inputs and configuration: {}",
        yes_no(comparison.same_inputs_and_configuration())
    );
    if comparison.is_equal() {
        println!(
            "{}",
            out.bold("equal: same inputs, configuration, outputs and findings")
        );
        return;
    }
    println!("{}", out.bold("the records differ:"));
    let mut inputs = Vec::new();
    let mut outputs = Vec::new();
    let mut largest_m: Option<f64> = None;
    let mut findings = Vec::new();
    let mut only_left = BTreeSet::new();
    let mut only_right = BTreeSet::new();
    for difference in &comparison.differences {
        match difference {
            Difference::Configuration => println!(
                "  configuration: tolerances, probe point, latency budget, reference or seed"
            ),
            Difference::LookupCount { left, right } => {
                println!("  lookup count: {left} on the left, {right} on the right")
            }
            Difference::Unpaired {
                left_only,
                right_only,
            } => {
                for (side, numbers, record) in
                    [("left", left_only, left), ("right", right_only, right)]
                {
                    if numbers.is_empty() {
                        continue;
                    }
                    println!("  only on the {side}: {}", span(numbers));
                    for n in numbers.iter().take(SHOWN_PER_KIND) {
                        if let Some(lookup) = record.lookups.get(n - 1) {
                            println!("    #{n}: {}", query_text(lookup));
                        }
                    }
                    if numbers.len() > SHOWN_PER_KIND {
                        println!("    ... and {} more", numbers.len() - SHOWN_PER_KIND);
                    }
                }
            }
            Difference::Inputs {
                lookup,
                right_lookup,
                edges,
            } => inputs.push((*lookup, *right_lookup, edges)),
            Difference::Outputs {
                lookup,
                right_lookup,
                probe_distance_m,
                edges,
            } => {
                outputs.push((*lookup, *right_lookup, edges));
                if let Some(d) = probe_distance_m {
                    largest_m = Some(largest_m.map_or(*d, |m: f64| m.max(*d)));
                }
            }
            Difference::Findings {
                lookup,
                only_left: l,
                only_right: r,
                ..
            } => {
                findings.push(*lookup);
                only_left.extend(l.iter().cloned());
                only_right.extend(r.iter().cloned());
            }
            other => println!("  {other:?}"),
        }
    }
    // The edges that differ, each once, then the lookups concerned (a few).
    let detail = |list: &[(usize, usize, &Vec<EdgeChange>)]| {
        for line in edge_lines(list) {
            println!("    {line}");
        }
        for (l, r, edges) in list.iter().take(SHOWN_PER_KIND) {
            let query = left.lookups.get(l - 1).map(query_text).unwrap_or_default();
            let why = if edges.is_empty() {
                ": the same edges, another answer (another frame-audit, or a damaged record?)"
            } else {
                ""
            };
            println!("    {} {query}{why}", pair_text(*l, *r));
        }
        if list.len() > SHOWN_PER_KIND {
            println!("    ... and {} more", list.len() - SHOWN_PER_KIND);
        }
    };
    if !inputs.is_empty() {
        let numbers: Vec<usize> = inputs.iter().map(|(l, _, _)| *l).collect();
        println!("  inputs (query or edges): {}", span(&numbers));
        detail(&inputs);
    }
    if !outputs.is_empty() {
        let numbers: Vec<usize> = outputs.iter().map(|(l, _, _)| *l).collect();
        let distance = largest_m
            .map(|m| format!("; the probe point up to {m:.6} m apart"))
            .unwrap_or_default();
        println!("  outputs: {}{distance}", span(&numbers));
        detail(&outputs);
    }
    if !findings.is_empty() {
        let names = |set: &BTreeSet<(String, String, String)>| {
            set.iter()
                .map(|(check, parent, child)| format!("{check} on {parent} -> {child}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!("  findings: {}", span(&findings));
        if !only_left.is_empty() {
            println!("    only left:  {}", names(&only_left));
        }
        if !only_right.is_empty() {
            println!("    only right: {}", names(&only_right));
        }
    }
}
