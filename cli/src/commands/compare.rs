//! `frame-audit compare A B`: were two runs made on the same inputs and configuration, and
//! how do their outputs and findings differ (`EvidenceRecord::compare`). Each side is an
//! evidence JSON file or a recording (.rrd) that carries the evidence rows.

use std::collections::BTreeSet;
use std::path::PathBuf;

use frame_audit::evidence::{Comparison, Difference, EvidenceRecord};
use serde::Serialize;

use super::evidence_file;
use crate::answer::to_json;
use crate::output::{Outcome, Output, Status};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
A and B are each an evidence record (.json, as written with the recorder's evidence_json \
option) or a recording (.rrd) made by a frame-audit that writes the evidence rows. \
Differences are grouped by kind (configuration, lookup count, inputs, outputs, findings), \
one line each with the lookups concerned.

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
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        if out.rrd.is_some() || out.spawn {
            return Err(anyhow::anyhow!(
                "--rrd and --spawn record what a command computes; this one writes no recording"
            )
            .into());
        }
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

/// `#a .. #b (n lookups)` for lookup indices.
fn span(indices: &[usize]) -> String {
    match (indices.first(), indices.last()) {
        (Some(a), Some(b)) if a == b => format!("lookup #{a}"),
        (Some(a), Some(b)) => format!("{} lookups, #{a} .. #{b}", indices.len()),
        _ => String::new(),
    }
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
            Difference::Inputs { lookup } => inputs.push(*lookup),
            Difference::Outputs {
                lookup,
                probe_distance_m,
            } => {
                outputs.push(*lookup);
                if let Some(d) = probe_distance_m {
                    largest_m = Some(largest_m.map_or(*d, |m: f64| m.max(*d)));
                }
            }
            Difference::Findings {
                lookup,
                only_left: l,
                only_right: r,
            } => {
                findings.push(*lookup);
                only_left.extend(l.iter().cloned());
                only_right.extend(r.iter().cloned());
            }
            other => println!("  {other:?}"),
        }
    }
    if !inputs.is_empty() {
        println!("  inputs (query or edges): {}", span(&inputs));
    }
    if !outputs.is_empty() {
        let distance = largest_m
            .map(|m| format!("; the probe point up to {m:.6} m apart"))
            .unwrap_or_default();
        println!("  outputs: {}{distance}", span(&outputs));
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
