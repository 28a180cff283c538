//! `frame-audit replay REC`: the exact case of an evidence record (JSON, or a recording
//! that carries the evidence rows) re-run on this machine, with the recorded tolerances or
//! others, into a new recording (`--rrd OUT`); the replay is compared with the record.

use std::path::{Path, PathBuf};

use frame_audit::evidence::{Difference, EvidenceRecord};
use frame_audit::record::Recorder;
use frame_audit::replay::{self, Replayed, Skipped};
use serde::Serialize;

use super::evidence_file;
use crate::answer::to_json;
use crate::output::{Outcome, Output, Status};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
REC is an evidence record (.json, written with --evidence PATH or the recorder's \
evidence_json option) or a recording (.rrd) that carries the evidence rows. Each recorded \
tree lookup is rebuilt from its exact edges (f64 samples at their stamps, units, static \
flags, authorities, the nominal edges its residual was measured against) and re-run with \
its checks, and so are the caller's own compositions, chains (against their reference \
chain), checks and known-point checks; failed lookups, refused inserts and findings the \
program logged itself are listed as not replayed, with the reason. --rrd OUT writes the replay as a new recording; --evidence PATH its evidence.

Lookups are numbered #1, #2, ... by their place in the record, as `inspect` and `compare` \
number them.

--tolerances FILE (YAML or JSON) replaces the tolerances it names, e.g. \
`robot_extent_m: 1000.0`; the others keep the recorded values.

Exit status: 0 when the replay reproduces the record (same outputs and findings), 1 when \
it differs (other tolerances, another build) or nothing could be replayed, 2 on bad input, \
including an incomplete record (a truncated or damaged recording: what was read is still \
replayed and compared).")]
pub struct Args {
    /// The evidence record (.json) or recording (.rrd) to replay.
    record: PathBuf,
    /// Tolerances to replay with instead of the recorded ones (YAML or JSON; only the
    /// fields given change).
    #[arg(long, value_name = "FILE")]
    tolerances: Option<PathBuf>,
}

#[derive(Serialize)]
struct Answer<'a> {
    ok: bool,
    record: String,
    replayed: usize,
    skipped: Vec<SkippedAnswer<'a>>,
    reproduced: bool,
    incomplete: &'a [String],
    recording: Option<String>,
    /// The comparison's differences, each `lookup` the record's lookup number.
    differences: Vec<serde_json::Value>,
    /// The record's perturbation test run again, when it holds one.
    #[serde(skip_serializing_if = "Option::is_none")]
    perturbation: Option<serde_json::Value>,
}

#[derive(Serialize)]
struct SkippedAnswer<'a> {
    /// Its number in the record (#1 is the first lookup).
    lookup: usize,
    seq: i64,
    kind: &'a str,
    reason: &'a str,
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        let file = evidence_file::read(&self.record)?;
        let record = file.record;
        let tolerances = match &self.tolerances {
            Some(path) => Some(frame_audit::check::read_tolerances(
                path,
                &record.configuration.tolerances,
            )?),
            None => None,
        };
        let mut options = replay::recorder_options(&record, tolerances.as_ref());
        options.evidence_json = out.evidence.clone();
        let recorder = match &out.rrd {
            Some(path) => Recorder::to_file(path, options)?,
            None if out.evidence.is_some() => Recorder::in_memory(options)?.0,
            None => Recorder::disabled_with(options),
        };
        let replayed = replay::replay(&record, &recorder)?;
        drop(recorder);
        // Nothing replayed reproduces nothing, however equal the empty lists are.
        let perturbation_reproduced = replayed.perturbation.as_ref().is_none_or(|p| p.same_bits);
        let reproduced = replayed.comparison.is_equal()
            && (!replayed.record.lookups.is_empty() || replayed.perturbation.is_some())
            && perturbation_reproduced;
        if out.json {
            println!(
                "{}",
                to_json(&Answer {
                    ok: true,
                    record: self.record.display().to_string(),
                    replayed: replayed.record.lookups.len(),
                    skipped: replayed
                        .skipped
                        .iter()
                        .map(|s| SkippedAnswer {
                            lookup: s.number,
                            seq: s.seq,
                            kind: &s.kind,
                            reason: &s.reason,
                        })
                        .collect(),
                    reproduced,
                    incomplete: &file.incomplete,
                    recording: out.rrd.as_ref().map(|p| p.display().to_string()),
                    differences: replayed
                        .comparison
                        .differences
                        .iter()
                        .map(|d| numbered(d, &replayed))
                        .collect(),
                    perturbation: replayed.perturbation.as_ref().map(|p| {
                        serde_json::json!({
                            "seed": p.seed,
                            "samples": p.samples,
                            "reproduced": p.same_bits,
                            "error": p.outcome.as_ref().err().map(ToString::to_string),
                        })
                    }),
                })
            );
        } else {
            print_text(out, &self.record, &replayed.record, &replayed.skipped);
            if replayed.record.lookups.is_empty() {
                println!(
                    "{}",
                    out.bold("nothing replayed: the record holds nothing to replay")
                );
            } else {
                print_differences(out, reproduced, &replayed);
            }
            if let Some(p) = &replayed.perturbation {
                let what = format!("perturbation test (seed {}, {} samples)", p.seed, p.samples);
                match (&p.outcome, p.same_bits) {
                    (Ok(_), true) => println!("{what}: reproduced bit for bit"),
                    (Ok(_), false) => println!(
                        "{}",
                        out.bold(&format!(
                            "{what}: the replay's numbers differ from the record's"
                        ))
                    ),
                    (Err(e), _) => println!("{}", out.bold(&format!("{what}: not replayed: {e}"))),
                }
            }
            if let Some(path) = &out.rrd {
                println!("recording: {}", path.display());
            }
        }
        for why in &file.incomplete {
            eprintln!("warning: {why}; replayed what was read");
        }
        Ok(if !file.incomplete.is_empty() {
            Status::Unreadable
        } else if reproduced {
            Status::Clean
        } else {
            Status::Findings
        })
    }
}

