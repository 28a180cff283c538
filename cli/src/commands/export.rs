//! `frame-audit export REC --tf2 case.py [--mcap case.mcap]`: the case of an evidence
//! record (JSON, or a recording that carries the evidence rows, read as `replay` reads
//! them) handed to ROS tf2 and SciPy as a self-contained Python script, and to `ros2 bag
//! play` as an MCAP bag.

use std::path::PathBuf;

use anyhow::Context as _;
use frame_audit::export::{self, Case};
use serde::Serialize;

use super::evidence_file;
use crate::answer::to_json;
use crate::output::{BadInput, Outcome, Output, Status};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
REC is an evidence record (.json, written with --evidence PATH) or a recording (.rrd) that \
carries the evidence rows, read as `replay` reads it. Every recorded tree lookup with an \
answer is exported with its exact edge samples; the caller's own compositions and checks, \
and lookups that failed, are listed as not exported.

--tf2 FILE writes a Python 3 script that loads the samples bit for bit into ROS tf2's \
BufferCore and into SciPy Rotation compositions, asks each lookup (time travel too) and \
prints one point and one direction vector from tf2, SciPy and frame-audit side by side; run \
it with `/usr/bin/python3 FILE` (Debian: apt-get install python3-tf2 python3-scipy): it \
exits 0 when the three agree to 1e-9 on every lookup, 1 otherwise, naming the lookup and \
the numbers.

--mcap FILE writes the same edges as /tf and /tf_static messages (tf2_msgs/msg/TFMessage, \
CDR) of a ROS 2 bag: `ros2 bag play FILE` with RViz or Foxglove replays the case, and \
`frame-audit bag FILE` reads it back.

Exit status: 0 when the files were written, 2 on bad input (not evidence, a recording \
without the evidence rows, a record with no lookup to export, a number that is not finite, \
a file that cannot be written; a truncated or damaged recording: what was read is still \
exported).")]
pub struct Args {
    /// The evidence record (.json) or recording (.rrd) to export.
    record: PathBuf,
    /// Where to write the tf2/SciPy case script (Python 3).
    #[arg(long, value_name = "FILE")]
    tf2: Option<PathBuf>,
    /// Where to write the case as a ROS 2 MCAP bag (/tf and /tf_static).
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
}

#[derive(Serialize)]
struct Answer {
    ok: bool,
    record: String,
    /// The lookups exported, by their number in the record.
    exported: Vec<usize>,
    not_exported: Vec<NotExportedAnswer>,
    tf2: Option<String>,
    mcap: Option<McapAnswer>,
    incomplete: Vec<String>,
}

#[derive(Serialize)]
struct NotExportedAnswer {
    lookup: usize,
    kind: String,
    reason: String,
}

#[derive(Serialize)]
struct McapAnswer {
    path: String,
    tf_messages: usize,
    tf_static_messages: usize,
    static_transforms: usize,
    log_time_range_ns: [u64; 2],
}

impl Args {
    pub fn run(self, out: &Output) -> Outcome {
        if self.tf2.is_none() && self.mcap.is_none() {
            return Err(BadInput(anyhow::anyhow!(
                "nothing to write: give --tf2 FILE (the tf2/SciPy script), --mcap FILE (the \
                 ROS 2 bag), or both"
            )));
        }
        let file = evidence_file::read(&self.record)?;
        let case = Case::of(&file.record)
            .with_context(|| format!("{}: nothing to export", self.record.display()))?;
        let origin = self.record.display().to_string();
        if let Some(path) = &self.tf2 {
            export::write_tf2_script(&case, &origin, path)?;
        }
        let mcap = match &self.mcap {
            Some(path) => Some((path, export::write_mcap(&case, path)?)),
            None => None,
        };
        if out.json {
            println!(
                "{}",
                to_json(&Answer {
                    ok: true,
                    record: origin,
                    exported: case.lookups.iter().map(|l| l.number).collect(),
                    not_exported: case
                        .not_exported
                        .iter()
                        .map(|n| NotExportedAnswer {
                            lookup: n.number,
                            kind: n.kind.clone(),
                            reason: n.reason.clone(),
                        })
                        .collect(),
                    tf2: self.tf2.as_ref().map(|p| p.display().to_string()),
                    mcap: mcap.as_ref().map(|(path, s)| McapAnswer {
                        path: path.display().to_string(),
                        tf_messages: s.tf_messages,
                        tf_static_messages: s.tf_static_messages,
                        static_transforms: s.static_transforms,
                        log_time_range_ns: [s.log_time_range_ns.0, s.log_time_range_ns.1],
                    }),
                    incomplete: file.incomplete.clone(),
                })
            );
        } else {
            print_text(out, &self.record, &case, self.tf2.as_ref(), mcap.as_ref());
        }
        for why in &file.incomplete {
            eprintln!("warning: {why}; exported what was read");
        }
        Ok(if file.incomplete.is_empty() {
            Status::Clean
        } else {
            Status::Unreadable
        })
    }
}

fn print_text(
    out: &Output,
    record: &std::path::Path,
    case: &Case,
    tf2: Option<&PathBuf>,
    mcap: Option<&(&PathBuf, export::McapSummary)>,
) {
    let edges: usize = case.lookups.iter().map(|l| l.lookup.edges.len()).sum();
    println!(
        "{}: exported {} lookups ({edges} hops)",
        record.display(),
        case.lookups.len()
    );
    if !case.not_exported.is_empty() {
        println!("not exported: {}", case.not_exported.len());
        for n in case.not_exported.iter().take(10) {
            println!("  record #{} ({}): {}", n.number, n.kind, n.reason);
        }
        if case.not_exported.len() > 10 {
            println!("  ... and {} more", case.not_exported.len() - 10);
        }
    }
    if let Some(path) = tf2 {
        println!(
            "{} {}: the tf2/SciPy case; run it with `/usr/bin/python3 {}` (Debian: apt-get \
             install python3-tf2 python3-scipy): exit 0 when tf2, SciPy and frame-audit agree \
             to 1e-9 on every lookup",
            out.bold("wrote"),
            path.display(),
            path.display()
        );
    }
    if let Some((path, summary)) = mcap {
        println!(
            "{} {}: {} /tf and {} /tf_static messages ({} static transforms); replay it with \
             `ros2 bag play {}` and RViz or Foxglove, or audit it with `frame-audit bag {}`",
            out.bold("wrote"),
            path.display(),
            summary.tf_messages,
            summary.tf_static_messages,
            summary.static_transforms,
            path.display(),
            path.display()
        );
    }
}