fn print_text(out: &Output, path: &Path, replayed: &EvidenceRecord, skipped: &[Skipped]) {
    let findings: usize = replayed.lookups.iter().map(|l| l.failures.len()).sum();
    println!(
        "{}: replayed {} lookups ({findings} findings)",
        path.display(),
        replayed.lookups.len()
    );
    if !skipped.is_empty() {
        println!("not replayed: {}", skipped.len());
        for s in skipped.iter().take(10) {
            println!("  lookup #{} ({}): {}", s.number, s.kind, s.reason);
        }
        if skipped.len() > 10 {
            println!("  ... and {} more", skipped.len() - 10);
        }
    }
    let _ = out;
}

/// The lookup a difference is about: its number among the replayed lookups, from 1.
fn compared_lookup(difference: &Difference) -> Option<usize> {
    match difference {
        Difference::Inputs { lookup, .. }
        | Difference::Outputs { lookup, .. }
        | Difference::Findings { lookup, .. } => Some(*lookup),
        _ => None,
    }
}

/// `difference` as JSON with its `lookup` the original record's lookup number (the
/// comparison numbers the replayed lookups, which skip some, from 1). `right_lookup`, the
/// replay's own number, is left out: the original's number names the lookup.
fn numbered(difference: &Difference, replayed: &Replayed) -> serde_json::Value {
    let mut value = serde_json::to_value(difference).unwrap_or(serde_json::Value::Null);
    let Some(object) = value.as_object_mut() else {
        return value;
    };
    if let Difference::Unpaired {
        left_only,
        right_only,
    } = difference
    {
        // The replay's k-th lookup replays the original's `number_of(k)` too.
        let original = |v: &[usize]| -> Vec<Option<usize>> {
            v.iter().map(|&k| replayed.number_of(k)).collect()
        };
        object.insert(
            "left_only".to_owned(),
            serde_json::json!(original(left_only)),
        );
        object.insert(
            "right_only".to_owned(),
            serde_json::json!(original(right_only)),
        );
    }
    if let Some(number) = compared_lookup(difference).and_then(|i| replayed.number_of(i)) {
        object.insert("lookup".to_owned(), number.into());
        object.remove("right_lookup");
    }
    value
}

fn print_differences(out: &Output, reproduced: bool, replayed: &Replayed) {
    let differences = &replayed.comparison.differences;
    if reproduced {
        println!(
            "{}",
            out.bold("reproduced: the same outputs and findings as recorded")
        );
        return;
    }
    println!("{}", out.bold("the replay differs from the record:"));
    for difference in differences.iter().take(20) {
        match difference {
            Difference::Configuration => println!("  configuration: other tolerances"),
            Difference::Findings {
                lookup,
                only_left,
                only_right,
                ..
            } => {
                let names = |v: &[(String, String, String)]| {
                    v.iter()
                        .map(|(check, parent, child)| format!("{check} {parent} -> {child}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let lookup = replayed.number_of(*lookup).unwrap_or_default();
                if !only_left.is_empty() {
                    println!("  lookup #{lookup}: no longer found: {}", names(only_left));
                }
                if !only_right.is_empty() {
                    println!("  lookup #{lookup}: newly found: {}", names(only_right));
                }
            }
            other => println!("  {}", numbered(other, replayed)),
        }
    }
    if differences.len() > 20 {
        println!("  ... and {} more", differences.len() - 20);
    }
}
